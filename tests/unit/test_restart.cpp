// A run split in two through a state FILE (save, load, continue) equals the same run in one go, bit
// for bit: the file carries everything the engine needs (contact history, servo memory, time step).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <string>

#include "dem.h"
#include "stage_pack.h"
#include "state_io.h"

using namespace suff;

namespace {
void expect_bitwise_equal(const State& a, const State& b) {
  ASSERT_EQ(a.particles.size(), b.particles.size());
  for (size_t i = 0; i < a.particles.size(); ++i) {
    ASSERT_EQ(a.particles.position[i], b.particles.position[i]) << "particle " << i;
    ASSERT_EQ(a.particles.velocity[i], b.particles.velocity[i]) << "particle " << i;
    ASSERT_EQ(a.particles.angular_velocity[i], b.particles.angular_velocity[i]) << "particle " << i;
  }
  ASSERT_EQ(a.cell.edges, b.cell.edges);
  ASSERT_EQ(a.cell.strain_rate, b.cell.strain_rate);
  ASSERT_EQ(a.servo.smoothed_rate, b.servo.smoothed_rate);
  ASSERT_EQ(a.step, b.step);
  ASSERT_EQ(a.time, b.time);
  ASSERT_EQ(a.contacts.size(), b.contacts.size());
  ASSERT_EQ(a.stress, b.stress);
}
}  // namespace

TEST(Restart, SplitRunThroughFileIsBitwiseEqualToOneRun) {
  PackParams pp;
  pp.count = 250;
  pp.seed = 4;
  pp.psd = "data/psd_default.csv";
  DemParams dem;
  State start = run_pack(pp, dem.density);
  // Compress part of the way so that contacts with history (sliding, rolling) exist.
  {
    DemEngine e(start, dem, ServoParams(), 1);
    e.set_isotropic_stress_goal(1e5);
    for (int k = 0; k < 100 && e.contact_count() < 300; ++k) e.run(2000);
    e.sync_to_state();
    ASSERT_GT(start.contacts.size(), 100u);
  }
  State one = start;
  {
    DemEngine e(one, dem, ServoParams(), 1);
    e.run(3000);
    e.sync_to_state();
  }
  State half = start;
  {
    DemEngine e(half, dem, ServoParams(), 1);
    e.run(1234);
    e.sync_to_state();
  }
  const std::string path = "/tmp/suff_restart_" + std::to_string(::getpid()) + ".h5";
  write_state_atomic(half, path);
  State loaded = read_state(path);
  std::remove(path.c_str());
  {
    DemEngine e(loaded, dem, ServoParams(), 1);
    e.run(3000 - 1234);
    e.sync_to_state();
  }
  expect_bitwise_equal(one, loaded);
}
