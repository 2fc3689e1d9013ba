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
// (phase 0, before a barrier, stored per pair) and then added by both owners at their place in
// pair-key order, so results do not depend on the thread count nor on when the Verlet list was
// rebuilt.
#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "contact_law.h"
#include "dem_engine.h"

namespace suff {

using namespace dem_detail;

namespace {

#define DEM_INLINE inline __attribute__((always_inline))

// What the contact law gives back for one pair.
struct PairOut {
  Vec3 f, tq1, tq2, l;
  double inv_d2, kn, dn, rmin;
};

// One step's view of the engine: raw arrays and the constants of the step, set up once per step
// by DemEngineImpl::step_fused. Every member function is inlined; the contact law is inlined at
// ONE place only (the pair loop of sweep()).
struct StepKernel {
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
  // constants of the step
  Vec3 L, er, scale, Lnew;
  double dt, ratio, eta, coh, tphi, atw, eta_tw, thr_lo, lam;
  bool with_twist, need_stiffness;
  const std::vector<Vec3>* E;  // external forces, nullptr = none
  bool ext_remove_mean;
  Vec3 ext_mean_acc;

  // Stress / stiffness contribution of an active pair (branch l, |l|^2 = d2), added to its i1's
  // block in pair order.
  DEM_INLINE void add_stress(const Vec3& f, const Vec3& l, double k, double inv_d2, Mat3& sig, BlockSums& bs) const {
    sig.noalias() -= f * l.transpose();  // force on 2 is -f
    bs.contacts++;
    if (need_stiffness) {
      const Vec3 l2 = l.cwiseProduct(l);
      const double w = k * inv_d2;
      for (int q = 0; q < 3; ++q) bs.stiff[q] += w * l2[q] * l2[q];
    }
  }

  // The contact law of pair c (state updates: active flag, shear, roll, twist, f1); false if the
  // pair is not a contact.
  DEM_INLINE bool contact(long c, PairOut& o) const {
    const PairKey k = K[c];
    const int32_t i = k.i1, j = k.i2;
    Vec3 l = X[j] - X[i];
    l[0] += k.s[0] * L[0];
    l[1] += k.s[1] * L[1];
    l[2] += k.s[2] * L[2];
    const double d2 = l.squaredNorm();
    const double ri = R[i], rj = R[j];
    const double rs = ri + rj;
    const bool was_active = A[c] != 0;
    if (!was_active && d2 >= rs * rs) return false;
    const double d = std::sqrt(d2);
    const double inv_d = 1.0 / d;
    const Vec3 n = l * inv_d;
    const double dn = rs - d;
    const double knc = KN[c];
    const double fn = normal_force(knc, dn);
    const double rmin = std::min(ri, rj);
    const double S = coh > 0 ? coh * rmin * rmin : 0.0;
    if (dn <= 0 && !(coh > 0 && fn >= -S)) {
      A[c] = 0;
      SH[c].setZero();
      RO[c].setZero();
      TW[c] = 0;
      return false;
    }
    Vec3 fs, mr;
    double mt = 0;
    if (was_active) {
      fs = SH[c];
      mr = RO[c];
      mt = TW[c];
    } else {
      A[c] = 1;
      fs.setZero();
      mr.setZero();
    }
    const double a1 = ri - 0.5 * dn, a2 = rj - 0.5 * dn;
    const Vec3 wi = W[i], wj = W[j];
    const Vec3 vc = V[j] - V[i] + er.cwiseProduct(l) - (a1 * wi + a2 * wj).cross(n);
    const double fcap = std::max(fn + S, 0.0);
    update_shear_force(fs, n, vc * dt, ratio * knc, fcap, tphi);
    update_rolling_moment(mr, n, (wj - wi) * dt, KR[c], fcap, eta, rmin);
    SH[c] = fs;
    RO[c] = mr;
    const Vec3 f = fs - fn * n;
    F1[c] = f;
    const Vec3 nxf = n.cross(fs);
    o.f = f;
    if (with_twist) {
      update_twisting_moment(mt, n, (wj - wi) * dt, twisting_stiffness(atw, ratio, knc, ri, rj), fcap, eta_tw, rmin);
      TW[c] = mt;
      const Vec3 m = mr + mt * n;
      o.tq1 = a1 * nxf + m;
      o.tq2 = a2 * nxf - m;
    } else {
      o.tq1 = a1 * nxf + mr;
      o.tq2 = a2 * nxf - mr;
    }
    o.l = l;
    o.inv_d2 = inv_d * inv_d;
    o.kn = knc;
    o.dn = dn;
    o.rmin = rmin;
    return true;
  }

