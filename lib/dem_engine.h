// DEM engine internals (dem layer, NOT for callers: use dem.h). The state behind DemEngine and the
// files that work on it:
//   dem_engine.cpp  construction, contact loading, Verlet list rebuild, contact summaries, sync
//   dem_step.cpp    the step kernel: fused forces + gather + integration, then the end of the step;
//                   its code is dem_step_kernel.inc, compiled there once per lane count (4, and 8
//                   for AVX-512), the one the CPU runs chosen by derive() (dem.kernel)
//   dem_servo.cpp   the per-axis stress / strain-rate servo and its goals
//   dem_checks.cpp  input checks, blow-up (overlap, non-finite, energy), equilibrium (unbalanced
//                   force, servo goal reached)
//   dem.cpp         parameters, time step, mean-force removal and the public DemEngine wrapper
// Conventions, units and the bitwise-determinism rules are those of dem.h.
#pragma once
#include <utility>
#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "dem.h"
#include "neighbor_list.h"
#include "state.h"
#include "step_team.h"
#include "vec3.h"

namespace suff {
namespace dem_detail {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr long kBlock = 256;           // particles per reduction block (fixed: thread-independent)
constexpr int64_t kEnergyCheckEvery = 100;

std::string fmt(double v);  // 6 significant digits, for messages

// A cross pair's outputs that its own range adds after the barrier (force and torque on its i1,
// branch, 1/|branch|^2), stored by its computer before the barrier in the range's pair order.
struct CrossOut {
  Vec3 f1, t1, br;
  double id2;
};

// Per-block sums of one step, reduced in block order (thread-independent).
struct BlockSums {
  double sigma[9];
  double stiff[3];
  double ext_work;
  double max_disp2;
  int64_t contacts;
  int any_wrap;
  int32_t bad_slot;  // first slot with a non-finite value, -1 if none
};

}  // namespace dem_detail

class DemEngineImpl {
 public:
  DemEngineImpl(State& s, const DemParams& p, const ServoParams& sp, int threads);  // dem_engine.cpp

  State& st;
  Particles& P;
  DemParams prm;
  ServoParams sprm;
  int nt = 1;
  int lanes = 4;  // the vector kernel's lanes (8: AVX-512, dem.kernel vector or vector8), set by derive()

  // derived constants
  double tan_phi = 0, skin_abs = 0, rmax = 0, cutoff = 0;
  std::vector<double> inv_mass, inv_inertia;
  std::vector<Vec3> disp;
  std::vector<std::array<int8_t, 3>> wrapd;

  // Verlet pairs (sorted by key) with history and per-step outputs
  std::vector<PairKey> key;
  std::vector<uint8_t> active;
  // f1: force on particle 1 of each contact, complete after the last step of run() (keep_forces);
  // on other steps only for the own pairs computed before the barrier (t1, t2, branch and
  // branch_inv_d2 too; a planned step's cross pairs go to cross_out and the packed slots)
  std::vector<Vec3> shear, roll, f1, t1, t2, branch;
  bool keep_forces = true;
  std::vector<double> twist;           // twisting moment on particle 1 along n (scalar, N m)
  std::vector<double> kn, kr;
  std::vector<double> branch_inv_d2;   // 1/|branch|^2 of the pairs computed before the barrier
  std::vector<int32_t> adj_start, adj;  // per particle p: the pairs where p is i2, in key order
  std::vector<int32_t> first_pair;      // pairs of particle p as i1: [first_pair[p], first_pair[p+1])
  // The threads' work (dem_step.cpp). At each rebuild: thread t steps the blocks
  // [thread_blocks[t], thread_blocks[t + 1]) (about equal numbers of pairs); its pairs reaching
  // into a later range are cross_pairs[cross_start[t] .. cross_start[t + 1]). Every step, before
  // the barrier, thread t computes those and its own pairs below pre_pairs[t]; pre_extra[t] (own
  // pairs added to the count that would even out the work, learned from the measured times of
  // the steps) evens out the arrival at the barrier. None of it changes a result, only the time.
  std::vector<long> thread_blocks;
  std::vector<int32_t> cross_pairs, cross_start, pre_pairs;
  std::vector<double> pre_extra, pre_base;
  std::vector<double> thread_times;  // per thread and step: start, barrier, end (omp_get_wtime)
  std::unique_ptr<StepTeam> step_team;  // the step's threads (made at the first step on several)
  // dem.cross_stores = auto: the step's cross-core stores are streaming or cached, whichever gave
  // the shorter steps. Each is run for windows of kStoreWindow steps; a window's mean step time
  // updates that mode's estimate (weight kStoreWeight); the mode without an estimate runs next,
  // else the one with the lower estimate, except that every kStoreRetry-th window runs the other
  // (the cores' distance can change while a run goes on: a VM's vCPUs move). Time only.
  static constexpr int64_t kStoreWindow = 64;
  static constexpr int64_t kStoreRetry = 32;
  static constexpr double kStoreWeight = 0.5;
  struct StoreChooser {
    double estimate[2] = {0, 0};  // mean step seconds: cached, streaming
    bool known[2] = {false, false};
    int mode = 0;                 // 1: streaming
    double sum = 0;
    int64_t steps = 0, windows = 0;
  } stores;
  bool streaming_stores() const;
  void learn_stores(double step_seconds);
  // The halo is refilled from X, V, W by the owners of its particles at the start of the next step
  // (after each rebuild and at each run(): a caller may have changed the particles between runs).
  bool halo_stale = true;
  // The cross pairs' contributions to their i2, packed by their owner before the barrier in the
  // order the owner of i2 adds them after it: cross pair cross_order[e] goes to slot
  // cross_order_slot[e]; particle p (of a later range) reads the slots [gather_start[p], gather_start[p + 1]).
  std::vector<int32_t> gather_start;
  // The order in which thread t computes its cross pairs before the barrier: the same pairs sorted
  // by (i2, pair), cross_order[cross_start[t] .. cross_start[t + 1]), with their packed slots
  // (ascending: the slots follow i2, then key order) and their i2's halo slots. The halo: a copy of
  // the position, velocity and spin of every particle that is the i2 of a cross pair, by slot
  // (halo_slot[p], -1 for the others; slots ascending with p), as halo[3 s], halo[3 s + 1],
  // halo[3 s + 2]; written by the particle's owner as it integrates, read by the earlier threads
  // before the barrier. So everything that crosses from one core to the other is read and written
  // in order, a stream the prefetchers follow, instead of scattered lines of X, V and W (measured:
  // a cache line takes 160-220 ns between this VM's two cores). Values are exact copies: no result
  // changes.
  std::vector<int32_t> cross_order, cross_order_slot, cross_order_halo, halo_slot;
  // The outputs of cross pair cross_pairs[j] that its own range adds after the barrier, at j
  // (cross_out[cross_order_pos[e]] for cross_order[e]): one compact array read in order, instead
  // of five per-pair arrays whose lines are scattered over the range's pairs.
  std::vector<int32_t> cross_order_pos;
  std::vector<dem_detail::CrossOut> cross_out;
  std::vector<Vec3> halo;
  std::vector<Vec3> packed_f, packed_t;
  std::vector<uint8_t> packed_active;
  std::vector<Vec3> acc_f, acc_t;       // per particle: force / torque sums of the step (zero between steps)
  Vec3 edges_at_rebuild{1, 1, 1};
  double max_disp = 0;

