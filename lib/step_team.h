// A team of threads for short parallel steps repeated many times (the DEM step, dem_step.cpp).
//
// An OpenMP parallel region per step costs two futex system calls (waking the pool, then the
// join) and an OpenMP barrier one more: about 3.4 microseconds a step on the 2-vCPU machines of
// this project (README, Performance, session 22), 1.6 % of a 5,000-particle step on two threads.
// The team keeps its threads between steps and synchronises them with a barrier that spins for a
// bounded time (kSpinSeconds) before it sleeps on a futex, and wakes sleepers only when there are
// any: a step's barriers cost about a hundred nanoseconds, and an idle team costs no CPU.
#pragma once

#include <atomic>
#include <thread>
#include <vector>

namespace suff {

class StepTeam {
 public:
  // How long a thread waiting at a barrier spins before it sleeps: longer than the waits inside
  // a step, short against a time slice. Unless the waits are often longer than that: when the
  // cores are shared with other work (two tools at once, make -j2), the other threads of the team
  // are often descheduled for a time slice, and a spinning thread would take the core they need.
  // Every wait is timed (to the moment the barrier opened, whether the thread spun or slept); when
  // the moving average of the share of waits longer than kSpinSeconds (weight kLongWeight) is
  // above kLongShare, the threads sleep at once.
  static constexpr double kSpinSeconds = 1e-4;
  static constexpr double kLongWeight = 0.25, kLongShare = 0.02;

  explicit StepTeam(int threads);  // starts threads - 1 workers
  ~StepTeam();
  StepTeam(const StepTeam&) = delete;
  StepTeam& operator=(const StepTeam&) = delete;

  int size() const { return size_; }
  // job(ctx, t) on every thread t of the team, t = 0 on the caller's; returns when all returned.
  // job must not throw.
  void run(void (*job)(void*, int), void* ctx);
  // Inside a job: waits until every thread of the team has arrived.
  void barrier();

 private:
  void work(int t);
  int size_;
  std::atomic<double> opened_at_{0};  // when the last barrier opened (omp_get_wtime)
  std::atomic<double> long_share_{0};  // the moving average (updated without locking: a heuristic)
  alignas(64) std::atomic<int> arrived_{0};
  alignas(64) std::atomic<unsigned> generation_{0};
  std::atomic<int> sleepers_{0};
  void (*job_)(void*, int) = nullptr;
  void* ctx_ = nullptr;
  bool stop_ = false;
  std::vector<std::thread> workers_;
};

}  // namespace suff
