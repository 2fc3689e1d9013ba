// DEM engine: collisions, periodic contacts through every face/edge/corner, neighbour list vs
// brute force, servo, exact restart, thread determinism, blow-up detection, parameter checks.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <cstdio>
#include <omp.h>
#include <Eigen/Geometry>

#include "dem.h"
#include "dem_sample.h"
#include "errors.h"
#include "neighbor_list.h"

using namespace suff;

namespace {

// Servo off: strain rate 0 on every axis.
void fixed_cell(State& s) {
  for (int a = 0; a < 3; ++a) s.servo.mode[a] = ServoMode::strain_rate;
  s.servo.goal.setZero();
  s.cell.strain_rate.setZero();
}

State two_spheres(const Vec3& L, const Vec3& xa, const Vec3& xb, double r) {
  State s;
  s.cell.edges = L;
  s.cell.reference_edges = L;
  s.particles.resize(2);
  s.particles.position[0] = xa;
  s.particles.position[1] = xb;
  s.particles.radius = {r, r};
  s.particles.id = {10, 11};
  assign_masses(s.particles, 2650);
  fixed_cell(s);
  return s;
}

DemParams no_damping() {
  DemParams p;
  p.local_damping = 0;
  return p;
}

// Bitwise comparison of dynamic state.
bool same_bits(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0);
}

}  // namespace

TEST(Dem, TimeStepFormula) {
  State s = two_spheres(Vec3(1e-2, 1e-2, 1e-2), Vec3(1e-3, 1e-3, 1e-3), Vec3(5e-3, 1e-3, 1e-3), 2e-4);
  DemParams p;
  DemEngine e(s, p);
  // 0.5 * R * sqrt(rho / E)
  EXPECT_NEAR(s.time_step, 0.5 * 2e-4 * std::sqrt(2650 / 1e8), 1e-18);
}

// The stiffer tangential, rolling and twisting modes shorten the step (lib/dem.cpp): by
// sqrt(max(1, ks/kn, 2.5 ks/kn max(1, alpha_r, alpha_tw))); the defaults keep the P-wave step exactly.
TEST(Dem, TimeStepSeesTheStifferModes) {
  Particles p;
  p.resize(2);
  p.radius = {2e-4, 3e-4};
  assign_masses(p, 2650);
  DemParams d;
  const double base = 0.5 * 2e-4 * std::sqrt(2650 / 1e8);  // 0.5 R_min sqrt(rho / E)
  EXPECT_NEAR(critical_time_step(p, d), base, 1e-12 * base);
  d.rolling_stiffness = 30;  // 2.5 * 0.3 * 30 = 22.5
  EXPECT_NEAR(critical_time_step(p, d), base / std::sqrt(22.5), 1e-12 * base);
  d.rolling_stiffness = 1;
  d.twisting_stiffness = 4;  // 2.5 * 0.3 * 4 = 3
  EXPECT_NEAR(critical_time_step(p, d), base / std::sqrt(3.0), 1e-12 * base);
  d.twisting_stiffness = 0;
  d.stiffness_ratio = 2;  // max(2, 2.5 * 2) = 5
  EXPECT_NEAR(critical_time_step(p, d), base / std::sqrt(5.0), 1e-12 * base);
}

TEST(Dem, HeadOnCollisionRestitutionOne) {
  const double r = 1e-4, v0 = 0.01;
  State s = two_spheres(Vec3(2e-3, 2e-3, 2e-3), Vec3(0.7e-3, 1e-3, 1e-3), Vec3(0.7e-3 + 2 * r + 1e-6, 1e-3, 1e-3), r);
  s.particles.velocity[0] = Vec3(v0, 0, 0);
  s.particles.velocity[1] = Vec3(-v0, 0, 0);
  DemParams p = no_damping();
  p.timestep_safety = 0.002;
  DemEngine e(s, p);
  bool touched = false;
  int guard = 0;
  for (;;) {
    e.step();
    if (e.contact_count() > 0) touched = true;
    if (touched && e.contact_count() == 0) break;
    ASSERT_LT(++guard, 200000);
  }
  e.run(5);
  const double vrel = (s.particles.velocity[1] - s.particles.velocity[0]).dot(Vec3(1, 0, 0));
  EXPECT_TRUE(touched);
  EXPECT_NEAR(vrel / (2 * v0), 1.0, 1e-6);  // separating at the approach speed
  EXPECT_NEAR(s.particles.velocity[0][1], 0, 1e-15);
  // momentum conserved
  EXPECT_NEAR((s.particles.velocity[0] + s.particles.velocity[1]).norm(), 0, 1e-15);
}

TEST(Dem, StaticOverlapForceMatchesHand) {
  const double r = 1e-4, dn = 1e-6;
  State s = two_spheres(Vec3(2e-3, 2e-3, 2e-3), Vec3(1e-3, 1e-3, 1e-3), Vec3(1e-3, 1e-3, 1e-3 + 2 * r - dn), r);
  DemEngine e(s, DemParams());
  e.step();
  ParticleContactSummary a = e.particle_contacts(0), b = e.particle_contacts(1);
  const double kn = 1e8 * r;  // E R for equal spheres
  EXPECT_EQ(a.contact_count, 1);
  EXPECT_NEAR(a.force_sum[2], -kn * dn, 1e-12 * kn * dn);
  EXPECT_NEAR(b.force_sum[2], kn * dn, 1e-12 * kn * dn);
  EXPECT_NEAR(a.mean_force, kn * dn, 1e-12 * kn * dn);
  // Love-Weber: sigma_zz = Fn * |l| / V, compression positive
  EXPECT_NEAR(e.stress()(2, 2), kn * dn * (2 * r - dn) / 8e-9, 1e-9 * kn * dn * 2 * r / 8e-9);
  EXPECT_NEAR(e.stress()(0, 0), 0, 1e-12);
}

