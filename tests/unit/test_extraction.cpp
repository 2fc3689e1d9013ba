// The extraction procedure (paper §3): detachment check, transport, erosion record, relax, and the
// zero-gradient property the paper's lambda = 0.1 rests on.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "analysis.h"
#include "constriction.h"
#include "dem.h"
#include "errors.h"
#include "stage_compress.h"
#include "stage_detach.h"
#include "stage_flow.h"
#include "stage_pack.h"
#include "stage_relax.h"
#include "stage_transport.h"
#include "test_sample.h"

using namespace suff;

namespace {
const State& compressed_sample() { return suff::testing::compressed_sample(300, 11); }
DemParams sample_dem() { return suff::testing::test_dem(); }
}  // namespace

TEST(Detachment, ParticleWithoutContactIsDetachedUnderAnyFluidForce) {
  std::vector<ParticleContactSummary> c(3);
  std::vector<Vec3> ff = {Vec3(0, 0, -1e-30), Vec3::Zero(), Vec3(0, 0, -1e-30)};
  c[2].contact_count = 3;
  c[2].mean_force = 1.0;
  c[2].force_sum = Vec3(0, 0, 1e-30);  // balanced exactly
  auto f = detachment_check(c, ff, 0.1, 2);
  EXPECT_EQ(f.detached[0], 1);  // no contact, tiny force
  EXPECT_EQ(f.detached[1], 0);  // no contact, no force
  EXPECT_EQ(f.detached[2], 0);  // balanced
  EXPECT_EQ(f.active[0], 0);
  EXPECT_EQ(f.active[2], 1);
}

TEST(Detachment, ThresholdIsStrictAndScalesWithMeanContactForce) {
  std::vector<ParticleContactSummary> c(2);
  c[0].contact_count = c[1].contact_count = 2;
  c[0].mean_force = c[1].mean_force = 10.0;
  c[0].force_sum = Vec3(0, 0, 1.0);   // |unbalanced| = 1 = 0.1 * 10: not detached (strict >)
  c[1].force_sum = Vec3(0, 0, 1.01);  // just above
  std::vector<Vec3> ff(2, Vec3::Zero());
  auto f = detachment_check(c, ff, 0.1, 2);
  EXPECT_EQ(f.detached[0], 0);
  EXPECT_EQ(f.detached[1], 1);
  // The fluid force adds to the contact forces: it can balance them.
  ff[1] = Vec3(0, 0, -1.01);
  f = detachment_check(c, ff, 0.1, 2);
  EXPECT_EQ(f.detached[1], 0);
}

TEST(Transport, ControlledSizeOfKnownConstrictionSet) {
  // 20 sizes 1..20: h = 0.35 * 19 = 6.65 -> 7 + 0.65 * (8 - 7) = 7.65 (type-7 quantile)
  std::vector<double> v;
  for (int k = 20; k >= 1; --k) v.push_back(k);
  EXPECT_NEAR(percentile_by_number(v, 0.35), 7.65, 1e-12);
  EXPECT_NEAR(percentile_by_number(v, 0.0), 1.0, 1e-12);
  EXPECT_NEAR(percentile_by_number(v, 1.0), 20.0, 1e-12);
}

TEST(Transport, ErosionMaskNeedsDetachedAndFinerThanDc) {
  std::vector<uint8_t> det = {1, 1, 0, 1};
  std::vector<double> r = {0.1, 0.2, 0.05, 0.15};
  auto m = erosion_mask(det, r, 0.3);  // diameters 0.2, 0.4, 0.1, 0.3
  EXPECT_EQ(m, (std::vector<uint8_t>{1, 0, 0, 0}));  // 0.3 is not finer than 0.3
}

