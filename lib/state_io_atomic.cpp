// Atomic file replacement: temporary file, fsync, rename, fsync of the folder (lib/state_io_atomic.h).
#include "state_io_atomic.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "errors.h"
#include "state_io.h"

namespace suff {

namespace {

void fsync_path(const std::string& p, bool directory) {
  int fd = ::open(p.c_str(), directory ? (O_RDONLY | O_DIRECTORY) : O_RDONLY);
  if (fd < 0) {
    if (directory) return;  // best effort
    throw RuntimeFailure(p + ": cannot reopen for fsync: " + std::strerror(errno));
  }
  int r = ::fsync(fd);
  int err = errno;
  ::close(fd);
  if (r != 0 && !directory) throw RuntimeFailure(p + ": fsync failed: " + std::strerror(err));
}

std::string dir_of(const std::string& path) {
  auto pos = path.find_last_of('/');
  if (pos == std::string::npos) return ".";
  if (pos == 0) return "/";
  return path.substr(0, pos);
}

}  // namespace

std::string atomic_temp_path(const std::string& path) { return path + ".tmp." + std::to_string(::getpid()); }

namespace state_io_detail {

void write_file_atomic(const std::string& path, const std::function<void(const std::string& tmp)>& write) {
  const std::string tmp = atomic_temp_path(path);
  try {
    write(tmp);
    fsync_path(tmp, false);
    if (std::rename(tmp.c_str(), path.c_str()) != 0)
      throw RuntimeFailure(path + ": cannot rename " + tmp + " into place: " + std::strerror(errno));
    fsync_path(dir_of(path), true);
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
}

}  // namespace state_io_detail
}  // namespace suff