  // Leapfrog with Cundall local damping for the particles of block b, whose force and torque sums
  // are complete; then x(n+1) = x(n)(1 + rate dt) + v dt, wrapped into the new cell.
  DEM_INLINE void integrate_block(long b, BlockSums& bs) const {
    const size_t pend = std::min(n, static_cast<size_t>((b + 1) * kBlock));
    for (size_t p = static_cast<size_t>(b * kBlock); p < pend; ++p) {
      Vec3 F = AF[p], T = AT[p], Fext = Vec3::Zero();
      AF[p].setZero();
      AT[p].setZero();
      if (E) {
        Fext = (*E)[p];
        if (ext_remove_mean) Fext = without_mean_force(Fext, M[p], ext_mean_acc);
        F += Fext;
      }
      RES[p] = F;
      // leapfrog with Cundall local damping
      Vec3 a = F * IM[p];
      Vec3 al = T * II[p];
      Vec3 v = V[p], w = W[p];
      for (int q = 0; q < 3; ++q) {
        const double sa = a[q] * v[q], sw = al[q] * w[q];
        a[q] *= 1 - lam * static_cast<double>((sa > 0) - (sa < 0));
        al[q] *= 1 - lam * static_cast<double>((sw > 0) - (sw < 0));
      }
      v += a * dt;
      w += al * dt;
      V[p] = v;
      W[p] = w;
      if (E) bs.ext_work += Fext.dot(v) * dt;
      const Vec3 dx = v * dt;
      DISP[p] += dx;
      bs.max_disp2 = std::max(bs.max_disp2, DISP[p].squaredNorm());
      Vec3 x = X[p].cwiseProduct(scale) + dx;
      std::array<int8_t, 3> wr{0, 0, 0};
      for (int q = 0; q < 3; ++q) {
        if (x[q] < 0) { x[q] += Lnew[q]; wr[q] = 1; }
        else if (x[q] >= Lnew[q]) { x[q] -= Lnew[q]; wr[q] = -1; }
        if (wr[q]) bs.any_wrap = 1;
      }
      WR[p] = wr;
      X[p] = x;
      if (bs.bad_slot < 0 && !(std::isfinite(x.sum()) && std::isfinite(v.sum()) && std::isfinite(w.sum())))
        bs.bad_slot = static_cast<int32_t>(p);
    }
  }

  // After the barrier: the contributions of earlier ranges' pairs (computed in their phase 0) to
  // the particles [p0, p1) of this range, first in pair-key order.
  DEM_INLINE void gather_earlier(int32_t p0, int32_t p1) const {
    for (int32_t p = p0; p < p1; ++p)
      for (int32_t e = AS[p]; e < AS[p + 1]; ++e) {
        const int32_t c = AD[e];
        if (K[c].i1 >= p0) break;
        if (!A[c]) continue;
        AF[p] -= F1[c];
        AT[p] += T2[c];
      }
  }