TEST(Transport, StripTakesOnlyLoadBearingFinesUpToTheMassAndDependsOnTheSeed) {
  // slots: fine with 3, 2, 1, 0 contacts; coarse with 4; fines with 2 and 5 contacts
  const std::vector<uint8_t> fine = {1, 1, 1, 1, 0, 1, 1};
  const std::vector<double> mass = {1, 1, 1, 1, 10, 1, 1};
  const std::vector<int> z = {3, 2, 1, 0, 4, 2, 5};
  const std::vector<size_t> eligible = {0, 1, 5, 6};
  for (int64_t seed = 1; seed <= 20; ++seed) {
    const auto m = strip_mask(fine, mass, z, 2, 2.5, seed);  // 2.5 of mass: three unit fines
    EXPECT_EQ(std::count(m.begin(), m.end(), 1), 3);
    for (size_t i = 0; i < m.size(); ++i) {
      if (m[i]) {
        EXPECT_NE(std::find(eligible.begin(), eligible.end(), i), eligible.end()) << i;
      }
    }
    EXPECT_EQ(m, strip_mask(fine, mass, z, 2, 2.5, seed));  // reproducible
  }
  std::set<std::vector<uint8_t>> draws;
  for (int64_t seed = 1; seed <= 20; ++seed) draws.insert(strip_mask(fine, mass, z, 2, 2.5, seed));
  EXPECT_GT(draws.size(), 1u);                                                  // the seed matters
  const auto none = strip_mask(fine, mass, z, 2, 0, 1);                        // nothing asked
  EXPECT_EQ(std::count(none.begin(), none.end(), 1), 0);
  const auto all = strip_mask(fine, mass, z, 2, 100, 1);                       // more than there is
  EXPECT_EQ(all, (std::vector<uint8_t>{1, 1, 0, 0, 0, 1, 1}));
  const auto three = strip_mask(fine, mass, z, 3, 100, 1);                     // active_min_contacts = 3
  EXPECT_EQ(three, (std::vector<uint8_t>{1, 0, 0, 0, 0, 0, 1}));
}

TEST(Extraction, ZeroGradientDetachesNoActiveParticleForLambdaAtLeastTenth) {
  State s = compressed_sample();
  FlowParams fp;
  fp.gradient = 0;
  run_flow(s, fp, FlowStageParams());
  for (const auto& f : s.particles.fluid_force) ASSERT_EQ(f.squaredNorm(), 0.0);
  DetachParams dp;
  dp.threshold = 0.1;
  run_detach(s, sample_dem(), ServoParams(), dp, 1);
  int active = 0;
  for (size_t i = 0; i < s.particles.size(); ++i) {
    if (s.particles.active[i]) ++active;
    EXPECT_FALSE(s.particles.active[i] && s.particles.detached[i]) << "active particle " << s.particles.id[i] << " detached";
  }
  EXPECT_GT(active, 200);
  // The ratio recomputed from the stored contacts agrees with the engine's check.
  auto q = detachment_ratio(s);
  for (size_t i = 0; i < q.size(); ++i) {
    if (s.particles.contact_count[i] > 0) {
      EXPECT_EQ(q[i] > 0.1, s.particles.detached[i] != 0) << i;
    }
  }
}

// detach.active_at = start: 'active' is decided by the contacts of the equilibrium state before the
// fluid forces (counted here from the input's contact list), not by those at the check.
TEST(Extraction, ActiveAtStartCountsTheContactsOfTheInputState) {
  State s = compressed_sample();
  std::vector<int> count0(s.particles.size(), 0);
  for (size_t k = 0; k < s.contacts.size(); ++k)
    if (s.contacts.normal_force[k].squaredNorm() > 0) {
      ++count0[s.contacts.i1[k]];
      ++count0[s.contacts.i2[k]];
    }
  FlowParams fp;
  fp.gradient = 2000;  // large enough to push rattlers into their neighbours within the cycles
  run_flow(s, fp, FlowStageParams());
  State t = s;
  DetachParams dp;
  dp.cycles = 1000;
  run_detach(s, sample_dem(), ServoParams(), dp, 1);
  dp.active_at = "start";
  run_detach(t, sample_dem(), ServoParams(), dp, 1);
  int differ = 0, rattlers = 0;
  for (size_t i = 0; i < t.particles.size(); ++i) {
    EXPECT_EQ(t.particles.active[i], count0[i] >= 2 ? 1 : 0) << "slot " << i;
    EXPECT_EQ(s.particles.active[i], s.particles.contact_count[i] >= 2 ? 1 : 0) << "slot " << i;
    EXPECT_EQ(t.particles.detached[i], s.particles.detached[i]) << "slot " << i;  // same run otherwise
    if (count0[i] < 2) ++rattlers;
    if (s.particles.active[i] != t.particles.active[i]) ++differ;
  }
  EXPECT_GT(rattlers, 0);
  EXPECT_GT(differ, 0) << "the fluid changed no particle's active status: the test shows nothing";
}

