// DEM step kernel (dem layer, see dem_engine.h): one leapfrog step of forces, gather and
// integration, fused for cache locality, then the end of the step (reductions, boundary work,
// wrap fix, cell deformation, servo, checks, Verlet criterion).
//
// Pairs are sorted by i1, so once the pairs of a block of particles are computed, every pair
// touching a particle of that block is known (a pair (q, p) has q < p) and the block can be
// integrated while its data is still in cache; later pairs never read those particles. Each pair
// adds its force and torques straight into per-particle accumulators (acc_f, acc_t) of both
// particles, so every particle sums its contacts in pair-key order. With several threads, each
// owns a contiguous range of blocks; the pairs that reach into a later range are computed first
// (phase 0, before a barrier; their outputs stored in compact arrays, in the order each owner reads
// them) and then added by both owners at their place in pair-key order, so results do not depend
// on the thread count nor on when the Verlet list was rebuilt.
// The vector types are local to this file (inline functions of an anonymous namespace): the
// AVX argument-passing ABI note of a build without AVX does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"
#include <immintrin.h>
#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include "contact_law.h"
#include "dem_engine.h"

namespace suff {

using namespace dem_detail;

namespace {

#define DEM_INLINE inline __attribute__((always_inline))

// The stress sums' columns (lane-independent).
typedef double d4 __attribute__((vector_size(32)));
DEM_INLINE d4 splat4(double v) { return d4{v, v, v, v}; }

// Where the law's per-contact outputs go when they are read after the barrier or later in the step:
// at the pair's index. Otherwise they go to a chunk position (ChunkOut below, the thread's buffer,
// summed at once), and the force on 1 goes to the pair as well on the last step of a run (keep_f1),
// for the observables.
struct Outs {
  Vec3* f1;
  Vec3* t1;
  Vec3* t2;
  Vec3* br;
  double* id2;
};
constexpr int32_t kChunk = 256;  // pairs per chunk of the law (its outputs stay in L1)

// Lines another core read in the last step, written in order (the halo, the packed slots): their
// ownership asked for this many slots ahead, so that the cores' hand-offs overlap (x86 PREFETCHW,
// a no-op on processors without it; it changes no result, only the time).
constexpr int32_t kPrefetchSlots = 8;
// The address `ahead` bytes after p (which may lie past the array's end: a prefetch never faults,
// and the address is formed as an integer, not as a pointer past the array).
DEM_INLINE void prefetch_for_write(const void* p, size_t ahead) {
  const uintptr_t a = reinterpret_cast<uintptr_t>(p) + ahead;
  asm volatile("prefetchw (%0)" : : "r"(a));
}
// *p = v by non-temporal stores (dem.cross_stores = streaming): to memory through the core's
// write-combining buffers, without owning the line first; the lines are written whole, in order.
// An _mm_sfence() orders them before the barrier that lets another core read them.
DEM_INLINE void stream_store(Vec3* p, const Vec3& v) {
  long long b[3];
  std::memcpy(b, v.data(), sizeof b);
  long long* d = reinterpret_cast<long long*>(p->data());
  _mm_stream_si64(d, b[0]);
  _mm_stream_si64(d + 1, b[1]);
  _mm_stream_si64(d + 2, b[2]);
}

// The law's outputs of one chunk (a thread's buffer, summed at once), by component, so that the
// vector law stores a component of its four lanes with one store. Entry e belongs to the chunk's
// e-th computed pair; the entries of pairs that are not contacts hold anything and are never read.
struct ChunkOut {
  alignas(32) double f1[3][kChunk];
  alignas(32) double t1[3][kChunk];
  alignas(32) double t2[3][kChunk];
  alignas(32) double br[3][kChunk];
  alignas(32) double id2[kChunk];
  static Vec3 at(const double (&a)[3][kChunk], int32_t e) { return Vec3(a[0][e], a[1][e], a[2][e]); }
  static void put(double (&a)[3][kChunk], int32_t e, const Vec3& v) {
    a[0][e] = v[0];
    a[1][e] = v[1];
    a[2][e] = v[2];
  }
};

// A block's stress and stiffness sums while its pairs are summed, in vector registers (the sums of a
// block run over its contacts in pair order, one after the other: kept in memory, every term waited
// for the store of the one before). col[c] holds sigma's column c in its first three lanes.
struct StressSums {
  d4 col[3] = {splat4(0), splat4(0), splat4(0)};
  d4 stiff = splat4(0);
  int64_t contacts = 0;
};

// What the contact law gives back for one pair.
struct PairOut {
  Vec3 f, tq1, tq2, l;
  double inv_d2, dn, rmin;
};

// One step's view of the engine: raw arrays and the constants of the step, set up once per step
// by DemEngineImpl::step_fused; the kernels (StepKernel, of either lane count) add the work.
struct StepData {
  size_t n;
  // particles
  Vec3* X;
  Vec3* V;
  Vec3* W;
  const double* R;
  const double* M;    // masses
  const double* IM;   // inverse masses
  const double* II;   // inverse moments of inertia
  Vec3* DISP;         // displacement since the last rebuild
  std::array<int8_t, 3>* WR;  // wrap of the step
  Vec3* RES;          // resultant force of the step
  Vec3* AF;
  Vec3* AT;
  // pairs
  const PairKey* K;
  uint8_t* A;
  Vec3* SH;
  Vec3* RO;
  double* TW;
  Vec3* F1;
  Vec3* T1;
  Vec3* T2;
  Vec3* BR;
  double* ID2;
  const double* KN;
  const double* KR;
  const int32_t* FP;
  const int32_t* AS;
  const int32_t* AD;
  BlockSums* BL;
  long nblocks;
  int T;             // threads
  const long* RB;    // thread t's blocks: [RB[t], RB[t + 1])
  const int32_t* PRE;  // thread t computes its own pairs below PRE[t] before the barrier
  StepTeam* TEAM;      // the team of T threads to run on (nullptr: an OpenMP region)
  const int32_t* CP;   // the cross pairs of thread t: CP[CS[t] .. CS[t + 1])
  const int32_t* CS;
  double* TT;          // per thread: start, barrier and end times of the step
  const int32_t* CPO;  // the cross pairs in the order they are computed (by i2): CPO[CS[t] .. CS[t + 1])
  const int32_t* XSO;  // slot of cross pair CPO[e] in the packed arrays
  const int32_t* CJO;  // halo slot of CPO[e]'s i2
  const int32_t* CPP;  // position of CPO[e] in CP (j: CP[j] = CPO[e])
  CrossOut* XO;        // the outputs of CP[j] that its own range adds, at j
  const int32_t* HS;   // particle p's halo slot (-1: none; nullptr with one thread)
  Vec3* HALO;          // position, velocity, spin of halo slot h at 3 h, 3 h + 1, 3 h + 2
  bool streaming;      // the halo and the packed slots by stream_store (dem.cross_stores)
  bool refill_halo;    // the halo is stale: each thread copies its own particles' slots first...
  int* refilled;       // ...and thread 0 sets *refilled when it did (a team of several)
  const int32_t* GS;   // particle p's packed slots: [GS[p], GS[p + 1])
  Vec3* XF;            // packed per cross pair: force on 1, torque on 2, contact flag
  Vec3* XT;
  uint8_t* XA;
  // constants of the step
  Vec3 L, er, scale, Lnew;
  double dt, ratio, eta, coh, tphi, atw, eta_tw, thr_lo, lam, two_young, alpha_r;
  bool with_twist, need_stiffness, scalar_kernel;
  bool keep_f1;  // every contact's force on 1 into F1 (the last step of a run: the observables read it)
  const std::vector<Vec3>* E;  // external forces, nullptr = none
  bool ext_remove_mean;
  Vec3 ext_mean_acc;
};

}  // namespace

// The kernels, one per lane count (lib/dem_step_kernel.inc).
namespace k4 {
namespace {
#define SUFF_LANES 4
#include "dem_step_kernel.inc"
#undef SUFF_LANES
}  // namespace
}  // namespace k4

#pragma GCC push_options
#pragma GCC target("arch=x86-64-v4")
namespace k8 {
namespace {
#define SUFF_LANES 8
#include "dem_step_kernel.inc"
#undef SUFF_LANES
}  // namespace
}  // namespace k8
#pragma GCC pop_options

#undef DEM_INLINE

// ---------------------------------------------------------------- one step

bool dem_kernel_available(const std::string& kernel) {
  if (kernel != "vector8") return true;
  __builtin_cpu_init();
  return __builtin_cpu_supports("x86-64-v4");
}

void DemEngineImpl::step_fused() {
  const double t0 = omp_get_wtime();
  const size_t n = P.size();
  StepData k;
  k.n = n;
  k.X = P.position.data();
  k.V = P.velocity.data();
  k.W = P.angular_velocity.data();
  k.R = P.radius.data();
  k.M = P.mass.data();
  k.IM = inv_mass.data();
  k.II = inv_inertia.data();
  k.DISP = disp.data();
  k.WR = wrapd.data();
  k.RES = resultant.data();
  k.AF = acc_f.data();
  k.AT = acc_t.data();
  k.K = key.data();
  k.A = active.data();
  k.SH = shear.data();
  k.RO = roll.data();
  k.TW = twist.data();
  k.F1 = f1.data();
  k.T1 = t1.data();
  k.T2 = t2.data();
  k.BR = branch.data();
  k.ID2 = branch_inv_d2.data();
  k.KN = kn.data();
  k.KR = kr.data();
  k.FP = first_pair.data();
  k.AS = adj_start.data();
  k.AD = adj.data();
  k.L = st.cell.edges;
  k.er = st.cell.strain_rate;
  k.dt = st.time_step;
  k.ratio = prm.stiffness_ratio;
  k.two_young = 2.0 * prm.young_modulus;
  k.alpha_r = prm.rolling_stiffness;
  k.eta = prm.rolling_friction;
  k.coh = prm.cohesion;
  k.tphi = tan_phi;
  k.atw = prm.twisting_stiffness;
  k.eta_tw = prm.twisting_friction;
  k.with_twist = k.atw > 0;
  k.scalar_kernel = prm.kernel == "scalar";
  k.keep_f1 = keep_forces;
  // pairs with dn <= thr_lo * rmin are certainly below the blow-up ratio (no division needed);
  // the others get their exact ratio dn / rmin tracked.
  k.thr_lo = prm.max_overlap_ratio * (1 - 1e-9);
  k.nblocks = static_cast<long>((n + kBlock - 1) / kBlock);
  blocks.assign(k.nblocks, BlockSums{});
  k.BL = blocks.data();
  // the threads' plan: made at every rebuild (the constructor's and set_params' included)
  k.T = nt;
  k.RB = thread_blocks.data();
  k.PRE = pre_pairs.data();
  // a team of our own, except inside a caller's OpenMP region (OpenMP decides how many threads
  // a nested region gets there)
  k.TEAM = nullptr;
  if (nt > 1 && !omp_in_parallel()) {
    if (!step_team || step_team->size() != nt) step_team.reset(new StepTeam(nt));
    k.TEAM = step_team.get();
  }
  k.CP = cross_pairs.data();
  k.CS = cross_start.data();
  k.TT = thread_times.data();
  k.CPO = cross_order.data();
  k.XSO = cross_order_slot.data();
  k.CJO = cross_order_halo.data();
  k.CPP = cross_order_pos.data();
  k.XO = cross_out.data();
  k.HS = halo_slot.empty() ? nullptr : halo_slot.data();
  k.HALO = halo.data();
  int refilled = 0;
  k.refill_halo = halo_stale;
  k.refilled = &refilled;
  k.GS = gather_start.data();
  k.XF = packed_f.data();
  k.XT = packed_t.data();
  k.XA = packed_active.data();
  tmax.assign(nt, -1.0);
  targ.assign(nt, -1);
  k.scale = Vec3::Ones() + k.er * k.dt;
  k.Lnew = st.cell.edges.cwiseProduct(k.scale);
  k.lam = prm.local_damping;
  k.E = ext;
  k.ext_remove_mean = ext_remove_mean;
  k.ext_mean_acc = Vec3::Zero();
  if (k.E && ext_remove_mean) k.ext_mean_acc = mean_force_acceleration(*k.E, P.mass);
  k.need_stiffness = false;  // servo stiffness estimate, only for stress-controlled axes
  for (int a = 0; a < 3; ++a) k.need_stiffness = k.need_stiffness || st.servo.mode[a] == ServoMode::stress;

  k.streaming = nt > 1 && streaming_stores();
  const double t_run = omp_get_wtime();
  if (lanes == 8) k8::run_step(k, nt, tmax.data(), targ.data());
  else k4::run_step(k, nt, tmax.data(), targ.data());
  if (nt > 1) learn_stores(omp_get_wtime() - t_run);
  if (refilled) halo_stale = false;
  double worst = -1;
  long warg = -1;
  for (int t = 0; t < nt; ++t)
    if (targ[t] >= 0 && (tmax[t] > worst || (tmax[t] == worst && targ[t] < warg))) { worst = tmax[t]; warg = targ[t]; }
  if (nt > 1) learn_balance();
  tm.forces += omp_get_wtime() - t0;
  check_overlap(worst, warg);
}

void DemEngineImpl::finish_step() {
  const double t0 = omp_get_wtime();
  BlockSums t{};
  t.bad_slot = -1;
  for (const BlockSums& b : blocks) {
    for (int q = 0; q < 9; ++q) t.sigma[q] += b.sigma[q];
    for (int q = 0; q < 3; ++q) t.stiff[q] += b.stiff[q];
    t.ext_work += b.ext_work;
    t.max_disp2 = std::max(t.max_disp2, b.max_disp2);
    t.contacts += b.contacts;
    t.any_wrap |= b.any_wrap;
    if (t.bad_slot < 0) t.bad_slot = b.bad_slot;
  }
  check_finite(t.bad_slot);
  const double V = st.cell.volume();
  const double dt = st.time_step;
  for (int q = 0; q < 9; ++q) stress.data()[q] = t.sigma[q] / V;
  for (int q = 0; q < 3; ++q) stiffness[q] = t.stiff[q] / V;
  n_contacts = static_cast<size_t>(t.contacts);
  unbalanced_valid = false;
  // energy input: boundary work (compression positive stress, extension positive rate) + external
  double dw = t.ext_work;
  for (int a = 0; a < 3; ++a) dw -= V * stress(a, a) * st.cell.strain_rate[a] * dt;
  if (dw > 0) work_in += dw;
  // wrap fix of the pair shifts: s_new = s + w1 - w2
  if (t.any_wrap) {
    const long np = static_cast<long>(key.size());
#pragma omp parallel for num_threads(nt) schedule(static)
    for (long c = 0; c < np; ++c) {
      PairKey& k = key[c];
      const auto& w1 = wrapd[k.i1];
      const auto& w2 = wrapd[k.i2];
      for (int q = 0; q < 3; ++q) k.s[q] = static_cast<int8_t>(k.s[q] + w1[q] - w2[q]);
    }
  }
  // cell
  Cell& cell = st.cell;
  for (int a = 0; a < 3; ++a) {
    cell.edges[a] *= 1 + cell.strain_rate[a] * dt;
    cell.strain[a] = std::log(cell.edges[a] / cell.reference_edges[a]);
  }
  servo_update();
  st.time += dt;
  st.step += 1;
  ++steps_run;
  check_energy();
  tm.integrate += omp_get_wtime() - t0;
  // Verlet criterion: fluctuation displacement plus affine change of any pair distance
  max_disp = std::sqrt(t.max_disp2);
  double strain = 0;
  for (int a = 0; a < 3; ++a) strain = std::max(strain, std::abs(cell.edges[a] / edges_at_rebuild[a] - 1));
  if (2 * max_disp + strain * cutoff >= skin_abs) rebuild();
  else check_cell();
}

}  // namespace suff
