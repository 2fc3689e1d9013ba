#include "progress.h"

#include <unistd.h>

#include <cstdio>

namespace suff {

bool& Progress::global_quiet() {
  static bool q = false;
  return q;
}

Progress::Progress(std::string label, int64_t total, bool quiet)
    : label_(std::move(label)), total_(total), quiet_(quiet || global_quiet()), tty_(isatty(2)) {
  start_ = last_ = std::chrono::steady_clock::now();
}

void Progress::update(int64_t done, const std::string& extra) {
  if (quiet_) return;
  auto now = std::chrono::steady_clock::now();
  double since = std::chrono::duration<double>(now - last_).count();
  if (since < (tty_ ? 0.25 : 5.0)) return;
  last_ = now;
  double el = std::chrono::duration<double>(now - start_).count();
  double rate = el > 0 ? done / el : 0;
  double eta = (rate > 0 && total_ > done) ? (total_ - done) / rate : 0;
  if (tty_) {
    int w = 30, fill = total_ > 0 ? static_cast<int>(w * double(done) / total_) : 0;
    if (fill > w) fill = w;
    std::fprintf(stderr, "\r%s [%.*s%*s] %lld/%lld %.0f/s ETA %.0fs %s\033[K", label_.c_str(), fill,
                 "##############################", w - fill, "", (long long)done, (long long)total_,
                 rate, eta, extra.c_str());
  } else {
    std::fprintf(stderr, "%s: %lld/%lld (%.0f/s, %.0f s) %s\n", label_.c_str(), (long long)done,
                 (long long)total_, rate, el, extra.c_str());
  }
  std::fflush(stderr);
}

void Progress::finish(const std::string& extra) {
  if (quiet_) return;
  double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  if (tty_) std::fprintf(stderr, "\r\033[K");
  std::fprintf(stderr, "%s: done in %.1f s %s\n", label_.c_str(), el, extra.c_str());
}

}  // namespace suff