// detach.active_min_force: only contacts with |Fn| >= f <|Fn|> (mean over the input's contacts)
// count for "active"; f = 0 is the count of every contact, bit for bit the default run.
TEST(Extraction, ActiveMinForceCountsOnlyBearingContacts) {
  State s = compressed_sample();
  double mean = 0;
  for (const Vec3& f : s.contacts.normal_force) mean += f.norm();
  mean /= static_cast<double>(s.contacts.size());
  const double f = 0.3;
  std::vector<int> bearing(s.particles.size(), 0);
  for (size_t k = 0; k < s.contacts.size(); ++k)
    if (s.contacts.normal_force[k].norm() >= f * mean) {
      ++bearing[s.contacts.i1[k]];
      ++bearing[s.contacts.i2[k]];
    }
  FlowParams fp;
  fp.gradient = 1;
  run_flow(s, fp, FlowStageParams());
  State t = s, u = s;
  DetachParams dp;
  dp.cycles = 200;
  dp.active_at = "start";
  run_detach(s, sample_dem(), ServoParams(), dp, 1);
  dp.active_min_force = f;
  run_detach(t, sample_dem(), ServoParams(), dp, 1);
  int fewer = 0;
  for (size_t i = 0; i < t.particles.size(); ++i) {
    EXPECT_EQ(t.particles.active[i], bearing[i] >= 2 ? 1 : 0) << "slot " << i;
    EXPECT_EQ(t.particles.detached[i], s.particles.detached[i]) << "slot " << i;  // the same run otherwise
    EXPECT_LE(t.particles.active[i], s.particles.active[i]) << "slot " << i;
    if (t.particles.active[i] < s.particles.active[i]) ++fewer;
  }
  EXPECT_GT(fewer, 0) << "no particle lost its active status at f = " << f << ": the test shows nothing";
  dp.active_min_force = 0;
  run_detach(u, sample_dem(), ServoParams(), dp, 1);
  EXPECT_EQ(u.particles.active, s.particles.active);
  // a state without the contacts' normal forces cannot be counted so
  State v = u;
  v.contacts.normal_force.clear();
  dp.active_min_force = f;
  EXPECT_THROW(run_detach(v, sample_dem(), ServoParams(), dp, 1), InputError);
}

// detach.refresh_every (issue 10 item 3): a period beyond the cycles is the one-way coupling bit for
// bit; a refresh solves the flow again on the moved packing, so the forces applied at the check (and
// carried out) are the moved packing's and differ from the input's.
TEST(Extraction, RefreshedCouplingSolvesTheFlowOnTheMovedPacking) {
  State s = compressed_sample();
  FlowParams fp;
  fp.gradient = 2000;  // large enough for the packing to move within the cycles
  fp.solver = "cholmod";
  run_flow(s, fp, FlowStageParams());
  State one_way = s, never = s, refreshed = s;
  DetachParams dp;
  dp.cycles = 600;
  run_detach(one_way, sample_dem(), ServoParams(), dp, 1, fp);
  dp.refresh_every = 600;  // no refresh before the check
  run_detach(never, sample_dem(), ServoParams(), dp, 1, fp);
  ASSERT_EQ(one_way.particles.size(), never.particles.size());
  for (size_t i = 0; i < never.particles.size(); ++i) {
    EXPECT_EQ(never.particles.position[i], one_way.particles.position[i]) << "slot " << i;
    EXPECT_EQ(never.particles.detached[i], one_way.particles.detached[i]) << "slot " << i;
  }
  EXPECT_EQ(scalar_or(never, "detach_flow_refreshes", -1), 0);
  dp.refresh_every = 200;  // refreshes after cycles 200 and 400
  run_detach(refreshed, sample_dem(), ServoParams(), dp, 1, fp);
  EXPECT_EQ(scalar_or(refreshed, "detach_flow_refreshes", -1), 2);
  EXPECT_GT(scalar_or(refreshed, "detach_flow_seconds", -1), 0);
  // the forces carried out are those of the packing after 400 cycles, not the input's
  double moved = 0, input = 0;
  for (size_t i = 0; i < s.particles.size(); ++i) {
    moved += (refreshed.particles.fluid_force[i] - s.particles.fluid_force[i]).norm();
    input += s.particles.fluid_force[i].norm();
  }
  EXPECT_GT(moved, 1e-6 * input) << "the refresh left the fluid forces unchanged";
}

