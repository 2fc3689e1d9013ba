// DEM engine set-up and bookkeeping (dem layer, see dem_engine.h): construction from a State,
// contact history loading, the Verlet list rebuild with history moved over by pair key, per-particle
// contact summaries and the write-back into the State.
#include <omp.h>

#include <algorithm>
#include <cmath>

#include "contact_law.h"
#include "dem_engine.h"
#include "errors.h"

namespace suff {

using namespace dem_detail;

DemEngineImpl::DemEngineImpl(State& s, const DemParams& p, const ServoParams& sp, int threads)
    : st(s), P(s.particles), prm(p), sprm(sp) {
  prm.validate();
  sprm.validate();
  nt = threads > 0 ? threads : omp_get_max_threads();
  check_particles();
  derive();
  load_contacts();
  drop_twist_if_off();
  stress = st.stress;
  unbalanced = st.unbalanced_force;
  rebuild();
  n_contacts = 0;
  for (uint8_t a : active) n_contacts += a;
  start_energy = kinetic() + elastic_energy_from_geometry();
  work_in = 0;
}

void DemEngineImpl::derive() {
  const size_t n = P.size();
  if (!dem_kernel_available(prm.kernel))
    throw ConfigError("dem.kernel = " + prm.kernel +
                      ": this CPU has no AVX-512 (x86-64-v4); use vector (the widest kernel the CPU runs), "
                      "vector4 or scalar");
  lanes = prm.kernel == "vector8" || (prm.kernel == "vector" && dem_kernel_available("vector8")) ? 8 : 4;
  tan_phi = std::tan(prm.friction_angle * M_PI / 180.0);
  rmax = 0;
  double rsum = 0;
  for (double r : P.radius) { rmax = std::max(rmax, r); rsum += r; }
  skin_abs = n ? prm.verlet_skin * rsum / n : 0;
  cutoff = 2 * rmax + skin_abs;
  inv_mass.resize(n);
  inv_inertia.resize(n);
  for (size_t i = 0; i < n; ++i) {
    inv_mass[i] = 1.0 / P.mass[i];
    inv_inertia[i] = 1.0 / sphere_inertia(P.mass[i], P.radius[i]);
  }
  disp.assign(n, Vec3::Zero());
  resultant.assign(n, Vec3::Zero());
  acc_f.assign(n, Vec3::Zero());
  acc_t.assign(n, Vec3::Zero());
  wrapd.assign(n, {0, 0, 0});
  st.time_step = critical_time_step(P, prm);
  check_cell();
}

// Wrap positions into [0, L) and fix contact shifts accordingly (only needed at load).
void DemEngineImpl::load_contacts() {
  const size_t n = P.size();
  std::vector<Int3> added(n, Int3::Zero());
  for (size_t i = 0; i < n; ++i) {
    const Vec3& x = P.position[i];
    bool out = false;
    for (int a = 0; a < 3; ++a) out = out || x[a] < 0 || x[a] >= st.cell.edges[a];
    if (out) {
      Int3 s;
      P.position[i] = st.cell.wrap(x, &s);
      added[i] = -s;
    }
  }
  const Contacts& C = st.contacts;
  const size_t m = C.size();
  if (C.i2.size() != m || C.shift.size() != m || C.shear_force.size() != m || C.rolling_moment.size() != m ||
      !(C.twisting_moment.empty() || C.twisting_moment.size() == m))
    throw InputError("dem: contact arrays have inconsistent sizes");
  const bool has_twist = !C.twisting_moment.empty();
  struct Loaded {
    PairKey k;
    Vec3 fs, mr;
    double mt;
  };
  std::vector<Loaded> L;
  L.reserve(m);
  for (size_t c = 0; c < m; ++c) {
    int32_t a = C.i1[c], b = C.i2[c];
    if (a < 0 || b < 0 || static_cast<size_t>(a) >= n || static_cast<size_t>(b) >= n)
      throw InputError("dem: contact " + std::to_string(c) + " refers to a particle slot out of range");
    if (a == b) throw InputError("dem: contact " + std::to_string(c) + " joins a particle to itself");
    Int3 s = C.shift[c] + added[a] - added[b];
    Vec3 fs = C.shear_force[c], mr = C.rolling_moment[c];
    if (a > b) { std::swap(a, b); s = -s; fs = -fs; mr = -mr; }
    for (int q = 0; q < 3; ++q)
      if (s[q] < -100 || s[q] > 100) throw InputError("dem: contact " + std::to_string(c) + " has an absurd shift");
    Loaded l;
    l.k.i1 = a;
    l.k.i2 = b;
    for (int q = 0; q < 3; ++q) l.k.s[q] = static_cast<int8_t>(s[q]);
    l.fs = fs;
    l.mr = mr;
    l.mt = has_twist ? C.twisting_moment[c] : 0.0;  // along n: unchanged by the swap
    L.push_back(l);
  }
  std::sort(L.begin(), L.end(), [](const Loaded& x, const Loaded& y) { return x.k < y.k; });
  key.clear(); shear.clear(); roll.clear(); twist.clear(); active.clear();
  for (const auto& l : L) {
    if (!key.empty() && key.back() == l.k) continue;  // duplicate entry: keep the first
    key.push_back(l.k);
    shear.push_back(l.fs);
    roll.push_back(l.mr);
    twist.push_back(l.mt);
    active.push_back(1);
  }
  f1.assign(key.size(), Vec3::Zero());  // per-pair arrays run parallel to key from here on
}

// Without a twisting stiffness the twisting moment is not part of the law: no stale history is
// kept (nor written back) from a file or from an earlier set of parameters.
void DemEngineImpl::drop_twist_if_off() {
  if (!(prm.twisting_stiffness > 0)) std::fill(twist.begin(), twist.end(), 0.0);
}

// New Verlet list: candidates within cutoff, plus every currently active contact; history moved
// over by key. Adjacency (per particle, in pair-key order) rebuilt.
void DemEngineImpl::rebuild() {
  const double t0 = omp_get_wtime();
  check_cell();
  find_candidate_pairs(st.cell, P.position, P.radius, skin_abs, scratch, nt);
  // merge with active old pairs (both sorted)
  std::vector<PairKey> nk;
  std::vector<uint8_t> na;
  std::vector<Vec3> ns, nr, nf;
  std::vector<double> nt_;
  nk.reserve(scratch.size() + 16);
  size_t a = 0, b = 0;
  const size_t na_old = key.size();
  while (a < scratch.size() || b < na_old) {
    // skip inactive old pairs
    if (b < na_old && !active[b]) { ++b; continue; }
    bool take_new;
    bool same = false;
    if (a >= scratch.size()) take_new = false;
    else if (b >= na_old) take_new = true;
    else if (scratch[a] == key[b]) { same = true; take_new = false; }
    else take_new = scratch[a] < key[b];
    if (take_new) {
      nk.push_back(scratch[a]); na.push_back(0); ns.push_back(Vec3::Zero()); nr.push_back(Vec3::Zero());
      nt_.push_back(0.0); nf.push_back(Vec3::Zero());
      ++a;
    } else {
      nk.push_back(key[b]); na.push_back(1); ns.push_back(shear[b]); nr.push_back(roll[b]);
      nt_.push_back(twist[b]); nf.push_back(f1[b]);
      ++b;
      if (same) ++a;
    }
  }
  // The last step's contact forces (f1) move over with their pairs: the contact summaries, the
  // detachment check and the unbalanced force read them after a step that ended with a rebuild.
  key.swap(nk); active.swap(na); shear.swap(ns); roll.swap(nr); twist.swap(nt_); f1.swap(nf);
  const size_t np = key.size();
  t1.assign(np, Vec3::Zero()); t2.assign(np, Vec3::Zero());
  branch.assign(np, Vec3::Zero());
  branch_inv_d2.assign(np, 0.0);
  kn.resize(np); kr.resize(np);
  for (size_t c = 0; c < np; ++c) {
    const ContactStiffness k = contact_stiffness(P.radius[key[c].i1], P.radius[key[c].i2], prm.young_modulus,
                                                 prm.stiffness_ratio, prm.rolling_stiffness);
    kn[c] = k.kn;
    kr[c] = k.kr;
  }
  const size_t n = P.size();
  first_pair.assign(n + 1, 0);
  for (size_t c = 0; c < np; ++c) first_pair[key[c].i1 + 1]++;
  for (size_t i = 0; i < n; ++i) first_pair[i + 1] += first_pair[i];
  adj_start.assign(n + 1, 0);
  for (size_t c = 0; c < np; ++c) adj_start[key[c].i2 + 1]++;
  for (size_t i = 0; i < n; ++i) adj_start[i + 1] += adj_start[i];
  adj.resize(adj_start[n]);
  std::vector<int32_t> fill(adj_start.begin(), adj_start.end() - 1);
  for (size_t c = 0; c < np; ++c) {
    adj[fill[key[c].i2]++] = static_cast<int32_t>(c);
  }
  balance_threads();
  for (auto& d : disp) d.setZero();
  max_disp = 0;
  edges_at_rebuild = st.cell.edges;
  tm.neighbours += omp_get_wtime() - t0;
  tm.rebuilds++;
}

long DemEngineImpl::block_first_pair(long b) const {
  const long n = static_cast<long>(P.size());
  return first_pair[std::min(n, b * dem_detail::kBlock)];
}

void DemEngineImpl::balance_threads() {
  using dem_detail::kBlock;
  const long n = static_cast<long>(P.size());
  const long nblocks = (n + kBlock - 1) / kBlock;
  const auto pair_at = [this](long b) { return block_first_pair(b); };
  // ranges of whole blocks holding about total / nt pairs each (a pair belongs to its i1's range)
  thread_blocks.assign(nt + 1, nblocks);
  thread_blocks[0] = 0;
  const long total = pair_at(nblocks);
  long b = 0;
  for (int t = 1; t < nt; ++t) {
    const long goal = total * t / nt;
    while (b < nblocks && pair_at(b + 1) <= goal) ++b;
    // the nearer of the two block boundaries around the goal, at least one block per range
    if (b < nblocks && goal - pair_at(b) > pair_at(b + 1) - goal) ++b;
    b = std::max(b, thread_blocks[t - 1] + 1);
    thread_blocks[t] = std::min(b, nblocks);
  }
  // the pairs reaching into a later range; the others start with as many own pairs as the most
  cross_pairs.clear();
  cross_start.assign(nt + 1, 0);
  for (int t = 0; t < nt; ++t) {
    const long p1 = std::min(n, thread_blocks[t + 1] * kBlock);
    for (long c = pair_at(thread_blocks[t]); c < pair_at(thread_blocks[t + 1]); ++c)
      if (key[c].i2 >= p1) cross_pairs.push_back(static_cast<int32_t>(c));
    cross_start[t + 1] = static_cast<int32_t>(cross_pairs.size());
  }
  // the packed slots: particle by particle of the later ranges, its pairs with an i1 of an earlier
  // range in adjacency (key) order, as gather_earlier reads them (none with one thread)
  std::vector<int32_t> slot_of(nt > 1 ? key.size() : 0, -1);
  gather_start.assign(nt > 1 ? n + 1 : 0, 0);
  int32_t slots = 0;
  for (int t = 1; t < nt; ++t) {
    const long p0 = std::min(n, thread_blocks[t] * kBlock), p1 = std::min(n, thread_blocks[t + 1] * kBlock);
    for (long p = p0; p < p1; ++p) {
      gather_start[p] = slots;
      for (int32_t e = adj_start[p]; e < adj_start[p + 1]; ++e) {
        const int32_t c = adj[e];
        if (key[c].i1 >= p0) break;
        slot_of[c] = slots++;
      }
    }
  }
  if (nt > 1) gather_start[n] = slots;
  // the order of computing them, with their packed and halo slots
  halo_slot.assign(nt > 1 ? n : 0, -1);
  for (int32_t c : cross_pairs) halo_slot[key[c].i2] = 0;
  int32_t halos = 0;
  for (long p = 0; p < static_cast<long>(halo_slot.size()); ++p)
    if (halo_slot[p] == 0) halo_slot[p] = ++halos;  // 1-based while marking, 0-based below
  for (int32_t& h : halo_slot) h -= 1;
  std::vector<int32_t> pos_of(nt > 1 ? key.size() : 0, -1);
  for (size_t j = 0; j < cross_pairs.size(); ++j) pos_of[cross_pairs[j]] = static_cast<int32_t>(j);
  cross_order = cross_pairs;
  for (int t = 0; t < nt; ++t)
    std::sort(cross_order.begin() + cross_start[t], cross_order.begin() + cross_start[t + 1],
              [this](int32_t a, int32_t b) { return key[a].i2 != key[b].i2 ? key[a].i2 < key[b].i2 : a < b; });
  cross_order_slot.resize(cross_order.size());
  cross_order_halo.resize(cross_order.size());
  cross_order_pos.resize(cross_order.size());
  for (size_t e = 0; e < cross_order.size(); ++e) {
    cross_order_slot[e] = slot_of[cross_order[e]];
    cross_order_halo[e] = halo_slot[key[cross_order[e]].i2];
    cross_order_pos[e] = pos_of[cross_order[e]];
  }
  halo.assign(3 * static_cast<size_t>(halos), Vec3::Zero());
  halo_stale = true;
  packed_f.assign(slots, Vec3::Zero());
  packed_t.assign(slots, Vec3::Zero());
  packed_active.assign(slots, 0);
  cross_out.assign(cross_pairs.size(), dem_detail::CrossOut{});
  long most = 0;
  for (int t = 0; t < nt; ++t) most = std::max<long>(most, cross_start[t + 1] - cross_start[t]);
  pre_base.assign(nt, 0);
  for (int t = 0; t < nt; ++t) pre_base[t] = static_cast<double>(most - (cross_start[t + 1] - cross_start[t]));
  if (pre_extra.size() != static_cast<size_t>(nt)) pre_extra.assign(nt, 0);
  thread_times.assign(3 * nt, 0);
  learn_balance();
}

bool DemEngineImpl::streaming_stores() const {
  if (prm.cross_stores == "auto") return stores.mode == 1;
  return prm.cross_stores == "streaming";
}

void DemEngineImpl::learn_stores(double step_seconds) {
  if (prm.cross_stores != "auto") return;
  StoreChooser& c = stores;
  c.sum += step_seconds;
  if (++c.steps < kStoreWindow) return;
  const double mean = c.sum / static_cast<double>(c.steps);
  c.estimate[c.mode] = c.known[c.mode] ? (1 - kStoreWeight) * c.estimate[c.mode] + kStoreWeight * mean : mean;
  c.known[c.mode] = true;
  c.sum = 0;
  c.steps = 0;
  ++c.windows;
  const int best = c.estimate[1] < c.estimate[0] ? 1 : 0;
  if (!c.known[0] || !c.known[1]) c.mode = c.known[0] ? 1 : 0;
  else if (c.windows % kStoreRetry == 0) c.mode = 1 - best;
  else c.mode = best;
}

void DemEngineImpl::learn_balance() {
  const auto pair_at = [this](long b) { return block_first_pair(b); };
  pre_pairs.assign(nt, 0);
  if (nt > 1 && thread_times[1] > 0) {
    // seconds per own pair after the barrier, and each thread's lead at the barrier
    double after = 0, pairs = 0, latest = -kInf;
    for (int t = 0; t < nt; ++t) {
      after += thread_times[3 * t + 2] - thread_times[3 * t + 1];
      pairs += static_cast<double>(pair_at(thread_blocks[t + 1]) - pair_at(thread_blocks[t])) - pre_base[t] - pre_extra[t];
      latest = std::max(latest, thread_times[3 * t + 1] - thread_times[3 * t]);
    }
    if (after > 0 && pairs > 0) {
      const double per_pair = after / pairs;
      double least = kInf;
      for (int t = 0; t < nt; ++t) {
        const double lead = latest - (thread_times[3 * t + 1] - thread_times[3 * t]);
        pre_extra[t] += 0.5 * lead / per_pair;  // half the lead per step: no overshoot on noise
        least = std::min(least, pre_extra[t]);
      }
      for (int t = 0; t < nt; ++t) pre_extra[t] -= least;  // the latest thread takes no extra
    }
  }
  for (int t = 0; t < nt; ++t) {
    const long c0 = pair_at(thread_blocks[t]), c1 = pair_at(thread_blocks[t + 1]);
    const double want = static_cast<double>(c0) + (nt > 1 ? pre_base[t] + pre_extra[t] : 0.0);
    pre_pairs[t] = static_cast<int32_t>(std::clamp<double>(want, static_cast<double>(c0), static_cast<double>(c1)));
  }
}

void DemEngineImpl::run(int64_t steps) {
  halo_stale = true;
  for (int64_t s = 0; s < steps; ++s) {
    keep_forces = s == steps - 1;  // the observables after run() read every contact's force
    step_fused();
    finish_step();
  }
}

ParticleContactSummary DemEngineImpl::summary(size_t p) const {
  ParticleContactSummary s;
  double sum = 0;
  for (int32_t e = adj_start[p]; e < adj_start[p + 1]; ++e) {  // p is particle 2
    const int32_t c = adj[e];
    if (active[c]) add_contact_force(s, sum, -f1[c]);
  }
  for (int32_t c = first_pair[p]; c < first_pair[p + 1]; ++c)  // p is particle 1
    if (active[c]) add_contact_force(s, sum, f1[c]);
  finish_contact_summary(s, sum);
  return s;
}

void DemEngineImpl::sync() {
  Contacts& C = st.contacts;
  C.clear();
  const Vec3 L = st.cell.edges;
  for (size_t c = 0; c < key.size(); ++c) {
    if (!active[c]) continue;
    const PairKey& k = key[c];
    C.i1.push_back(k.i1);
    C.i2.push_back(k.i2);
    C.shift.push_back(Int3(k.s[0], k.s[1], k.s[2]));
    C.shear_force.push_back(shear[c]);
    C.rolling_moment.push_back(roll[c]);
    C.twisting_moment.push_back(twist[c]);
    // normal and normal force from the current geometry
    Vec3 l = P.position[k.i2] - P.position[k.i1];
    for (int q = 0; q < 3; ++q) l[q] += k.s[q] * L[q];
    const double d = l.norm();
    const Vec3 nn = d > 0 ? Vec3(l / d) : Vec3(1, 0, 0);
    const double dn = P.radius[k.i1] + P.radius[k.i2] - d;
    C.normal.push_back(nn);
    C.normal_force.push_back(-normal_force(kn[c], dn) * nn);
  }
  st.stress = stress;
  st.unbalanced_force = unbalanced_force();
  st.porosity = st.compute_porosity();
}

size_t DemEngineImpl::rest_rattlers() {
  std::vector<uint8_t> touched(P.size(), 0);
  for (size_t c = 0; c < key.size(); ++c)
    if (active[c]) touched[key[c].i1] = touched[key[c].i2] = 1;
  size_t n = 0;
  for (size_t p = 0; p < P.size(); ++p)
    if (!touched[p]) {
      P.velocity[p].setZero();
      P.angular_velocity[p].setZero();
      ++n;
    }
  return n;
}

size_t DemEngineImpl::memory() const {
  auto cap = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  return cap(inv_mass) + cap(inv_inertia) + cap(disp) + cap(wrapd) + cap(key) + cap(active) + cap(shear) +
         cap(roll) + cap(twist) + cap(f1) + cap(t1) + cap(t2) + cap(branch) + cap(kn) + cap(kr) + cap(adj_start) + cap(first_pair) +
         cap(adj) + cap(blocks) + cap(scratch) + cap(acc_f) + cap(acc_t) + cap(branch_inv_d2) + cap(cross_pairs) +
         cap(cross_start) + cap(pre_pairs) + cap(gather_start) + cap(packed_f) + cap(packed_t) +
         cap(packed_active) + cap(cross_order) + cap(cross_order_slot) + cap(cross_order_halo) + cap(halo_slot) +
         cap(cross_order_pos) + cap(cross_out) + cap(halo);
}

}  // namespace suff
