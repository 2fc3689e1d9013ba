// Error types and the exit-code table shared by every tool (core).
// Each error carries the exit code its tool returns; messages name the file, HDF5 path or config
// key and the offending value. User errors never print a stack trace.
#pragma once
#include <stdexcept>
#include <string>

namespace suff {

enum class ExitCode : int {
  success = 0,
  runtime_failure = 1,  // the simulation failed (blow-up, no equilibrium within the cycle limit...)
  usage_error = 2,      // bad command line or configuration (unknown key, out-of-range value)
  bad_input = 3,        // missing, corrupt or incompatible input file
};

struct Error : std::runtime_error {
  ExitCode code;
  Error(ExitCode c, const std::string& msg) : std::runtime_error(msg), code(c) {}
};
struct UsageError : Error {
  explicit UsageError(const std::string& m) : Error(ExitCode::usage_error, m) {}
};
struct ConfigError : Error {
  explicit ConfigError(const std::string& m) : Error(ExitCode::usage_error, m) {}
};
struct InputError : Error {
  explicit InputError(const std::string& m) : Error(ExitCode::bad_input, m) {}
};
struct RuntimeFailure : Error {
  explicit RuntimeFailure(const std::string& m) : Error(ExitCode::runtime_failure, m) {}
};

}  // namespace suff
