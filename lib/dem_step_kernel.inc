// The step kernel's code, included by lib/dem_step.cpp once per lane count: inside namespace k4
// with SUFF_LANES 4 (the build's own instruction set: AVX2 lanes in the default build), and inside
// namespace k8 with SUFF_LANES 8 under `#pragma GCC target("arch=x86-64-v4")` (AVX-512 lanes, run
// only where the CPU has them). No #include here: every header is included by dem_step.cpp before,
// so that no inline function of a header is compiled for AVX-512 and picked by the linker for the
// other kernel's calls.
//
// SUFF_LANES pairs at a time. Every lane does exactly the scalar law's operations in the scalar
// law's order (contact_law.h, Eigen's coefficient order: dot = (x0 y0 + x1 y1) + x2 y2, cross by
// components), branches become selections, so a lane's result is bitwise the scalar one
// (-ffp-contract=off; IEEE add, mul, div and sqrt round the same in a vector lane, of any width).
// tests/unit/test_dem.cpp checks it for every kernel the CPU runs.
constexpr int kLanes = SUFF_LANES;
typedef double dv __attribute__((vector_size(8 * kLanes)));
typedef long long mv __attribute__((vector_size(8 * kLanes)));
typedef int32_t iv __attribute__((vector_size(4 * kLanes)));