// A pair straddling each of the 26 faces/edges/corners: contact found with the right shift,
// forces (normal + shear from relative velocity and the cell's strain rate) equal to the hand
// value, equal and opposite.
static void periodic_pairs_case(const Vec3& L, double r) {
  int cases = 0;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if (!dx && !dy && !dz) continue;
        const Vec3 dir(dx, dy, dz);
        const Vec3 u = dir.normalized();
        const double dn = 2e-3 * r;
        const Vec3 xa = 0.5 * L + dir.cwiseProduct(0.5 * L - Vec3::Constant(0.4 * r));
        const Vec3 xb_true = xa + u * (2 * r - dn);
        State s;
        s.cell.edges = L;
        s.cell.reference_edges = L;
        s.cell.strain_rate = Vec3(-2.0, 1.0, -0.5);
        s.servo.mode[0] = s.servo.mode[1] = s.servo.mode[2] = ServoMode::strain_rate;
        s.servo.goal = s.cell.strain_rate;
        Int3 shift;
        const Vec3 xb = s.cell.wrap(xb_true, &shift);
        s.particles.resize(2);
        s.particles.position = {xa, xb};
        s.particles.radius = {r, r};
        s.particles.id = {1, 2};
        s.particles.velocity = {Vec3(1e-3, -2e-3, 3e-3), Vec3(-1e-3, 4e-3, 1e-3)};
        s.particles.angular_velocity = {Vec3(1, 2, 3), Vec3(-2, 1, 0.5)};
        assign_masses(s.particles, 2650);
        DemParams p;
        DemEngine e(s, p);
        const double dt = s.time_step;
        e.step();
        e.sync_to_state();
        ASSERT_EQ(s.contacts.size(), 1u) << "dir " << dir.transpose();
        EXPECT_EQ(s.contacts.i1[0], 0);
        EXPECT_EQ(s.contacts.i2[0], 1);
        EXPECT_EQ(s.contacts.shift[0], shift) << "dir " << dir.transpose();
        // hand value of the force on particle 1 after one step
        const double kn = 1e8 * r, ks = 0.3 * kn;
        const Vec3 n = u;
        const double a = r - dn / 2;
        const Vec3 v1(1e-3, -2e-3, 3e-3), v2(-1e-3, 4e-3, 1e-3), w1(1, 2, 3), w2(-2, 1, 0.5);
        const Vec3 l = u * (2 * r - dn);
        const Vec3 vc = v2 - v1 + Vec3(-2.0, 1.0, -0.5).cwiseProduct(l) - (a * w1 + a * w2).cross(n);
        Vec3 fs = ks * (vc - vc.dot(n) * n) * dt;
        const double cap = kn * dn * std::tan(M_PI / 6);
        if (fs.norm() > cap) fs *= cap / fs.norm();
        const Vec3 f1 = -kn * dn * n + fs;
        const ParticleContactSummary A = e.particle_contacts(0), B = e.particle_contacts(1);
        EXPECT_LT((A.force_sum - f1).norm(), 1e-9 * f1.norm()) << "dir " << dir.transpose();
        EXPECT_LT((A.force_sum + B.force_sum).norm(), 1e-15 * f1.norm());
        EXPECT_GT(fs.norm(), 1e-4 * f1.norm());  // the shear part is really tested
        ++cases;
      }
  EXPECT_EQ(cases, 26);
}

TEST(Dem, PeriodicContactsEveryFaceEdgeCorner) { periodic_pairs_case(Vec3(1.0e-3, 1.2e-3, 1.4e-3), 1e-4); }

TEST(Dem, PeriodicContactsSmallCellTwoBins) {
  // cutoff = 2R + skin = 2.3e-4: 2 bins along x (5e-4), 1 bin along y and z (4.4e-4, 2.4e-4 would be 1)
  periodic_pairs_case(Vec3(5.0e-4, 4.4e-4, 4.2e-4), 1e-4);
}

TEST(NeighbourList, MatchesBruteForceInCellsOfEverySize) {
  for (double Lx : {2.2e-4, 4.5e-4, 7.5e-4, 1.5e-3}) {
    State s = random_loose_packing(150, 1e-4, 2e-4, 0.2, 7);
    // rescale the cell and the positions to the wanted size (radii as drawn, overlaps allowed)
    const Vec3 L(Lx, 1.3 * Lx, 0.9 * std::max(Lx, 4.1e-4));
    for (auto& x : s.particles.position) x = x.cwiseQuotient(s.cell.edges).cwiseProduct(L);
    s.cell.edges = L;
    std::vector<PairKey> a, b;
    find_candidate_pairs(s.cell, s.particles.position, s.particles.radius, 1e-4, a, 2);
    find_candidate_pairs_brute_force(s.cell, s.particles.position, s.particles.radius, 1e-4, b);
    ASSERT_GT(b.size(), 0u) << "L = " << L.transpose();
    ASSERT_EQ(a.size(), b.size()) << "L = " << L.transpose();
    for (size_t k = 0; k < a.size(); ++k) EXPECT_TRUE(a[k] == b[k]);
  }
}

