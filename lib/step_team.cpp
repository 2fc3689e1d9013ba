// A team of threads with a spin-then-sleep barrier (step_team.h).
#include "step_team.h"

#include <immintrin.h>
#include <linux/futex.h>
#include <omp.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <climits>

namespace suff {

StepTeam::StepTeam(int threads) : size_(threads < 1 ? 1 : threads) {
  workers_.reserve(static_cast<size_t>(size_ - 1));
  for (int t = 1; t < size_; ++t) workers_.emplace_back([this, t] { work(t); });
}

StepTeam::~StepTeam() {
  stop_ = true;  // published by the barrier's release
  barrier();
  for (std::thread& w : workers_) w.join();
}

void StepTeam::work(int t) {
  for (;;) {
    barrier();  // the start of a job (or the stop)
    if (stop_) return;
    job_(ctx_, t);
    barrier();  // its end
  }
}

void StepTeam::run(void (*job)(void*, int), void* ctx) {
  job_ = job;
  ctx_ = ctx;
  barrier();  // (a no-op for a team of one)
  job(ctx, 0);
  barrier();
}

void StepTeam::barrier() {
  if (size_ == 1) return;
  const unsigned g = generation_.load(std::memory_order_acquire);
  if (arrived_.fetch_add(1, std::memory_order_acq_rel) == size_ - 1) {
    // the last to arrive opens the next generation, and wakes only if a thread sleeps: the
    // sleeper counts itself before it checks the generation, the opener checks the count after
    // it changed the generation (both sequentially consistent), so one of them sees the other
    arrived_.store(0, std::memory_order_relaxed);
    opened_at_.store(omp_get_wtime(), std::memory_order_relaxed);
    generation_.store(g + 1, std::memory_order_seq_cst);
    if (sleepers_.load(std::memory_order_seq_cst) > 0)
      syscall(SYS_futex, reinterpret_cast<int*>(&generation_), FUTEX_WAKE_PRIVATE, INT_MAX, nullptr, nullptr, 0);
    return;
  }
  const double t0 = omp_get_wtime();
  // the share of long waits, updated with this one's length once the barrier opened (the opener
  // cannot open the next one before this thread arrives there, so opened_at_ is this one's)
  const auto learn = [&] {
    const bool long_wait = opened_at_.load(std::memory_order_relaxed) - t0 > kSpinSeconds;
    const double share = long_share_.load(std::memory_order_relaxed);
    long_share_.store(share + kLongWeight * ((long_wait ? 1.0 : 0.0) - share), std::memory_order_relaxed);
  };
  if (long_share_.load(std::memory_order_relaxed) <= kLongShare) {
    for (unsigned i = 1;; ++i) {
      if (generation_.load(std::memory_order_acquire) != g) return learn();
      _mm_pause();
      if ((i & 63) == 0 && omp_get_wtime() - t0 > kSpinSeconds) break;
    }
  }
  sleepers_.fetch_add(1, std::memory_order_seq_cst);
  while (generation_.load(std::memory_order_seq_cst) == g)
    syscall(SYS_futex, reinterpret_cast<int*>(&generation_), FUTEX_WAIT_PRIVATE, static_cast<int>(g), nullptr, nullptr, 0);
  sleepers_.fetch_sub(1, std::memory_order_seq_cst);
  learn();
}

}  // namespace suff