struct V4 {
  dv x, y, z;
};
DEM_INLINE dv splat(double v) {
#if SUFF_LANES == 8
  return dv{v, v, v, v, v, v, v, v};
#else
  return dv{v, v, v, v};
#endif
}
DEM_INLINE dv vsqrt(dv a) {
#if SUFF_LANES == 8
  return __builtin_ia32_sqrtpd512_mask(a, a, static_cast<unsigned char>(-1), 4);
#elif defined(__AVX__)
  return __builtin_ia32_sqrtpd256(a);
#else
  return dv{std::sqrt(a[0]), std::sqrt(a[1]), std::sqrt(a[2]), std::sqrt(a[3])};
#endif
}
DEM_INLINE V4 operator+(const V4& a, const V4& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
DEM_INLINE V4 operator-(const V4& a, const V4& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
DEM_INLINE V4 operator*(dv s, const V4& a) { return {s * a.x, s * a.y, s * a.z}; }
DEM_INLINE V4 operator*(const V4& a, dv s) { return {a.x * s, a.y * s, a.z * s}; }
DEM_INLINE dv dot(const V4& a, const V4& b) { return (a.x * b.x + a.y * b.y) + a.z * b.z; }
DEM_INLINE V4 cross(const V4& a, const V4& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
DEM_INLINE V4 select(mv m, const V4& a, const V4& b) { return {m ? a.x : b.x, m ? a.y : b.y, m ? a.z : b.z}; }
DEM_INLINE V4 zero4() { const dv z = splat(0); return {z, z, z}; }
DEM_INLINE V4 gather(const Vec3* a, const int32_t* idx) {
  V4 r;
  for (int q = 0; q < kLanes; ++q) {
    const Vec3& v = a[idx[q]];
    r.x[q] = v[0];
    r.y[q] = v[1];
    r.z[q] = v[2];
  }
  return r;
}
DEM_INLINE dv gather(const double* a, const int32_t* idx) {
#if SUFF_LANES == 8
  return dv{a[idx[0]], a[idx[1]], a[idx[2]], a[idx[3]], a[idx[4]], a[idx[5]], a[idx[6]], a[idx[7]]};
#else
  return dv{a[idx[0]], a[idx[1]], a[idx[2]], a[idx[3]]};
#endif
}
DEM_INLINE Vec3 lane(const V4& a, int q) { return Vec3(a.x[q], a.y[q], a.z[q]); }

DEM_INLINE bool any(mv m) {
#if SUFF_LANES == 8
  return _mm512_test_epi64_mask(m, m) != 0;  // one mask of the lanes' non-zero tests
#elif defined(__AVX__)
  return __builtin_ia32_movmskpd256(reinterpret_cast<dv>(m)) != 0;  // the lanes' sign bits at once
#else
  return (m[0] | m[1] | m[2] | m[3]) != 0;
#endif
}

// rotate_into_plane of contact_law.h, lane-wise (the square root only when a lane needs it).
DEM_INLINE V4 rotate_into_plane4(const V4& v, const V4& n) {
  const dv vn = dot(v, n);
  const V4 p = v - vn * n;
  const dv p2 = dot(p, p);
  const dv x = vn * vn / p2;
  const mv series = x < splat(1e-4);
  dv f = splat(1) + x * (splat(0.5) - splat(0.125) * x);
  if (any(~series)) f = series ? f : vsqrt(splat(1) + x);
  const V4 r = select(p2 == splat(0), zero4(), p * f);
  return select(vn == splat(0), v, r);
}
// cap_magnitude of contact_law.h, lane-wise (the scaling only when a lane exceeds its cap).
DEM_INLINE V4 cap_magnitude4(const V4& v, dv cap) {
  const dv m2 = dot(v, v);
  const mv within = m2 <= cap * cap;
  if (!any(~within)) return v;
  const V4 scaled = select(cap <= splat(0), zero4(), v * (cap / vsqrt(m2)));
  return select(within, v, scaled);
}

// One step's view of the engine: raw arrays and the constants of the step, set up once per step
// by DemEngineImpl::step_fused. Every member function is inlined; the contact law is inlined at
// ONE place only (the pair loop of sweep()).
struct StepKernel : StepData {
  explicit StepKernel(const StepData& d) : StepData(d) {}

  // Stress / stiffness contribution of an active pair (branch l, |l|^2 = d2), added to its i1's
  // block in pair order: sigma(r, c) -= f[r] l[c] (the force on 2 is -f) and stiff[q] += (k / d2)
  // l[q]^2 l[q]^2, each entry rounded as Eigen's sig -= f l^T and the scalar loop round it.
  DEM_INLINE void add_stress(const Vec3& f, const Vec3& l, double k, double inv_d2, StressSums& ss) const {
    const d4 f4{f[0], f[1], f[2], 0.0};
    ss.col[0] = ss.col[0] - f4 * splat4(l[0]);
    ss.col[1] = ss.col[1] - f4 * splat4(l[1]);
    ss.col[2] = ss.col[2] - f4 * splat4(l[2]);
    ss.contacts++;
    if (need_stiffness) {
      const d4 l4{l[0], l[1], l[2], 0.0};
      const d4 l2 = l4 * l4;
      ss.stiff = ss.stiff + (splat4(k * inv_d2) * l2) * l2;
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
    o.dn = dn;
    o.rmin = rmin;
    return true;
  }

  // The largest overlap ratio dn / rmin so far among the contacts above thr_lo (NaN counts as
  // infinite), ties to the lower pair index.
  DEM_INLINE void track_overlap(double dn, double rmin, long c, double& mymax, long& myarg) const {
    if (dn <= thr_lo * rmin) return;
    const double ratio_ov = dn / rmin;
    const double r = ratio_ov == ratio_ov ? ratio_ov : kInf;
    if (r > mymax || (r == mymax && c < myarg)) { mymax = r; myarg = c; }
  }

  // The reference kernel (dem.kernel = scalar): contact() pair by pair, with the same outputs and
  // tracking as contact4.
  __attribute__((noinline)) void contact1(const int32_t* cs, int cnt, const Outs& out, ChunkOut* chunk, int32_t base,
                                          double& mymax, long& myarg) const {
    for (int q = 0; q < cnt; ++q) {
      const int32_t c = cs[q];
      PairOut o;
      if (!contact(c, o)) continue;
      if (chunk) {
        const int32_t e = base + q;
        if (keep_f1) F1[c] = o.f;
        ChunkOut::put(chunk->f1, e, o.f);
        ChunkOut::put(chunk->br, e, o.l);
        chunk->id2[e] = o.inv_d2;
        ChunkOut::put(chunk->t1, e, o.tq1);
        ChunkOut::put(chunk->t2, e, o.tq2);
      } else {
        out.f1[c] = o.f;
        out.br[c] = o.l;
        out.id2[c] = o.inv_d2;
        out.t1[c] = o.tq1;
        out.t2[c] = o.tq2;
      }
      track_overlap(o.dn, o.rmin, c, mymax, myarg);
    }
  }

  // The contact law of the pairs cs[0..cnt), cnt <= kLanes, four at a time: lane q does what
  // contact(cs[q]) does, bitwise (state updates, F1 and the outputs of a contact: torques, branch
  // and 1/|branch|^2, into `out` at the pair, or into `chunk` at base + q when there is one),
  // and the overlap tracking of the contacts in lane order (= pair order). Lanes from cnt on repeat
  // cs[cnt - 1] and store no state; into a chunk every lane stores its outputs, one vector store per
  // component (base is a multiple of kLanes), and only the contacts' entries are read. Not inlined:
  // one compiled copy serves both phases.
  // halo: the halo slots of the pairs' i2, whose position, velocity and spin are then read from the
  // halo (bitwise copies of X, V, W); nullptr: from X, V, W.
  __attribute__((noinline)) void contact4(const int32_t* cs, int cnt, const Outs& out, ChunkOut* chunk, int32_t base,
                                          double& mymax, long& myarg, const int32_t* halo) const {
    int32_t c4[kLanes], ii[kLanes], jj[kLanes], jh[kLanes];
    iv sxi, syi, szi;  // the shifts as integers, converted four at a time
    mv wa;
    for (int q = 0; q < kLanes; ++q) {
      const int32_t c = cs[q < cnt ? q : cnt - 1];
      const PairKey k = K[c];
      c4[q] = c;
      ii[q] = k.i1;
      jj[q] = k.i2;
      jh[q] = halo ? 3 * halo[q < cnt ? q : cnt - 1] : k.i2;
      sxi[q] = k.s[0];
      syi[q] = k.s[1];
      szi[q] = k.s[2];
      wa[q] = A[c] != 0 ? -1 : 0;
    }
    const dv sx = __builtin_convertvector(sxi, dv), sy = __builtin_convertvector(syi, dv),
             sz = __builtin_convertvector(szi, dv);
    const Vec3* Xj = halo ? HALO : X;
    const Vec3* Vj = halo ? HALO + 1 : V;
    const Vec3* Wj = halo ? HALO + 2 : W;
    const V4 xi = gather(X, ii), xj = gather(Xj, jh);
    V4 l = xj - xi;
    l.x = l.x + sx * splat(L[0]);
    l.y = l.y + sy * splat(L[1]);
    l.z = l.z + sz * splat(L[2]);
    const dv d2 = dot(l, l);
    const dv ri = gather(R, ii), rj = gather(R, jj);
    const dv rs = ri + rj;
    const mv untouched = ~wa & (d2 >= rs * rs);
    const dv d = vsqrt(d2);
    const dv inv_d = splat(1.0) / d;
    const V4 n = l * inv_d;
    const dv dn = rs - d;
    // the pair's stiffnesses from the radii, rounded as contact_stiffness rounds the stored KN, KR
    const dv knc = ((splat(two_young) * ri) * rj) / rs;
    const dv fn = knc * dn;
    const dv rmin = rj < ri ? rj : ri;
    const dv S = coh > 0 ? (splat(coh) * rmin) * rmin : splat(0.0);
    const mv lost = coh > 0 ? (dn <= splat(0)) & ~(fn >= -S) : (dn <= splat(0));
    const V4 fs0 = select(wa, gather(SH, c4), zero4());
    const V4 mr0 = select(wa, gather(RO, c4), zero4());
    const dv a1 = ri - splat(0.5) * dn, a2 = rj - splat(0.5) * dn;
    const V4 wi = gather(W, ii), wj = gather(Wj, jh);
    const V4 vi = gather(V, ii), vj = gather(Vj, jh);
    V4 erl;
    erl.x = splat(er[0]) * l.x;
    erl.y = splat(er[1]) * l.y;
    erl.z = splat(er[2]) * l.z;
    const V4 vc = ((vj - vi) + erl) - cross(a1 * wi + a2 * wj, n);
    const dv fnS = fn + S;
    const dv fcap = fnS < splat(0.0) ? splat(0.0) : fnS;
    const dv vdt = splat(dt);
    // update_shear_force
    V4 fs = rotate_into_plane4(fs0, n);
    const V4 du = vc * vdt;
    const V4 dut = du - dot(du, n) * n;
    fs = fs + (splat(ratio) * knc) * dut;
    fs = cap_magnitude4(fs, fcap * splat(tphi));
    // update_rolling_moment
    V4 mr = rotate_into_plane4(mr0, n);
    const V4 dw = (wj - wi) * vdt;
    const V4 dr = dw - dot(dw, n) * n;
    const dv krc = ((splat(alpha_r) * (splat(ratio) * knc)) * ri) * rj;
    mr = mr + krc * dr;
    mr = cap_magnitude4(mr, (fcap * splat(eta)) * rmin);
    const V4 f = fs - fn * n;
    const V4 nxf = cross(n, fs);
    V4 tq1, tq2;
    dv mt = splat(0.0);
    if (with_twist) {
      mt = wa ? gather(TW, c4) : splat(0.0);
      const dv ktw = (((splat(atw) * splat(ratio)) * knc) * ri) * rj;
      mt = mt + ktw * dot(dw, n);
      if (eta_tw >= 0) {
        const dv tcap = (fcap * splat(eta_tw)) * rmin;
        const dv amt = mt < splat(0.0) ? -mt : mt;
        mt = amt <= tcap ? mt : (mt > splat(0.0) ? tcap : -tcap);
      }
      const V4 m = mr + mt * n;
      tq1 = a1 * nxf + m;
      tq2 = a2 * nxf - m;
    } else {
      tq1 = a1 * nxf + mr;
      tq2 = a2 * nxf - mr;
    }
    const dv id2 = inv_d * inv_d;
    if (chunk) {
      auto put = [base](double* row, dv v) { std::memcpy(row + base, &v, sizeof v); };
      put(chunk->f1[0], f.x), put(chunk->f1[1], f.y), put(chunk->f1[2], f.z);
      put(chunk->t1[0], tq1.x), put(chunk->t1[1], tq1.y), put(chunk->t1[2], tq1.z);
      put(chunk->t2[0], tq2.x), put(chunk->t2[1], tq2.y), put(chunk->t2[2], tq2.z);
      put(chunk->br[0], l.x), put(chunk->br[1], l.y), put(chunk->br[2], l.z);
      put(chunk->id2, id2);
    }
    for (int q = 0; q < cnt; ++q) {
      if (untouched[q]) continue;
      const int32_t c = c4[q];
      if (lost[q]) {
        A[c] = 0;
        SH[c].setZero();
        RO[c].setZero();
        TW[c] = 0;
        continue;
      }
      A[c] = 1;
      SH[c] = lane(fs, q);
      RO[c] = lane(mr, q);
      if (with_twist) TW[c] = mt[q];
      if (chunk) {
        if (keep_f1) F1[c] = lane(f, q);
      } else {
        out.f1[c] = lane(f, q);
        out.t1[c] = lane(tq1, q);
        out.t2[c] = lane(tq2, q);
        out.br[c] = lane(l, q);
        out.id2[c] = id2[q];
      }
      track_overlap(dn[q], rmin[q], c, mymax, myarg);
    }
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
      if (HS && HS[p] >= 0) put_halo(HS[p], x, v, w);  // read by the earlier threads in the next step
      if (bs.bad_slot < 0 && !(std::isfinite(x.sum()) && std::isfinite(v.sum()) && std::isfinite(w.sum())))
        bs.bad_slot = static_cast<int32_t>(p);
    }
  }

  // After the barrier: the contributions of earlier ranges' pairs to the particles [p0, p1), as
  // gather_earlier adds them, read from the packed copies their owners made (one stream instead of
  // scattered reads of other threads' per-pair arrays).
  DEM_INLINE void gather_packed(int32_t p0, int32_t p1) const {
    for (int32_t p = p0; p < p1; ++p)
      for (int32_t e = GS[p]; e < GS[p + 1]; ++e) {
        if (!XA[e]) continue;
        AF[p] -= XF[e];
        AT[p] += XT[e];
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

  // The quick conservative rejection of a separated candidate (the law decides exactly).
  // xj: the position of i2 (X[i2], or its halo copy).
  DEM_INLINE bool candidate(int32_t c) const { return A[c] || candidate(c, X[K[c].i2]); }
  DEM_INLINE bool candidate(int32_t c, const Vec3& xj) const {
    if (A[c]) return true;
    const PairKey k = K[c];
    Vec3 l = xj - X[k.i1];
    l[0] += k.s[0] * L[0];
    l[1] += k.s[1] * L[1];
    l[2] += k.s[2] * L[2];
    const double rs = R[k.i1] + R[k.i2];
    return l.squaredNorm() <= rs * rs * (1 + 1e-9);
  }
  // The law of todo[0..nt): its outputs at the pairs (out), or into the chunk buffer when there is one.
  // halo: the halo slots of the pairs' i2 (todo's entries), or nullptr to read X, V, W.
  DEM_INLINE void compute_todo(const int32_t* todo, int32_t nt, const Outs& out, ChunkOut* chunk, double& mymax,
                               long& myarg, const int32_t* halo = nullptr) const {
    if (scalar_kernel) contact1(todo, nt, out, chunk, 0, mymax, myarg);
    else
      for (int32_t t0 = 0; t0 < nt; t0 += kLanes)
        contact4(todo + t0, std::min(kLanes, nt - t0), out, chunk, t0, mymax, myarg, halo ? halo + t0 : nullptr);
  }
  // The candidates among the pairs [ca, cb) that are not cross pairs of a range ending at
  // particle p1 (own), or among the listed pairs, into todo; their number.
  DEM_INLINE int32_t select_own(int32_t ca, int32_t cb, int32_t p1, int32_t* todo) const {
    int32_t nt = 0;
    for (int32_t c = ca; c < cb; ++c)
      if (K[c].i2 < p1 && candidate(c)) todo[nt++] = c;
    return nt;
  }
  // With halo (the halo slots of the listed pairs' i2): i2's position from the halo, and the
  // selected pairs' halo slots into todo_halo.
  DEM_INLINE int32_t select_listed(const int32_t* list, int32_t cnt, int32_t* todo, const int32_t* halo = nullptr,
                                   int32_t* todo_halo = nullptr) const {
    int32_t nt = 0;
    for (int32_t e = 0; e < cnt; ++e) {
      const int32_t c = list[e];
      if (!A[c] && !candidate(c, halo ? HALO[3 * static_cast<size_t>(halo[e])] : X[K[c].i2])) continue;
      if (halo) todo_halo[nt] = halo[e];
      todo[nt++] = c;
    }
    return nt;
  }

  // Stress and the sums of one contact (cross pairs add only to their i1; the owner of i2 gathers).
  // The same from entry e of a chunk buffer.
  DEM_INLINE void add_pair(int32_t c, int32_t p1, int32_t e, const ChunkOut& loc, StressSums& ss) const {
    add_pair(c, p1, ChunkOut::at(loc.f1, e), ChunkOut::at(loc.t1, e), ChunkOut::at(loc.t2, e), ChunkOut::at(loc.br, e),
             loc.id2[e], ss);
  }
  DEM_INLINE void add_pair(int32_t c, int32_t p1, const Vec3& f1, const Vec3& t1, const Vec3& t2, const Vec3& br,
                           double id2, StressSums& ss) const {
    const PairKey k = K[c];
    add_stress(f1, br, KN[c], id2, ss);
    AF[k.i1] += f1;
    AT[k.i1] += t1;
    if (k.i2 < p1) {
      AF[k.i2] -= f1;
      AT[k.i2] += t2;
    }
  }

  // After the barrier, block b: its remaining own pairs (from pair `pre` on) in chunks of kChunk
  // pairs, each chunk's law into the thread's buffer `loc` and at once the chunk's sums in pair
  // order (pairs computed before the barrier from their per-pair outputs); then the integration of
  // the block and its reduction record.
  // xl[0..xn): the range's cross pairs in pair order, xi the first not yet summed; their outputs
  // are xo[0..xn) (planned), or at the pairs (xo nullptr).
  DEM_INLINE void add_cross(int32_t x, int32_t xi, const CrossOut* xo, int32_t p1, StressSums& ss) const {
    if (!A[x]) return;
    if (xo) add_pair(x, p1, xo[xi].f1, xo[xi].t1, Vec3::Zero(), xo[xi].br, xo[xi].id2, ss);  // i2 >= p1: no t2
    else add_pair(x, p1, F1[x], T1[x], T2[x], BR[x], ID2[x], ss);
  }
  DEM_INLINE void finish_block(long b, int32_t p1, int32_t pre, const int32_t* xl, const CrossOut* xo, int32_t xn,
                               int32_t& xi, int32_t* todo, ChunkOut& loc, double& mymax, long& myarg) const {
    const size_t q0 = b * kBlock, q1 = std::min(n, static_cast<size_t>((b + 1) * kBlock));
    BlockSums bs{};
    bs.bad_slot = -1;
    StressSums ss;
    const int32_t cend = FP[q1];
    for (int32_t ca = FP[q0]; ca < cend; ca += kChunk) {
      const int32_t cb = std::min(cend, ca + kChunk);
      const int32_t nt = select_own(std::max(ca, pre), cb, p1, todo);
      compute_todo(todo, nt, Outs{}, &loc, mymax, myarg);  // every output into the chunk
      if (ca < pre) {
        // the chunk holds pairs computed before the barrier: every pair of it, in order
        int32_t e = 0;
        for (int32_t c = ca; c < cb; ++c) {
          if (xi < xn && xl[xi] == c) {
            add_cross(c, xi++, xo, p1, ss);
          } else if (e < nt && todo[e] == c) {
            if (A[c]) add_pair(c, p1, e, loc, ss);
            ++e;
          } else if (A[c]) {
            add_pair(c, p1, F1[c], T1[c], T2[c], BR[c], ID2[c], ss);
          }
        }
        continue;
      }
      // else the chunk's contacts are the computed ones and its cross pairs (computed before the
      // barrier, listed in pair order): the two lists merged
      int32_t e = 0;
      while (xi < xn && xl[xi] < cb) {
        const int32_t x = xl[xi];
        for (; e < nt && todo[e] < x; ++e)
          if (A[todo[e]]) add_pair(todo[e], p1, e, loc, ss);
        add_cross(x, xi++, xo, p1, ss);
      }
      for (; e < nt; ++e)
        if (A[todo[e]]) add_pair(todo[e], p1, e, loc, ss);
    }
    integrate_block(b, bs);
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) bs.sigma[r + 3 * c] = ss.col[c][r];  // column-major, as Mat3::data()
    for (int q = 0; q < 3; ++q) bs.stiff[q] = ss.stiff[q];
    bs.contacts = ss.contacts;
    BL[b] = bs;
  }

  // The work of thread t of T: its range of blocks [RB[t], RB[t + 1]) (chosen at each rebuild so
  // that the ranges hold about as many pairs each). Tracks the largest overlap ratio of its pairs
  // above thr_lo (mymax, pair myarg; -1 if none; ties go to the lower pair, so the order in which
  // pairs are computed does not matter).
  //  - Before the barrier (several threads only): the law of the pairs reaching into a later range
  //    (read by the owner of that range after the barrier), then the law of this range's own pairs
  //    up to pair PRE[t], so that every thread arrives at the barrier with about the same work done
  //    (the last range has no pairs reaching further).
  //  - After it: the earlier ranges' contributions gathered, then block by block the law of the
  //    remaining pairs, the sums in pair order and the integration of the block, while its data
  //    is in cache.
  // A pair's law reads only particles that no thread integrates before the barrier, so its result
  // is bitwise the same whenever it is computed, and the sums are taken in pair-key order: the
  // results do not depend on the thread count nor on RB and PRE.
  // Halo slot h := particle's position, velocity and spin. Its lines were read by another core in
  // the last step: streamed to memory (streaming), or their ownership asked for a few slots ahead.
  DEM_INLINE void put_halo(int32_t slot, const Vec3& x, const Vec3& v, const Vec3& w) const {
    Vec3* h = HALO + 3 * static_cast<size_t>(slot);
    if (streaming) {
      stream_store(h, x);
      stream_store(h + 1, v);
      stream_store(h + 2, w);
      return;
    }
    prefetch_for_write(h, 3 * kPrefetchSlots * sizeof(Vec3));
    prefetch_for_write(h, 3 * kPrefetchSlots * sizeof(Vec3) + 64);
    h[0] = x;
    h[1] = v;
    h[2] = w;
  }

  // The barrier of the threads of the step: the team's, or the OpenMP region's.
  DEM_INLINE void barrier() const {
    if (TEAM) {
      TEAM->barrier();
    } else {
#pragma omp barrier
    }
  }

  DEM_INLINE void sweep(int t, int team, double& mymax, long& myarg) const {
    // a team smaller than asked for (an OpenMP thread limit): equal ranges, the cross pairs found
    // by a scan, no own pair before the barrier
    const bool planned = team == T;
    const long b0 = planned ? RB[t] : nblocks * t / team, b1 = planned ? RB[t + 1] : nblocks * (t + 1) / team;
    const int32_t p0 = static_cast<int32_t>(std::min<size_t>(n, b0 * kBlock));
    const int32_t p1 = static_cast<int32_t>(std::min<size_t>(n, b1 * kBlock));
    mymax = -1;
    myarg = -1;
    // the thread's buffers, on its stack (about 28 KB): the pairs to compute, and the law's outputs
    // of a chunk
    int32_t todo[kChunk], todo_halo[kChunk];
    ChunkOut loc;
    const Outs by_pair{F1, T1, T2, BR, ID2};
    int32_t pre = FP[p0];  // the own pairs before this one are computed before the barrier
    // the cross pairs in pair order: listed at the rebuild, or found by a scan
    std::vector<int32_t> scanned;
    if (team > 1 && !planned)
      for (int32_t c = FP[p0]; c < FP[p1]; ++c)
        if (K[c].i2 >= p1) scanned.push_back(c);
    const int32_t* list = planned ? CP + CS[t] : scanned.data();
    const int32_t cnt = team == 1 ? 0 : planned ? CS[t + 1] - CS[t] : static_cast<int32_t>(scanned.size());
    if (team > 1) {
      if (refill_halo && HS) {
        // the halo is stale (a rebuild, a new run): the owners copy their particles into it, read
        // from their own caches, before anyone reads it
        for (int32_t p = p0; p < p1; ++p)
          if (HS[p] >= 0) put_halo(HS[p], X[p], V[p], W[p]);
        if (streaming) _mm_sfence();
        barrier();
        if (t == 0) *refilled = 1;
      }
      if (planned) TT[3 * t] = omp_get_wtime();
      // the cross pairs, then own pairs up to PRE[t], by chunks
      // planned: in the order of their i2, which is the order of the packed slots and of the halo
      // (both streams between the cores); else in pair order
      const int32_t* order = planned ? CPO + CS[t] : list;
      for (int32_t e = 0; e < cnt; e += kChunk) {
        const int32_t m = std::min(kChunk, cnt - e);
        if (!planned) {
          compute_todo(todo, select_listed(order + e, m, todo), by_pair, nullptr, mymax, myarg);
          continue;
        }
        // planned: the law into the chunk buffer, then its outputs where they are read: what the
        // owners of the later ranges add, packed in the order they read it, and what this range
        // adds, at the pair's place among its cross pairs
        const int32_t* halo = CJO + CS[t] + e;
        const int32_t nsel = select_listed(order + e, m, todo, halo, todo_halo);
        compute_todo(todo, nsel, Outs{}, &loc, mymax, myarg, todo_halo);
        int32_t done = 0;  // entries of todo (the chunk's computed pairs) passed
        for (int32_t q = e; q < e + m; ++q) {
          const int32_t c = order[q], slot = XSO[CS[t] + q];
          const int32_t ce = done < nsel && todo[done] == c ? done++ : -1;  // its chunk entry
          // the owner of i2 read these lines in the last step: ask for them a few slots ahead
          if ((slot & 63) == 0) prefetch_for_write(XA + slot, 64);
          XA[slot] = A[c];  // a pair the law did not compute is no contact
          const Vec3 f = A[c] ? ChunkOut::at(loc.f1, ce) : Vec3::Zero();
          const Vec3 t2 = A[c] ? ChunkOut::at(loc.t2, ce) : Vec3::Zero();
          if (streaming) {
            // every slot written, so that the lines go out whole (a non-contact's is never read)
            stream_store(XF + slot, f);
            stream_store(XT + slot, t2);
          } else {
            prefetch_for_write(XF + slot, kPrefetchSlots * sizeof(Vec3));
            prefetch_for_write(XT + slot, kPrefetchSlots * sizeof(Vec3));
            if (A[c]) {
              XF[slot] = f;
              XT[slot] = t2;
            }
          }
          if (A[c]) XO[CPP[CS[t] + q]] = CrossOut{f, ChunkOut::at(loc.t1, ce), ChunkOut::at(loc.br, ce), loc.id2[ce]};
        }
      }
      if (streaming) _mm_sfence();  // the packed slots before the barrier
      if (planned) pre = PRE[t];
      for (int32_t c = FP[p0]; c < pre; c += kChunk)
        compute_todo(todo, select_own(c, std::min(pre, c + kChunk), p1, todo), by_pair, nullptr, mymax, myarg);
      if (planned) TT[3 * t + 1] = omp_get_wtime();
      barrier();
      if (p0 > 0) {
        if (planned) gather_packed(p0, p1);
        else gather_earlier(p0, p1);
      }
    }
    int32_t xi = 0;
    const CrossOut* xo = planned ? XO + CS[t] : nullptr;
    for (long b = b0; b < b1; ++b) finish_block(b, p1, pre, list, xo, cnt, xi, todo, loc, mymax, myarg);
    if (streaming) _mm_sfence();  // the halo before the end of the step
    if (team > 1 && planned) TT[3 * t + 2] = omp_get_wtime();
  }
};

// The sweeps of one step on nt threads: each thread's largest overlap ratio and its pair into
// tmax[t], targ[t]. On the team k.TEAM if there is one (of nt threads), else in an OpenMP region.
struct StepJob {
  const StepData* k;
  double* tmax;
  long* targ;
};
void sweep_of(const StepJob& j, int t, int team) {
  const StepKernel mine(*j.k);  // a private copy: its members stay in registers
  double mymax;
  long myarg;
  mine.sweep(t, team, mymax, myarg);
  j.tmax[t] = mymax;
  j.targ[t] = myarg;
}
void team_sweep(void* ctx, int t) {
  const StepJob& j = *static_cast<const StepJob*>(ctx);
  sweep_of(j, t, j.k->T);
}
void run_step(const StepData& k, int nt, double* tmax, long* targ) {
  StepJob job{&k, tmax, targ};
  if (k.TEAM) {
    k.TEAM->run(&team_sweep, &job);
    return;
  }
#pragma omp parallel num_threads(nt)
  sweep_of(job, omp_get_thread_num(), omp_get_num_threads());
}