TEST(Dem, TinyCellMultipleImagesForceSum) {
  // one bin per axis; particle 1 touches several images of particle 0
  const double r = 1e-4;
  const Vec3 L(2.1e-4, 3.0e-4, 2.05e-4);
  State s = two_spheres(L, Vec3(0.5e-4, 0.5e-4, 0.5e-4), Vec3(1.55e-4, 1.6e-4, 1.45e-4), r);
  DemParams p;
  p.max_overlap_ratio = 1.0;
  DemEngine e(s, p);
  e.step();
  // brute force reference: sum over every image touching
  Vec3 f = Vec3::Zero();
  int count = 0;
  const Vec3 xa(0.5e-4, 0.5e-4, 0.5e-4), xb(1.55e-4, 1.6e-4, 1.45e-4);
  for (int i = -2; i <= 2; ++i)
    for (int j = -2; j <= 2; ++j)
      for (int k = -2; k <= 2; ++k) {
        const Vec3 l = xb + Vec3(i * L[0], j * L[1], k * L[2]) - xa;
        const double dn = 2 * r - l.norm();
        if (dn > 0) { f += -1e8 * r * dn * l.normalized(); ++count; }
      }
  ASSERT_GT(count, 2);
  const ParticleContactSummary A = e.particle_contacts(0);
  EXPECT_EQ(A.contact_count, count);
  EXPECT_LT((A.force_sum - f).norm(), 1e-9 * A.mean_force * count);
}

TEST(Dem, RejectsCellSmallerThanDiameter) {
  State s = two_spheres(Vec3(1.9e-4, 1e-3, 1e-3), Vec3(0.5e-4, 0.5e-4, 0.5e-4), Vec3(0.5e-4, 5e-4, 5e-4), 1e-4);
  try {
    DemEngine e(s, DemParams());
    FAIL() << "no error";
  } catch (const RuntimeFailure& err) {
    EXPECT_NE(std::string(err.what()).find("own image"), std::string::npos) << err.what();
  }
}

TEST(Dem, BadParametersAreErrors) {
  State s = two_spheres(Vec3(1e-3, 1e-3, 1e-3), Vec3(1e-4, 1e-4, 1e-4), Vec3(5e-4, 5e-4, 5e-4), 1e-4);
  DemParams p;
  p.friction_angle = 95;
  EXPECT_THROW(DemEngine(s, p), ConfigError);
  ServoParams sp;
  sp.stress_tolerance = -1;
  EXPECT_THROW(DemEngine(s, DemParams(), sp), ConfigError);
  s.particles.radius[1] = 0;
  EXPECT_THROW(DemEngine(s, DemParams()), InputError);
}

TEST(Dem, BlowUpOverlappingParticles) {
  State s = two_spheres(Vec3(1e-3, 1e-3, 1e-3), Vec3(4e-4, 5e-4, 5e-4), Vec3(5.5e-4, 5e-4, 5e-4), 1e-4);
  DemEngine e(s, DemParams());
  try {
    e.run(10);
    FAIL() << "no error";
  } catch (const RuntimeFailure& err) {
    const std::string m = err.what();
    EXPECT_NE(m.find("overlap ratio"), std::string::npos) << m;
    EXPECT_NE(m.find("id 10"), std::string::npos) << m;
  }
}

// ---------------------------------------------------------------- servo and dense samples

namespace {

ServoParams fast_servo() {
  ServoParams sp;
  sp.max_strain_rate = 100;
  return sp;
}

// A few hundred spheres (d = 0.2..0.6 mm), loose, compressed isotropically to 100 kPa.
struct Compressed {
  State state;
  bool reached = false;
  int64_t steps = 0;
  double seconds = 0;
};

const Compressed& compressed_sample() {
  static Compressed c = [] {
    Compressed r;
    r.state = random_loose_packing(300, 2e-4, 6e-4, 0.35, 42);
    DemParams p;
    DemEngine e(r.state, p, fast_servo(), 1);
    e.set_isotropic_stress_goal(1e5);
    const double t0 = omp_get_wtime();
    r.steps = e.run_until_goal(400000, 100, &r.reached);
    r.seconds = omp_get_wtime() - t0;
    e.sync_to_state();
    return r;
  }();
  return c;
}

}  // namespace

TEST(DemServo, IsotropicCompressionTo100kPa) {
  const Compressed& c = compressed_sample();
  std::printf("compression: %lld steps, %.2f s, porosity %.3f\n", static_cast<long long>(c.steps), c.seconds,
              c.state.porosity);
  ASSERT_TRUE(c.reached) << "steps " << c.steps << " unbalanced " << c.state.unbalanced_force << " stress "
                         << c.state.stress.diagonal().transpose();
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(c.state.stress(a, a), 1e5, 1e3);
  EXPECT_LT(c.state.unbalanced_force, 1e-3);
  EXPECT_GT(c.state.contacts.size(), 200u);  // a real force network (> 1.3 contacts per particle)
  EXPECT_LT(c.state.porosity, 0.5);
  // the stored strain is consistent with the edges
  for (int a = 0; a < 3; ++a)
    EXPECT_NEAR(c.state.cell.strain[a], std::log(c.state.cell.edges[a] / c.state.cell.reference_edges[a]), 1e-12);
}

TEST(DemServo, StressRecomputedFromSyncedContacts) {
  // Love-Weber stress recomputed by hand from the synced contacts equals the engine's stress
  // (up to the one step between force computation and sync).
  const Compressed& c = compressed_sample();
  const State& s = c.state;
  Mat3 sig = Mat3::Zero();
  for (size_t k = 0; k < s.contacts.size(); ++k) {
    const int i = s.contacts.i1[k], j = s.contacts.i2[k];
    const Vec3 l = s.particles.position[j] + s.contacts.shift[k].cast<double>().cwiseProduct(s.cell.edges) -
                   s.particles.position[i];
    const Vec3 f_on_1 = s.contacts.normal_force[k] + s.contacts.shear_force[k];
    sig -= f_on_1 * l.transpose();
  }
  sig /= s.cell.volume();
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(sig(a, a), s.stress(a, a), 2e3);
}

