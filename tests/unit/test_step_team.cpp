// The DEM step's thread team (lib/step_team.h): every thread runs the job, a barrier holds every
// thread until all arrived (spinning or asleep), and a team can be idle, reused and destroyed.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "step_team.h"

using namespace suff;

namespace {

// Every thread writes its phase number, waits at the barrier, then reads every thread's: a thread
// that left the barrier before the others arrived would read an older phase.
struct Phases {
  StepTeam* team;
  int phases;
  std::vector<std::atomic<int>> seen;
  std::atomic<int> wrong{0}, ran{0};
  Phases(StepTeam* t, int n) : team(t), phases(n), seen(static_cast<size_t>(t->size())) {
    for (auto& s : seen) s.store(-1);
  }
  static void job(void* ctx, int t) {
    Phases& j = *static_cast<Phases*>(ctx);
    for (int ph = 0; ph < j.phases; ++ph) {
      // one thread late by more than the spin time now and then: the others sleep and are woken
      if (ph % 97 == 5 && t == ph % j.team->size())
        std::this_thread::sleep_for(std::chrono::duration<double>(3 * StepTeam::kSpinSeconds));
      j.seen[static_cast<size_t>(t)].store(ph, std::memory_order_relaxed);
      j.team->barrier();
      for (const auto& s : j.seen)
        if (s.load(std::memory_order_relaxed) != ph) j.wrong.fetch_add(1);
      j.team->barrier();  // nobody writes the next phase before all have read this one
    }
    j.ran.fetch_add(1);
  }
};

}  // namespace

TEST(StepTeam, BarrierHoldsEveryThreadUntilAllArrived) {
  for (int n : {1, 2, 3}) {
    StepTeam team(n);
    ASSERT_EQ(team.size(), n);
    Phases j(&team, 600);
    team.run(&Phases::job, &j);
    EXPECT_EQ(j.ran.load(), n) << n << " threads: not every thread ran the job before run() returned";
    EXPECT_EQ(j.wrong.load(), 0) << n << " threads: a thread left a barrier before all arrived";
  }
}

TEST(StepTeam, IdleTeamWakesForTheNextJob) {
  StepTeam team(2);
  std::vector<int> by_thread(2, 0);
  struct Ctx {
    std::vector<int>* v;
  } ctx{&by_thread};
  auto job = [](void* c, int t) { (*static_cast<Ctx*>(c)->v)[static_cast<size_t>(t)] += 1; };
  for (int r = 0; r < 20; ++r) {
    // long enough for the worker to stop spinning and sleep between the jobs
    if (r % 4 == 1) std::this_thread::sleep_for(std::chrono::duration<double>(5 * StepTeam::kSpinSeconds));
    team.run(job, &ctx);
  }
  EXPECT_EQ(by_thread[0], 20);
  EXPECT_EQ(by_thread[1], 20);
}

TEST(StepTeam, ATeamOfOneRunsOnTheCaller) {
  StepTeam team(0);  // fewer than one: one
  EXPECT_EQ(team.size(), 1);
  const std::thread::id me = std::this_thread::get_id();
  struct Ctx {
    std::thread::id id;
    int t = -1;
  } ctx;
  team.run([](void* c, int t) { static_cast<Ctx*>(c)->id = std::this_thread::get_id(); static_cast<Ctx*>(c)->t = t; }, &ctx);
  team.barrier();  // a no-op for one thread
  EXPECT_EQ(ctx.id, me);
  EXPECT_EQ(ctx.t, 0);
}
