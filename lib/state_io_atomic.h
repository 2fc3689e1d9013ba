// Atomic file replacement (io layer), internal to lib/state_io_*.cpp; no HDF5 involved.
//
// write_file_atomic(path, write) calls write(tmp) with tmp = atomic_temp_path(path) ("<path>.tmp.<pid>",
// lib/state_io.h), then fsyncs tmp, renames it onto path and fsyncs the folder (best effort). If any
// step throws, tmp is removed and the exception propagates; path is then untouched.
#pragma once
#include <functional>
#include <string>

namespace suff::state_io_detail {

void write_file_atomic(const std::string& path, const std::function<void(const std::string& tmp)>& write);

}  // namespace suff::state_io_detail