static State run_steps(State s, int64_t n, int threads) {
  DemEngine e(s, DemParams(), fast_servo(), threads);
  e.run(n);
  e.sync_to_state();
  return s;
}

static void expect_bitwise_equal(const State& a, const State& b) {
  EXPECT_TRUE(same_bits(a.particles.position, b.particles.position));
  EXPECT_TRUE(same_bits(a.particles.velocity, b.particles.velocity));
  EXPECT_TRUE(same_bits(a.particles.angular_velocity, b.particles.angular_velocity));
  EXPECT_TRUE(same_bits(a.contacts.shear_force, b.contacts.shear_force));
  EXPECT_TRUE(same_bits(a.contacts.rolling_moment, b.contacts.rolling_moment));
  EXPECT_EQ(a.contacts.i1, b.contacts.i1);
  EXPECT_EQ(a.contacts.i2, b.contacts.i2);
  EXPECT_EQ(0, std::memcmp(a.cell.edges.data(), b.cell.edges.data(), sizeof(Vec3)));
  EXPECT_EQ(0, std::memcmp(a.cell.strain_rate.data(), b.cell.strain_rate.data(), sizeof(Vec3)));
  EXPECT_EQ(0, std::memcmp(a.stress.data(), b.stress.data(), sizeof(Mat3)));
  EXPECT_EQ(a.step, b.step);
  EXPECT_EQ(a.time, b.time);
}

// Start from the loose sample under fast compression: contacts form and break, the Verlet list is
// rebuilt and particles wrap through the faces during the window.
static State dynamic_start() {
  State s = compressed_sample().state;
  for (size_t i = 0; i < s.particles.size(); ++i)
    s.particles.velocity[i] += Vec3(std::sin(1.0 * i), std::cos(2.0 * i), std::sin(3.0 * i)) * 0.05;
  s.servo.goal = Vec3(1.5e5, 1e5, 0.5e5);
  return s;
}

// Number of particles that crossed a face between a and b.
static int wraps(const State& a, const State& b) {
  int n = 0;
  for (size_t i = 0; i < a.particles.size(); ++i)
    for (int q = 0; q < 3; ++q)
      if (std::abs(a.particles.position[i][q] - b.particles.position[i][q]) > 0.5 * a.cell.edges[q]) ++n;
  return n;
}

TEST(DemRestart, SplitRunBitwiseEqualToOneRun) {
  const State s0 = dynamic_start();
  ASSERT_GT(s0.contacts.size(), 50u);
  const State one = run_steps(s0, 1500, 1);
  State part = run_steps(s0, 700, 1);
  const State copy = part;
  const State two = run_steps(copy, 800, 1);
  expect_bitwise_equal(one, two);
  // something really happened in the window: wraps through faces, contacts made and lost
  EXPECT_GT(wraps(s0, one), 0);
  EXPECT_NE(s0.contacts.size(), one.contacts.size());
}

TEST(DemRestart, CompressedSampleSplitRun) {
  const State& s0 = compressed_sample().state;
  const State one = run_steps(s0, 600, 2);
  const State two = run_steps(run_steps(s0, 250, 2), 350, 2);
  expect_bitwise_equal(one, two);
}

TEST(DemThreads, OneAndTwoThreadsBitwiseEqual) {
  const State s0 = dynamic_start();
  const State a = run_steps(s0, 1000, 1);
  const State b = run_steps(s0, 1000, 2);
  expect_bitwise_equal(a, b);
}

TEST(DemBlowUp, AbsurdTimeStep) {
  State s = compressed_sample().state;
  DemParams p;
  p.timestep_safety = 8;
  DemEngine e(s, p, fast_servo(), 1);
  try {
    e.run(2000);
    FAIL() << "no error";
  } catch (const RuntimeFailure& err) {
    const std::string m = err.what();
    EXPECT_NE(m.find("blow-up at step"), std::string::npos) << m;
  }
}

TEST(DemBlowUp, EnergyCheckCatchesGrowthWithoutOverlapLimit) {
  State s = compressed_sample().state;
  DemParams p;
  p.timestep_safety = 8;
  p.max_overlap_ratio = 1.0;  // only the energy / NaN checks can stop it
  DemEngine e(s, p, fast_servo(), 1);
  EXPECT_THROW(e.run(5000), RuntimeFailure);
}

TEST(DemExternal, UniformForceMeanRemovedGivesNoDrift) {
  State s = compressed_sample().state;
  fixed_cell(s);
  std::vector<Vec3> f(s.particles.size(), Vec3(0, 0, 1e-3));
  DemParams nodamp;
  nodamp.local_damping = 0;  // Cundall damping does not conserve momentum
  DemEngine e(s, nodamp, fast_servo(), 1);
  e.set_external_forces(&f, true);
  const State before = s;
  double m = 0;
  Vec3 p0 = Vec3::Zero();
  for (size_t i = 0; i < s.particles.size(); ++i) {
    p0 += s.particles.mass[i] * s.particles.velocity[i];
    m += s.particles.mass[i];
  }
  e.run(200);
  Vec3 p = -p0;
  for (size_t i = 0; i < s.particles.size(); ++i) p += s.particles.mass[i] * s.particles.velocity[i];
  // without mean removal the centre-of-mass velocity would grow by F t / m
  const double vcm_without = 1e-3 * s.particles.size() * 200 * s.time_step / m;
  EXPECT_LT(std::abs(p[2] / m), 1e-3 * vcm_without);
  // with the raw forces the sample drifts
  State t = before;
  DemEngine e2(t, nodamp, fast_servo(), 1);
  e2.set_external_forces(&f, false);
  e2.run(200);
  Vec3 q = -p0;
  for (size_t i = 0; i < t.particles.size(); ++i) q += t.particles.mass[i] * t.particles.velocity[i];
  EXPECT_GT(q[2] / m, 0.3 * vcm_without);
}