  // The work of thread t of T: its range of blocks. Tracks the largest overlap ratio of its pairs
  // above thr_lo (mymax, pair myarg; -1 if none).
  DEM_INLINE void sweep(int t, int T, double& mymax, long& myarg) const {
    const long b0 = nblocks * t / T, b1 = nblocks * (t + 1) / T;
    const int32_t p0 = static_cast<int32_t>(std::min<size_t>(n, b0 * kBlock));
    const int32_t p1 = static_cast<int32_t>(std::min<size_t>(n, b1 * kBlock));
    mymax = -1;
    myarg = -1;
    // Phase 0 (several threads only): the pairs reaching into a later range, stored per pair.
    // Phase 1: the other pairs, block by block, each block integrated once its pairs are done.
    // Both phases run the SAME loop body (one inlined copy of the contact law; the phase is
    // hidden from the optimiser so that it cannot split the loop into two differently compiled
    // copies), so a pair gives bitwise the same result whichever phase computes it.
    for (int phase = T > 1 ? 0 : 1; phase < 2; ++phase) {
      if (phase == 1 && T > 1) {
#pragma omp barrier
        if (p0 > 0) gather_earlier(p0, p1);
      }
      for (long b = b0; b < b1; ++b) {
        const size_t q0 = b * kBlock, q1 = std::min(n, static_cast<size_t>((b + 1) * kBlock));
        const int32_t c1 = FP[q1];
        BlockSums bs{};
        bs.bad_slot = -1;
        Mat3 sig = Mat3::Zero();
        for (int32_t c = FP[q0]; c < c1; ++c) {
          int ph = phase;
          asm volatile("" : "+r"(ph));  // opaque: no loop unswitching on the phase
          const PairKey k = K[c];
          const bool cross = k.i2 >= p1;
          if (cross != (ph == 0)) {
            if (ph == 1 && A[c]) {  // computed in phase 0
              add_stress(F1[c], BR[c], KN[c], ID2[c], sig, bs);
              AF[k.i1] += F1[c];
              AT[k.i1] += T1[c];
            }
            continue;
          }
          // quick rejection of separated candidates (conservative: contact() decides exactly)
          if (!A[c]) {
            Vec3 l = X[k.i2] - X[k.i1];
            l[0] += k.s[0] * L[0];
            l[1] += k.s[1] * L[1];
            l[2] += k.s[2] * L[2];
            const double rs = R[k.i1] + R[k.i2];
            if (l.squaredNorm() > rs * rs * (1 + 1e-9)) continue;
          }
          PairOut o;
          if (!contact(c, o)) continue;
          if (ph == 0) {
            BR[c] = o.l;
            ID2[c] = o.inv_d2;
            T1[c] = o.tq1;
            T2[c] = o.tq2;
          } else {
            add_stress(o.f, o.l, o.kn, o.inv_d2, sig, bs);
            AF[k.i1] += o.f;
            AT[k.i1] += o.tq1;
            AF[k.i2] -= o.f;
            AT[k.i2] += o.tq2;
          }
          if (!(o.dn <= thr_lo * o.rmin)) {
            const double ratio_ov = o.dn / o.rmin;
            if (ratio_ov > mymax || !(ratio_ov == ratio_ov)) { mymax = ratio_ov == ratio_ov ? ratio_ov : kInf; myarg = c; }
          }
        }
        if (phase == 1) {
          integrate_block(b, bs);
          for (int q = 0; q < 9; ++q) bs.sigma[q] = sig.data()[q];
          BL[b] = bs;
        }
      }
    }
  }
};

#undef DEM_INLINE

}  // namespace

// ---------------------------------------------------------------- one step

void DemEngineImpl::step_fused() {
  const double t0 = omp_get_wtime();
  const size_t n = P.size();
  StepKernel k;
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
  k.eta = prm.rolling_friction;
  k.coh = prm.cohesion;
  k.tphi = tan_phi;
  k.atw = prm.twisting_stiffness;
  k.eta_tw = prm.twisting_friction;
  k.with_twist = k.atw > 0;
  // pairs with dn <= thr_lo * rmin are certainly below the blow-up ratio (no division needed);
  // the others get their exact ratio dn / rmin tracked.
  k.thr_lo = prm.max_overlap_ratio * (1 - 1e-9);
  k.nblocks = static_cast<long>((n + kBlock - 1) / kBlock);
  blocks.assign(k.nblocks, BlockSums{});
  k.BL = blocks.data();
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

#pragma omp parallel num_threads(nt)
  {
    const StepKernel mine = k;  // a private copy: its members stay in registers
    const int t = omp_get_thread_num();
    double mymax;
    long myarg;
    mine.sweep(t, omp_get_num_threads(), mymax, myarg);
    tmax[t] = mymax;
    targ[t] = myarg;
  }
  double worst = -1;
  long warg = -1;
  for (int t = 0; t < nt; ++t)
    if (targ[t] >= 0 && (tmax[t] > worst || (tmax[t] == worst && targ[t] < warg))) { worst = tmax[t]; warg = targ[t]; }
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