TEST(Extraction, TransportRemovesExactlyTheQualifyingParticlesAndRecordAddsUp) {
  State s = compressed_sample();
  FlowParams fp;
  fp.gradient = 2.0;
  run_flow(s, fp, FlowStageParams());
  DetachParams dp;
  dp.cycles = 200;
  run_detach(s, sample_dem(), ServoParams(), dp, 1);
  const State before = s;
  TransportParams tp;
  tp.gradient_step = 3;
  tp.repetition = 2;
  TransportResult r = run_transport(s, tp);
  // Expected set, computed independently from the input flags and the returned Dc.
  size_t kept = 0;
  double eroded_mass = 0, eroded_active = 0;
  for (size_t i = 0; i < before.particles.size(); ++i) {
    bool erode = before.particles.detached[i] && 2 * before.particles.radius[i] < r.controlling_size;
    EXPECT_EQ(r.eroded[i] != 0, erode);
    if (erode) {
      eroded_mass += before.particles.mass[i];
      if (before.particles.active[i]) eroded_active += before.particles.mass[i];
      continue;
    }
    // The survivors are left bit for bit, in order.
    ASSERT_LT(kept, s.particles.size());
    EXPECT_EQ(s.particles.id[kept], before.particles.id[i]);
    EXPECT_EQ(s.particles.position[kept], before.particles.position[i]);
    EXPECT_EQ(s.particles.velocity[kept], before.particles.velocity[i]);
    EXPECT_EQ(s.particles.radius[kept], before.particles.radius[i]);
    ++kept;
  }
  EXPECT_EQ(kept, s.particles.size());
  ASSERT_EQ(s.erosion.size(), before.particles.size() - kept);
  EXPECT_GT(s.erosion.size(), 0u);
  double rec = 0;
  for (const auto& e : s.erosion) {
    rec += e.mass;
    EXPECT_EQ(e.step, 3);
    EXPECT_EQ(e.repetition, 2);
    EXPECT_EQ(e.gradient, 2.0);
    EXPECT_LT(e.diameter, r.controlling_size);
  }
  EXPECT_DOUBLE_EQ(rec, eroded_mass);
  EXPECT_DOUBLE_EQ(s.scalars.at("eroded_mass_step"), eroded_mass);
  EXPECT_DOUBLE_EQ(s.scalars.at("eroded_active_mass_step"), eroded_active);
  // No contact refers to a removed particle; the contacts among survivors are kept.
  for (size_t c = 0; c < s.contacts.size(); ++c) {
    ASSERT_LT(static_cast<size_t>(s.contacts.i1[c]), s.particles.size());
    ASSERT_LT(static_cast<size_t>(s.contacts.i2[c]), s.particles.size());
  }
  // Relax after erosion ends in equilibrium at p0.
  RelaxParams rp;
  run_relax(s, sample_dem(), ServoParams(), rp, 1);
  const double p0 = s.scalars.at("pressure_goal");
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(s.stress(a, a), p0, 0.01 * p0);
  EXPECT_LT(s.unbalanced_force, 1e-3);
  EXPECT_TRUE(s.particles.fluid_force.empty());
}