// External forces on 1-3 threads: the same states and the same work input to the bit (the
// external work is summed block by block in particle order, whatever thread owns a block).
static State kernel_sample();
TEST(DemExternal, WorkInputBitwiseEqualOnOneToThreeThreads) {
  const State s0 = kernel_sample();
  std::vector<Vec3> f(s0.particles.size());
  for (size_t i = 0; i < f.size(); ++i)
    f[i] = 1e-4 * Vec3(std::sin(0.7 * i), std::cos(1.3 * i), std::sin(2.1 * i + 0.5));
  State ref;
  double ref_work = 0;
  for (int threads = 1; threads <= 3; ++threads) {
    SCOPED_TRACE(std::to_string(threads) + " threads");
    State s = s0;
    DemEngine e(s, DemParams{}, fast_servo(), threads);
    e.set_external_forces(&f, false);
    e.run(300);
    e.sync_to_state();
    EXPECT_GT(e.work_input(), 0);
    if (threads == 1) {
      ref = s;
      ref_work = e.work_input();
      continue;
    }
    expect_bitwise_equal(ref, s);
    const double w = e.work_input();
    EXPECT_EQ(0, std::memcmp(&ref_work, &w, sizeof w)) << w << " against " << ref_work << " on one thread";
  }
}

TEST(DemLaw, RollingMomentOpposesRelativeRotation) {
  const double r = 1e-4, dn = 1e-6;
  State s = two_spheres(Vec3(2e-3, 2e-3, 2e-3), Vec3(1e-3, 1e-3, 1e-3), Vec3(1e-3 + 2 * r - dn, 1e-3, 1e-3), r);
  s.particles.angular_velocity[0] = Vec3(0, 0, 1);
  DemParams p = no_damping();
  p.friction_angle = 0;       // no shear force: only the rolling moment acts
  p.rolling_friction = 100;   // no cap in one step
  DemEngine e(s, p);
  const double dt = s.time_step;
  e.step();
  const double kr = 1.0 * 0.3 * (1e8 * r) * r * r;  // alpha_r Ks R1 R2
  const double I = 0.4 * s.particles.mass[0] * r * r;
  const double mr = -kr * 1.0 * dt;  // moment on 1 = Kr (w2 - w1) dt, along z
  EXPECT_NEAR(s.particles.angular_velocity[0][2], 1.0 + mr / I * dt, 1e-12);
  EXPECT_NEAR(s.particles.angular_velocity[1][2], -mr / I * dt, 1e-12);
  EXPECT_LT(s.particles.angular_velocity[0][2], 1.0);
  EXPECT_GT(s.particles.angular_velocity[1][2], 0.0);
  // the twisting part (w along n) gets no moment
  State t = two_spheres(Vec3(2e-3, 2e-3, 2e-3), Vec3(1e-3, 1e-3, 1e-3), Vec3(1e-3 + 2 * r - dn, 1e-3, 1e-3), r);
  t.particles.angular_velocity[0] = Vec3(1, 0, 0);
  DemEngine e2(t, p);
  e2.step();
  EXPECT_EQ(t.particles.angular_velocity[0][0], 1.0);
}

TEST(DemLaw, TwistingMomentOpposesRelativeTwist) {
  // Particle 1 spins about the contact normal (x): with alpha_tw = 2 it gets -Ktw w dt n after one
  // step and particle 2 the opposite; with the default alpha_tw = 0 nothing (the paper's law).
  const double r = 1e-4, dn = 1e-6, w0 = 1.0;
  DemParams p = no_damping();
  p.friction_angle = 0;
  p.rolling_friction = 100;
  p.twisting_stiffness = 2;
  State s = two_spheres(Vec3(2e-3, 2e-3, 2e-3), Vec3(1e-3, 1e-3, 1e-3), Vec3(1e-3 + 2 * r - dn, 1e-3, 1e-3), r);
  s.particles.angular_velocity[0] = Vec3(w0, 0, 0);
  DemEngine e(s, p);
  const double dt = s.time_step;
  e.step();
  const double ktw = 2.0 * 0.3 * (1e8 * r) * r * r;  // alpha_tw Ks R1 R2
  const double I = 0.4 * s.particles.mass[0] * r * r;
  const double mt = ktw * (0 - w0) * dt;  // along n = +x, on particle 1
  EXPECT_NEAR(s.particles.angular_velocity[0][0], w0 + mt / I * dt, 1e-12);
  EXPECT_NEAR(s.particles.angular_velocity[1][0], -mt / I * dt, 1e-12);
  EXPECT_LT(s.particles.angular_velocity[0][0], w0);
  EXPECT_EQ(s.particles.angular_velocity[0][1], 0.0);
  EXPECT_EQ(s.particles.angular_velocity[0][2], 0.0);
  e.sync_to_state();
  ASSERT_EQ(s.contacts.twisting_moment.size(), 1u);
  EXPECT_NEAR(s.contacts.twisting_moment[0], mt, 1e-12 * std::abs(mt));
  // cap: eta_tw = 0 keeps the moment at zero; the spin is untouched
  p.twisting_friction = 0;
  State c = two_spheres(Vec3(2e-3, 2e-3, 2e-3), Vec3(1e-3, 1e-3, 1e-3), Vec3(1e-3 + 2 * r - dn, 1e-3, 1e-3), r);
  c.particles.angular_velocity[0] = Vec3(w0, 0, 0);
  DemEngine ec(c, p);
  ec.step();
  EXPECT_EQ(c.particles.angular_velocity[0][0], w0);
  // swapping the particles' slots gives the same moment (the scalar is along n)
  p.twisting_friction = -1;
  State w = two_spheres(Vec3(2e-3, 2e-3, 2e-3), Vec3(1e-3 + 2 * r - dn, 1e-3, 1e-3), Vec3(1e-3, 1e-3, 1e-3), r);
  w.particles.angular_velocity[1] = Vec3(w0, 0, 0);
  DemEngine ew(w, p);
  ew.step();
  EXPECT_NEAR(w.particles.angular_velocity[1][0], w0 + mt / I * dt, 1e-12);
  ew.sync_to_state();
  EXPECT_NEAR(w.contacts.twisting_moment[0], mt, 1e-12 * std::abs(mt));
}