  const std::vector<Vec3>* ext = nullptr;
  bool ext_remove_mean = false;

  Mat3 stress = Mat3::Zero();
  Vec3 stiffness{0, 0, 0};
  mutable double unbalanced = 0;
  mutable bool unbalanced_valid = true;
  std::vector<Vec3> resultant;  // per particle: contact + external force of the last step
  size_t n_contacts = 0;
  double start_energy = 0, work_in = 0;
  int64_t steps_run = 0;
  DemTimings tm;
  std::vector<dem_detail::BlockSums> blocks;
  std::vector<PairKey> scratch;
  std::vector<double> tmax;
  std::vector<long> targ;

  // dem_engine.cpp: set-up, contacts, neighbour list, outputs
  void derive();              // derived constants and per-particle arrays from prm and the particles
  void load_contacts();       // wrap positions into [0, L), load state.contacts as history
  void drop_twist_if_off();   // no twisting history without a twisting stiffness
  void rebuild();             // new Verlet list, history moved over by key, adjacency
  long block_first_pair(long b) const;  // the first pair of block b (its i1 in the block or later)
  void balance_threads();     // thread_blocks, cross pairs and pre_base from the pair counts
  void learn_balance();       // pre_extra and pre_pairs from the times of the last step
  void run(int64_t steps);
  ParticleContactSummary summary(size_t p) const;
  size_t rest_rattlers();     // DemEngine::rest_rattlers
  void sync();
  size_t memory() const;

  // dem_step.cpp: the step kernel
  void step_fused();          // forces, gather and integration of one step (all threads)
  void finish_step();         // reductions, work, wrap fix, cell, servo, checks, Verlet criterion

  // dem_servo.cpp
  void servo_update();        // strain rates of the next step from this step's stress

  // dem_checks.cpp: checks
  void check_particles() const;
  void check_cell() const;
  // Blow-up: the largest overlap ratio of the step (pair warg, -1 if none tracked) against
  // dem.max_overlap_ratio; a non-finite particle (slot, -1 if none).
  void check_overlap(double worst, long warg) const;
  void check_finite(int32_t bad_slot) const;
  // Blow-up: kinetic + elastic energy against max_energy_growth x (start energy + work input),
  // every kEnergyCheckEvery steps.
  void check_energy() const;
  double kinetic() const;
  double elastic_energy_from_geometry() const;
  // Equilibrium.
  double unbalanced_force() const;
  bool goal_reached() const;
  double goal_distance() const;  // max of unbalanced / tolerance and |stress - goal| / tolerance
  std::pair<double, double> stress_error(int axis) const;  // |stress - goal|, the error allowed
};

}  // namespace suff