TEST(Extraction, RelaxRemovesTheDriftOfThePacking) {
  // A uniform translation (the drift detach leaves) is removed before relaxing, and only it: the
  // velocity fluctuations are kept.
  State s = compressed_sample();
  Particles& P = s.particles;
  double m = 0;
  Vec3 q0 = Vec3::Zero();
  for (size_t i = 0; i < P.size(); ++i) { m += P.mass[i]; q0 += P.mass[i] * P.velocity[i]; }
  const Vec3 drift(0, 0, -0.05);
  Particles shifted = P;
  for (auto& v : shifted.velocity) v += drift;
  const Vec3 mean = q0 / m + drift;
  Particles before = shifted;
  EXPECT_NEAR(remove_mean_velocity(shifted), mean.norm(), 1e-12);
  Vec3 q = Vec3::Zero();
  for (size_t i = 0; i < shifted.size(); ++i) {
    q += shifted.mass[i] * shifted.velocity[i];
    EXPECT_NEAR((before.velocity[i] - shifted.velocity[i] - mean).norm(), 0, 1e-15);
  }
  EXPECT_LT(q.norm() / m, 1e-15);
  // in relax: recorded, and off on request
  s.particles = before;
  RelaxParams rp;
  run_relax(s, sample_dem(), ServoParams(), rp, 1);
  EXPECT_NEAR(s.scalars.at("relax_removed_drift_velocity"), mean.norm(), 1e-12);
  State t = compressed_sample();
  t.particles = before;
  rp.remove_drift = false;
  run_relax(t, sample_dem(), ServoParams(), rp, 1);
  EXPECT_EQ(t.scalars.at("relax_removed_drift_velocity"), 0.0);
}

TEST(Extraction, RelaxHasItsOwnTimeStepFactor) {
  // relax.timestep_safety replaces dem.timestep_safety in relax alone; 0 keeps dem's.
  RelaxParams rp;
  DemParams dem = sample_dem();
  EXPECT_EQ(relax_dem_params(dem, rp).timestep_safety, dem.timestep_safety);
  rp.timestep_safety = 2 * dem.timestep_safety;
  EXPECT_EQ(relax_dem_params(dem, rp).timestep_safety, 2 * dem.timestep_safety);
  EXPECT_EQ(relax_dem_params(dem, rp).local_damping, dem.local_damping);
  State a = compressed_sample();
  State b = a;
  RelaxParams inherit;
  run_relax(a, dem, ServoParams(), inherit, 1);
  run_relax(b, dem, ServoParams(), rp, 1);
  EXPECT_NEAR(b.time_step / a.time_step, 2.0, 1e-12);
  EXPECT_LT(b.unbalanced_force, 1e-3);
  rp.timestep_safety = 1e-6;  // neither 0 nor a usable factor
  State c = compressed_sample();
  EXPECT_THROW(run_relax(c, dem, ServoParams(), rp, 1), ConfigError);
}

TEST(Extraction, RelaxFailsEarlyWhenTheUnbalancedForceStalls) {
  // A time step too large for the equilibrium goal: the unbalanced force stops falling far above it.
  // relax says so after servo.stall_cycles instead of running to relax.max_cycles; with the watch
  // off (0) the same run ends at max_cycles, with the plain message.
  ServoParams sp;
  sp.unbalanced_tolerance = 1e-7;
  sp.stall_cycles = 20000;
  RelaxParams rp;
  rp.timestep_safety = 2.0;
  rp.max_cycles = 200000;
  State s = compressed_sample();
  try {
    run_relax(s, sample_dem(), sp, rp, 1);
    FAIL() << "relax reported success";
  } catch (const RuntimeFailure& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("stalled"), std::string::npos) << m;
    EXPECT_NE(m.find("relax.timestep_safety"), std::string::npos) << m;
    EXPECT_EQ(m.find("200000 cycles"), std::string::npos) << m;  // it did not run to max_cycles
  }
  sp.stall_cycles = 0;
  rp.max_cycles = 60000;
  State t = compressed_sample();
  try {
    run_relax(t, sample_dem(), sp, rp, 1);
    FAIL() << "relax reported success";
  } catch (const RuntimeFailure& e) {
    EXPECT_EQ(std::string(e.what()).find("stalled"), std::string::npos) << e.what();
  }
  // the watch leaves a converging relax alone
  ServoParams ok;
  ok.stall_cycles = 2000;
  State u = compressed_sample();
  RelaxParams plain;
  run_relax(u, sample_dem(), ok, plain, 1);
  EXPECT_LT(u.unbalanced_force, ok.unbalanced_tolerance);
}