TEST(DemRestart, TwistingHistorySplitRunBitwiseEqual) {
  DemParams p;
  p.twisting_stiffness = 2;
  p.rolling_friction = 0.05;
  auto run = [&](State s, int64_t n) {
    DemEngine e(s, p, fast_servo(), 1);
    e.run(n);
    e.sync_to_state();
    return s;
  };
  const State s0 = dynamic_start();
  const State one = run(s0, 900);
  const State two = run(run(s0, 400), 500);
  expect_bitwise_equal(one, two);
  ASSERT_EQ(one.contacts.twisting_moment.size(), one.contacts.size());
  EXPECT_EQ(one.contacts.twisting_moment, two.contacts.twisting_moment);
  double mx = 0;
  for (double m : one.contacts.twisting_moment) mx = std::max(mx, std::abs(m));
  EXPECT_GT(mx, 0.0);  // the history is really exercised
  // without a twisting stiffness the law is the paper's: no twisting moments are kept
  const State plain = run_steps(s0, 300, 1);
  for (double m : plain.contacts.twisting_moment) EXPECT_EQ(m, 0.0);
  // switching the twist off drops the history (it would otherwise be written back stale)
  State t = one;
  DemParams off = p;
  off.twisting_stiffness = 0;
  DemEngine e(t, off, fast_servo(), 1);
  e.sync_to_state();
  for (double m : t.contacts.twisting_moment) EXPECT_EQ(m, 0.0);
}

TEST(DemNeighbours, ContactForcesSurviveARebuildOnTheLastStep) {
  // A Verlet rebuild at the end of a step must keep the step's contact forces: the detachment
  // check (particle_contacts) and unbalanced_force() read them after run() returns.
  State s = dynamic_start();
  DemParams p;
  p.verlet_skin = 0.05;  // frequent rebuilds
  DemEngine e(s, p, fast_servo(), 1);
  int found = 0;
  for (int k = 0; k < 3000 && found < 3; ++k) {
    const int64_t before = e.timings().rebuilds;
    e.step();
    if (e.timings().rebuilds == before) continue;
    ++found;
    const auto c = e.all_particle_contacts();
    int64_t with = 0, counted = 0;
    double sum_mean = 0;
    for (const auto& q : c) {
      counted += q.contact_count;
      if (q.contact_count > 0) {
        ++with;
        EXPECT_GT(q.mean_force, 0.0);
        sum_mean += q.mean_force;
      }
    }
    EXPECT_EQ(counted, static_cast<int64_t>(2 * e.contact_count()));
    EXPECT_GT(with, 0);
    EXPECT_LT(e.unbalanced_force(), 1.0);
    // the same forces as recomputed from the synced contacts (geometry one step later: close)
    State t = s;
    e.sync_to_state();
    std::vector<double> fsum(t.particles.size(), 0.0);
    std::vector<int> n(t.particles.size(), 0);
    for (size_t k2 = 0; k2 < s.contacts.size(); ++k2) {
      const double f = (s.contacts.normal_force[k2] + s.contacts.shear_force[k2]).norm();
      fsum[s.contacts.i1[k2]] += f; n[s.contacts.i1[k2]]++;
      fsum[s.contacts.i2[k2]] += f; n[s.contacts.i2[k2]]++;
    }
    double sum_synced = 0;
    for (size_t i = 0; i < fsum.size(); ++i) if (n[i]) sum_synced += fsum[i] / n[i];
    EXPECT_NEAR(sum_mean, sum_synced, 0.05 * sum_synced);
  }
  EXPECT_EQ(found, 3);
}

TEST(DemLaw, CohesionHoldsTensionUntilStrength) {
  const double r = 1e-4, v = 1e-4;
  for (double coh : {0.0, 2e4}) {
    State s = two_spheres(Vec3(2e-3, 2e-3, 2e-3), Vec3(1e-3, 1e-3, 1e-3), Vec3(1e-3 + 2 * r - 1e-8, 1e-3, 1e-3), r);
    assign_masses(s.particles, 2.65e7);  // heavy: the imposed pulling speed dominates the bond force
    DemParams p;
    p.cohesion = coh;
    DemEngine e(s, p);
    double max_tension = 0;
    bool had_tension_contact = false;
    int steps = 0;
    for (; steps < 200000; ++steps) {
      // pull apart at constant speed
      s.particles.velocity[0] = Vec3(-v, 0, 0);
      s.particles.velocity[1] = Vec3(v, 0, 0);
      e.step();
      if (e.contact_count() == 0 && steps > 2) break;
      const double fx = e.particle_contacts(0).force_sum[0];  // > 0: particle 1 pulled towards 2
      if (fx > 0) { had_tension_contact = true; max_tension = std::max(max_tension, fx); }
    }
    ASSERT_LT(steps, 200000) << "cohesion " << coh << " max tension " << max_tension << " contacts "
                             << e.contact_count();
    if (coh == 0) {
      EXPECT_FALSE(had_tension_contact);
    } else {
      EXPECT_TRUE(had_tension_contact);
      EXPECT_LE(max_tension, coh * r * r * (1 + 1e-12));
      EXPECT_GT(max_tension, 0.7 * coh * r * r);  // it really held close to the strength
    }
  }
}

