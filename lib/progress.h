// Progress reporting on stderr for long runs (core): a one-line bar redrawn in place when stderr is
// a terminal, a plain line every few seconds otherwise; silent when quiet. Results never go here.
#pragma once
#include <chrono>
#include <cstdint>
#include <string>

namespace suff {

class Progress {
 public:
  Progress(std::string label, int64_t total, bool quiet);
  // Report `done` units of `total`; `extra` is appended (e.g. "unb=3e-3 p=99.1kPa").
  void update(int64_t done, const std::string& extra = "");
  void finish(const std::string& extra = "");
  static bool& global_quiet();  // set once by the tool from --quiet

 private:
  std::string label_;
  int64_t total_;
  bool quiet_, tty_;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace suff