TEST(Extraction, RestRattlersStopsExactlyTheParticlesWithoutAContact) {
  State s = compressed_sample();
  DemEngine e(s, sample_dem(), ServoParams(), 1);
  e.run(1);  // the contact flags of a step
  Particles& P = e.state().particles;
  for (size_t i = 0; i < P.size(); ++i) {
    P.velocity[i] = Vec3(1e-3 * (i % 7 + 1), -2e-3, 3e-3);
    P.angular_velocity[i] = Vec3(0.1, 0.2 * (i % 3 + 1), -0.3);
  }
  const Particles before = P;
  const auto z = e.all_particle_contacts();
  size_t free = 0;
  for (const auto& c : z) free += c.contact_count == 0;
  ASSERT_GT(free, 0u) << "the sample needs rattlers for this test";
  ASSERT_LT(free, P.size());
  EXPECT_EQ(e.rest_rattlers(), free);
  for (size_t i = 0; i < P.size(); ++i) {
    if (z[i].contact_count == 0) {
      EXPECT_EQ(P.velocity[i], Vec3::Zero()) << i;
      EXPECT_EQ(P.angular_velocity[i], Vec3::Zero()) << i;
    } else {
      EXPECT_EQ(P.velocity[i], before.velocity[i]) << i;
      EXPECT_EQ(P.angular_velocity[i], before.angular_velocity[i]) << i;
    }
  }
}

TEST(Extraction, RelaxSetsRattlersAtRestOnlyInTheTailOfTheSearch) {
  // Rattlers shot through their cages (the energy detach's fluid forces leave in their contacts):
  // without rests the search waits for their hits on the skeleton to die out. With rests below
  // 3e-4 it ends sooner at the same porosity; with the threshold below the goal nothing is touched
  // and the run is bitwise the one without rests.
  State s0 = compressed_sample();
  const auto z = s0.contacts.per_particle(s0.particles.size());
  size_t shot = 0;
  for (size_t i = 0; i < z.size(); ++i)
    if (z[i] == 0) {
      const double a = 2.399963 * static_cast<double>(i);  // spread directions
      s0.particles.velocity[i] = 0.05 * Vec3(std::cos(a), std::sin(a), std::cos(0.5 * a)).normalized();
      ++shot;
    }
  ASSERT_GT(shot, 0u);
  ServoParams sp;
  sp.unbalanced_tolerance = 1e-5;
  RelaxParams off, on, below_goal;
  off.rattler_rest_below = 0;
  on.rattler_rest_below = 3e-4;
  below_goal.rattler_rest_below = 1e-6;
  State a = s0, b = s0, c = s0;
  const int64_t na = run_relax(a, sample_dem(), sp, off, 1);
  const int64_t nb = run_relax(b, sample_dem(), sp, on, 1);
  const int64_t nc = run_relax(c, sample_dem(), sp, below_goal, 1);
  EXPECT_EQ(a.scalars.at("relax_rattler_rests"), 0.0);
  EXPECT_GT(b.scalars.at("relax_rattler_rests"), 0.0);
  EXPECT_EQ(c.scalars.at("relax_rattler_rests"), 0.0);
  EXPECT_LT(2 * nb, na) << "with rests " << nb << " cycles, without " << na;
  EXPECT_NEAR(b.porosity, a.porosity, 1e-4);
  EXPECT_LT(b.unbalanced_force, sp.unbalanced_tolerance);
  EXPECT_EQ(nc, na);
  for (size_t i = 0; i < a.particles.size(); ++i) ASSERT_EQ(c.particles.position[i], a.particles.position[i]) << i;
}