TEST(DemParams, DeclaredInSchemaWithRanges) {
  ConfigSchema schema;
  DemParams p;
  ServoParams sp;
  p.declare(schema);
  sp.declare(schema);
  schema.apply_json(nlohmann::json{{"dem", {{"friction_angle", 20.0}}}, {"servo", {{"gain", 0.1}}}}, "test");
  EXPECT_EQ(p.friction_angle, 20.0);
  EXPECT_EQ(sp.gain, 0.1);
  EXPECT_THROW(schema.apply_json(nlohmann::json{{"dem", {{"friction_angle", 95.0}}}}, "test"), ConfigError);
  EXPECT_THROW(schema.apply_json(nlohmann::json{{"servo", {{"stress_tolerance", 0.0}}}}, "test"), ConfigError);
  EXPECT_NO_THROW(p.validate());
}

TEST(DemServo, MixedAxesTriaxialLoading) {
  // axis z strain-controlled (compression), x and y held at 100 kPa: the deviator grows while the
  // lateral stresses stay near their goal.
  State s = compressed_sample().state;
  DemEngine e(s, DemParams(), fast_servo(), 1);
  e.set_stress_goal(0, 1e5);
  e.set_stress_goal(1, 1e5);
  e.set_strain_rate_goal(2, -5.0);
  const double ez0 = s.cell.strain[2];
  e.run(4000);
  // L *= 1 + rate dt per step
  EXPECT_NEAR(s.cell.strain[2] - ez0, 4000 * std::log1p(-5.0 * s.time_step), 1e-11);
  EXPECT_GT(e.stress()(2, 2), 1.2e5);
  EXPECT_NEAR(e.stress()(0, 0), 1e5, 0.1e5);
  EXPECT_NEAR(e.stress()(1, 1), 1e5, 0.1e5);
  EXPECT_GT(s.cell.strain_rate[0], 0);  // lateral extension under axial compression
}

// The vector kernels (eight pairs per AVX-512 batch where the CPU has it, four per batch) against
// the scalar reference kernel (contact_law.h pair by pair), and the thread counts against each
// other, bitwise: a sample of
// 1,200 spheres (five blocks of particles, so that 2 and 3 threads get ranges with pairs reaching
// into later ranges and own pairs computed before the barrier) compressed fast from loose, with
// sliding, capped rolling and capped twisting moments, and a second law with cohesion under
// extension (bonded contacts in tension, broken bonds).
static State kernel_run(const State& s0, DemParams p, const std::string& kernel, int threads, double rate,
                        std::vector<ParticleContactSummary>* summaries = nullptr,
                        const std::string& cross_stores = "auto") {
  State s = s0;
  p.kernel = kernel;
  p.cross_stores = cross_stores;
  ServoParams sp;
  sp.max_strain_rate = 200;
  DemEngine e(s, p, sp, threads);
  e.set_stress_goal(0, 1e5);
  e.set_stress_goal(1, 1e5);
  e.set_strain_rate_goal(2, rate);
  e.run(800);
  e.sync_to_state();
  if (summaries) *summaries = e.all_particle_contacts();
  s.unbalanced_force = e.unbalanced_force();
  return s;
}

// The kernels' sample: 1,200 spheres compressed to 1e5 Pa on one thread (five blocks of particles).
// Made once and copied to each test that uses it.
static State kernel_sample() {
  static const State sample = [] {
    State s0 = random_loose_packing(1200, 2e-4, 6e-4, 0.52, 7);
    DemParams p;
    DemEngine e(s0, p, fast_servo(), 1);  // works on s0 in place
    e.set_isotropic_stress_goal(1e5);
    e.run(3000);
    e.sync_to_state();
    return s0;
  }();
  return sample;
}

TEST(DemKernel, VectorAndScalarKernelsAndThreadCountsBitwiseEqual) {
  const State s0 = kernel_sample();
  ASSERT_GT(s0.contacts.size(), 1000u);
  DemParams twist;
  twist.friction_angle = 20;
  twist.rolling_friction = 0.05;
  twist.twisting_stiffness = 2;
  twist.twisting_friction = 0.05;
  DemParams coh;
  coh.cohesion = 5e4;
  for (const auto& [p, rate] : {std::make_pair(twist, -20.0), std::make_pair(coh, 20.0)}) {
    std::vector<ParticleContactSummary> ref_sum, sum;
    const State ref = kernel_run(s0, p, "scalar", 1, rate, &ref_sum);
    // (kernel, threads); dem.cross_stores auto runs both store modes in 800 steps (windows of 64)
    std::vector<std::pair<std::string, int>> runs;
    for (const std::string k : {"vector4", "vector8", "vector"})
      if (dem_kernel_available(k))
        for (int threads = 1; threads <= 3; ++threads) runs.emplace_back(k, threads);
    runs.emplace_back("scalar", 2);
    if (!dem_kernel_available("vector8")) std::printf("this CPU has no AVX-512: kernel vector8 not checked\n");
    for (const auto& [kernel, threads] : runs) {
      SCOPED_TRACE(kernel + " kernel, " + std::to_string(threads) + " threads, cohesion " + std::to_string(p.cohesion));
      const State s = kernel_run(s0, p, kernel, threads, rate, &sum);
      expect_bitwise_equal(ref, s);
      // the observables of the last step: every contact's force (summaries, unbalanced force)
      EXPECT_EQ(ref.unbalanced_force, s.unbalanced_force);
      ASSERT_EQ(ref_sum.size(), sum.size());
      for (size_t i = 0; i < sum.size(); ++i) {
        EXPECT_EQ(0, std::memcmp(ref_sum[i].force_sum.data(), sum[i].force_sum.data(), sizeof(Vec3))) << "particle " << i;
        EXPECT_EQ(ref_sum[i].mean_force, sum[i].mean_force) << "particle " << i;
        EXPECT_EQ(ref_sum[i].contact_count, sum[i].contact_count) << "particle " << i;
      }
      EXPECT_TRUE(same_bits(ref.contacts.normal_force, s.contacts.normal_force));
      EXPECT_EQ(ref.contacts.twisting_moment, s.contacts.twisting_moment);
    }
    // the run reached the law's branches: contacts sliding at the Coulomb cap, rolling moments
    // at theirs, and (with cohesion) contacts in tension
    const double tphi = std::tan(p.friction_angle * M_PI / 180);
    int sliding = 0, rolling = 0, tension = 0;
    for (size_t c = 0; c < ref.contacts.size(); ++c) {
      const double fn = ref.contacts.normal_force[c].norm();
      const double rmin = std::min(ref.particles.radius[ref.contacts.i1[c]], ref.particles.radius[ref.contacts.i2[c]]);
      const bool pull = ref.contacts.normal_force[c].dot(ref.contacts.normal[c]) > 0;  // force on 1 along 1 -> 2
      tension += pull;
      const double cap = (pull ? 0.0 : fn) + p.cohesion * rmin * rmin;
      if (ref.contacts.shear_force[c].norm() >= cap * tphi * (1 - 1e-9)) ++sliding;
      if (ref.contacts.rolling_moment[c].norm() >= cap * p.rolling_friction * rmin * (1 - 1e-9)) ++rolling;
    }
    std::printf("cohesion %g: %d sliding, %d rolling at the cap, %d in tension of %zu contacts\n", p.cohesion, sliding, rolling, tension, ref.contacts.size());
    EXPECT_GT(sliding, 10) << "cohesion " << p.cohesion;
    EXPECT_GT(rolling, 10) << "cohesion " << p.cohesion;
    if (p.cohesion > 0) {
      EXPECT_GT(tension, 10);
    }
  }
}

// dem.cross_stores cached and streaming (each mode alone; auto switches between them above) on two
// and three threads: the states and the contact summaries of one thread, to the bit.
TEST(DemKernel, CrossStoresBitwiseEqual) {
  const State s0 = kernel_sample();
  DemParams p;
  p.rolling_friction = 0.05;
  p.twisting_stiffness = 2;
  std::vector<ParticleContactSummary> ref_sum, sum;
  const State ref = kernel_run(s0, p, "vector", 1, -20.0, &ref_sum);
  for (const std::string stores : {"cached", "streaming"})
    for (int threads = 2; threads <= 3; ++threads) {
      SCOPED_TRACE("cross_stores " + stores + ", " + std::to_string(threads) + " threads");
      const State s = kernel_run(s0, p, "vector", threads, -20.0, &sum, stores);
      expect_bitwise_equal(ref, s);
      ASSERT_EQ(ref_sum.size(), sum.size());
      for (size_t i = 0; i < sum.size(); ++i)
        EXPECT_EQ(0, std::memcmp(ref_sum[i].force_sum.data(), sum[i].force_sum.data(), sizeof(Vec3))) << "particle " << i;
    }
}

// A team smaller than the engine planned for (here: run from inside an inactive nested region, so
// the engine's parallel region gets one thread although it planned three ranges with their cross
// pairs, halo and packed slots): the scan path gives the same bits as one thread.
TEST(DemKernel, SmallerTeamThanPlannedGivesTheSameBits) {
  const State s0 = kernel_sample();
  DemParams p;
  const State ref = kernel_run(s0, p, "vector", 1, -20.0);
  const int levels = omp_get_max_active_levels();
  omp_set_max_active_levels(1);
  State s;
  int team = 0;
#pragma omp parallel num_threads(2)
  {
#pragma omp master
    {
      s = kernel_run(s0, p, "vector", 3, -20.0);
#pragma omp parallel num_threads(3)
      {
#pragma omp master
        team = omp_get_num_threads();
      }
    }
  }
  omp_set_max_active_levels(levels);
  ASSERT_EQ(team, 1) << "the nested region was not reduced to one thread";
  expect_bitwise_equal(ref, s);
}

TEST(DemKernel, KernelChoiceIsChecked) {
  DemParams p;
  p.kernel = "simd";
  EXPECT_THROW(p.validate(), ConfigError);
  for (const std::string k : {"vector", "vector8", "vector4", "scalar"}) {
    p.kernel = k;
    EXPECT_NO_THROW(p.validate()) << k;
  }
}

// The AVX-512 kernel asked for on a CPU without AVX-512: a clear refusal naming the key, not an
// illegal instruction.
TEST(DemKernel, Vector8RefusedWithoutAvx512) {
  if (dem_kernel_available("vector8")) GTEST_SKIP() << "this CPU has AVX-512";
  State s = random_loose_packing(200, 2e-4, 6e-4, 0.52, 3);
  DemParams p;
  p.kernel = "vector8";
  try {
    DemEngine e(s, p, ServoParams(), 1);
    FAIL() << "vector8 accepted without AVX-512";
  } catch (const ConfigError& err) {
    EXPECT_NE(std::string(err.what()).find("dem.kernel"), std::string::npos) << err.what();
  }
}