TEST(Extraction, RelaxFailsClearlyWithoutEnoughCycles) {
  State s = compressed_sample();
  // Disturb the sample: remove a quarter of the particles, then allow only 10 cycles.
  std::vector<uint8_t> keep(s.particles.size(), 1);
  for (size_t i = 0; i < keep.size(); i += 4) keep[i] = 0;
  s.particles.compact(keep);
  s.contacts.compact_after_particle_removal(keep);
  RelaxParams rp;
  rp.max_cycles = 10;
  rp.check_every = 5;
  try {
    run_relax(s, sample_dem(), ServoParams(), rp, 1);
    FAIL() << "relax reported success";
  } catch (const RuntimeFailure& e) {
    EXPECT_NE(std::string(e.what()).find("no equilibrium"), std::string::npos) << e.what();
  }
}

TEST(Compress, CompactionLawWithAndWithoutMoments) {
  DemParams dem;
  dem.friction_angle = 30;
  dem.rolling_friction = 0.025;
  dem.twisting_stiffness = 2;
  dem.twisting_friction = -1;
  CompressParams p;
  p.compaction_friction = 19;
  p.compaction_cohesion = 5e6;
  DemParams with = compaction_params(dem, p);
  EXPECT_EQ(with.friction_angle, 19);
  EXPECT_EQ(with.cohesion, 5e6);
  EXPECT_EQ(with.rolling_friction, 0.025);  // default: the moments act during compaction
  EXPECT_EQ(with.twisting_friction, -1);
  p.compaction_moments = false;
  DemParams without = compaction_params(dem, p);
  EXPECT_EQ(without.rolling_friction, 0);   // both moments capped at zero
  EXPECT_EQ(without.twisting_friction, 0);
  EXPECT_EQ(without.twisting_stiffness, 2);  // the stiffness itself is kept (time step, energy)
  EXPECT_EQ(without.friction_angle, 19);
}

// Eq. 8 is written once (lib/detachment.h): the detach stage's test and the ratio of the analyses
// agree on hand-made particles, and "active" follows the lineage's detach.active_min_contacts.
TEST(Detachment, TestAndRatioAgreeAndActiveFollowsTheLineage) {
  ParticleContactSummary none, loaded, idle;
  loaded.contact_count = 3;
  loaded.mean_force = 2.0;
  loaded.force_sum = Vec3(0.1, 0, 0);
  idle.contact_count = 2;  // contacts without force
  const Vec3 small(0.05, 0, 0), big(0.5, 0, 0), zero(0, 0, 0);
  for (double lambda : {0.0, 0.05, 0.1, 0.2, 1.0})
    for (const auto* c : {&none, &loaded, &idle})
      for (const Vec3& f : {small, big, zero})
        EXPECT_EQ(eq8_detached(*c, f, lambda), eq8_ratio(*c, f) > lambda)
            << "contacts " << c->contact_count << ", force " << f.x() << ", lambda " << lambda;
  EXPECT_DOUBLE_EQ(eq8_ratio(loaded, small), 0.15 / 2.0);
  EXPECT_TRUE(std::isinf(eq8_ratio(none, small)));
  EXPECT_EQ(eq8_ratio(none, zero), 0.0);
  State s;
  EXPECT_EQ(active_min_contacts_of(s), kActiveMinContacts);
  s.config = nlohmann::json::parse(R"({"detach": {"active_min_contacts": 3}})");
  EXPECT_EQ(active_min_contacts_of(s), 3);
  EXPECT_FALSE(is_active(2, active_min_contacts_of(s)));
  EXPECT_TRUE(is_active(2, kActiveMinContacts));
}
