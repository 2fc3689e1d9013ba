// DEM engine benchmark: ns per particle-step on 1 and 2 threads in a dense 100 kPa packing.
// Usage: build/bench/bench_dem [--state STATE.h5]... [N ...]   (default 5000 20000)
// --state: a dense packing made by the tools (bin/pack + bin/compress); `make bench` uses these.
// Environment: BENCH_ONE_THREAD=1 skips the 2-thread run; BENCH_TWIST=<alpha_tw> turns the twisting
// moment on (dem.twisting_stiffness); BENCH_SKIN=<s> sets the Verlet skin (dem.verlet_skin);
// Each round also times an arithmetic loop on one and two threads before and after its 2-thread
// run (ceiling_ratio): the two-thread ratio the machine itself gives at that moment; and the time a
// cache line takes from one thread to the other (handoff_ns), which the pairs across the threads'
// ranges pay.
// BENCH_KERNEL=<k> sets the contact law's kernel (dem.kernel: vector, vector8, vector4, scalar);
// BENCH_STORES=<m> how the threads write what the other core reads (dem.cross_stores: auto, cached,
// streaming);
// BENCH_ROUNDS=<k> (default 3): k rounds of a 1-thread and a 2-thread run, alternating, so that the
// ratio is taken side by side on a shared machine, whose load changes within minutes; the table gives
// the medians of the rounds and the ratios' range.
// The packing (N spheres, PSD linear by mass between d = 0.15 mm and 3d, isotropic compression to
// 100 kPa with friction 0) is prepared once and cached in build/bench_dem_<N>.bin; N = 4 M with
// M >= 5000 is made by tiling the packing of M spheres 2 x 2 x 1 (periodic copies).
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <ctime>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "dem.h"
#include "dem_sample.h"
#include "state_io.h"

using namespace suff;

namespace {

const int kVersion = 2;

bool load(const std::string& f, State& s) {
  std::ifstream in(f, std::ios::binary);
  if (!in) return false;
  int v = 0;
  uint64_t n = 0;
  in.read(reinterpret_cast<char*>(&v), sizeof v);
  if (v != kVersion) return false;
  in.read(reinterpret_cast<char*>(&n), sizeof n);
  s.particles.resize(n);
  in.read(reinterpret_cast<char*>(s.cell.edges.data()), sizeof(Vec3));
  in.read(reinterpret_cast<char*>(s.cell.reference_edges.data()), sizeof(Vec3));
  in.read(reinterpret_cast<char*>(s.particles.position.data()), n * sizeof(Vec3));
  in.read(reinterpret_cast<char*>(s.particles.radius.data()), n * sizeof(double));
  in.read(reinterpret_cast<char*>(s.particles.mass.data()), n * sizeof(double));
  for (uint64_t i = 0; i < n; ++i) s.particles.id[i] = static_cast<int64_t>(i);
  return static_cast<bool>(in);
}

void save(const std::string& f, const State& s) {
  std::ofstream out(f, std::ios::binary);
  uint64_t n = s.particles.size();
  out.write(reinterpret_cast<const char*>(&kVersion), sizeof kVersion);
  out.write(reinterpret_cast<const char*>(&n), sizeof n);
  out.write(reinterpret_cast<const char*>(s.cell.edges.data()), sizeof(Vec3));
  out.write(reinterpret_cast<const char*>(s.cell.reference_edges.data()), sizeof(Vec3));
  out.write(reinterpret_cast<const char*>(s.particles.position.data()), n * sizeof(Vec3));
  out.write(reinterpret_cast<const char*>(s.particles.radius.data()), n * sizeof(double));
  out.write(reinterpret_cast<const char*>(s.particles.mass.data()), n * sizeof(double));
}

State prepare(size_t n) {
  const std::string file = "build/bench_dem_" + std::to_string(n) + ".bin";
  State s;
  if (load(file, s)) {
    std::printf("N=%zu: packing loaded from %s\n", n, file.c_str());
    return s;
  }
  if (n % 4 == 0 && n / 4 >= 5000) {
    // Tile a prepared packing of n/4 spheres 2 x 2 x 1: an equilibrated periodic packing at once.
    const State q = prepare(n / 4);
    const size_t m = q.particles.size();
    s.cell = q.cell;
    s.cell.edges = q.cell.edges.cwiseProduct(Vec3(2, 2, 1));
    s.cell.reference_edges = q.cell.reference_edges.cwiseProduct(Vec3(2, 2, 1));
    s.particles.resize(n);
    for (int t = 0; t < 4; ++t) {
      const Vec3 off((t & 1) * q.cell.edges[0], ((t >> 1) & 1) * q.cell.edges[1], 0);
      for (size_t i = 0; i < m; ++i) {
        const size_t k = t * m + i;
        s.particles.position[k] = q.particles.position[i] + off;
        s.particles.radius[k] = q.particles.radius[i];
        s.particles.mass[k] = q.particles.mass[i];
        s.particles.id[k] = static_cast<int64_t>(k);
      }
    }
    std::printf("N=%zu: packing tiled 2x2x1 from N=%zu\n", n, m);
    return s;
  }
  const double t0 = omp_get_wtime();
  s = random_loose_packing(n, 1.5e-4, 4.5e-4, 0.35, 2024);
  DemParams p;
  p.friction_angle = 0;
  p.rolling_friction = 0;
  ServoParams sp;
  sp.max_strain_rate = 1000;
  sp.unbalanced_tolerance = 1e-2;
  sp.stress_tolerance = 0.02;
  DemEngine e(s, p, sp, 1);  // one thread: robust on a shared machine
  e.set_isotropic_stress_goal(1e5);
  bool ok = false;
  const int64_t steps = e.run_until_goal(200000, 200, &ok);
  e.sync_to_state();
  std::printf("N=%zu: packing prepared in %.1f s (%lld steps, goal %s, p = %.1f kPa, porosity %.3f)\n", n,
              omp_get_wtime() - t0, static_cast<long long>(steps), ok ? "reached" : "NOT reached",
              e.mean_stress() / 1e3, s.porosity);
  save(file, s);
  return s;
}

// The CPU time of the process, or of the calling thread alone (a one-thread run: OpenMP's workers
// may still spin after the previous two-thread region, and the process clock would count them).
double cpu_seconds(bool this_thread = false) {
  timespec ts;
  clock_gettime(this_thread ? CLOCK_THREAD_CPUTIME_ID : CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

double load_average() {
  std::ifstream in("/proc/loadavg");
  double l = -1;
  in >> l;
  return l;
}

long rss_kb() {
  std::ifstream in("/proc/self/status");
  std::string k;
  while (in >> k) {
    if (k == "VmRSS:") { long v; in >> v; return v; }
  }
  return -1;
}

// The machine's own two-thread ratio at this moment: the same arithmetic (independent chains of
// multiply-adds, no memory traffic, no synchronisation but the join) on one thread, then split
// over two. On a quiet machine it is 2; when the host takes the second core away part of the time
// it falls (1.2-2.0 within a minute on this one), and the DEM's ratio cannot be above it.
double ceiling_ratio() {
  const long work = 60000000;  // about 0.1 s on one thread
  double t[2] = {0, 0};
  for (int threads = 1; threads <= 2; ++threads) {
    double sink = 0;
    const double t0 = omp_get_wtime();
#pragma omp parallel num_threads(threads) reduction(+ : sink)
    {
      double x = 1.0 + 1e-9 * omp_get_thread_num();
      const long mine = work / omp_get_num_threads();
      for (long i = 0; i < mine; ++i) x = x * 1.0000001 + 1e-9;
      sink += x;
    }
    t[threads - 1] = omp_get_wtime() - t0;
    if (sink == 0) std::printf(" ");  // keeps the loop
  }
  return t[0] / t[1];
}

// The time one thread's store takes to reach the other (ns): a flag handed back and forth between
// two threads, one cache line. Same chip: tens of ns; the two cores of this VM 160-220 ns when
// measured (they sit far apart on the host), which is what every pair reaching across the two
// threads' ranges pays on its scattered reads.
double handoff_ns() {
  std::atomic<int> flag{0};
  const int rounds = 20000;
  double t = 0;
#pragma omp parallel num_threads(2)
  {
    const int me = omp_get_thread_num();
#pragma omp barrier
    const double t0 = omp_get_wtime();
    for (int i = 0; i < rounds; ++i) {
      const int mine = 2 * i + me;
      while (flag.load(std::memory_order_acquire) != mine) {
      }
      flag.store(mine + 1, std::memory_order_release);
    }
    if (me == 0) t = omp_get_wtime() - t0;
  }
  return t / (2.0 * rounds) * 1e9;
}

struct Result {
  double ns = 0, cpu_ns = 0, zc = 0, bytes = 0, pairs = 0;
  DemTimings tm;
  int64_t k = 0;
};

Result time_it(const State& s0, int threads, int64_t k) {
  State s = s0;
  s.servo.goal = Vec3(1e5, 1e5, 1e5);
  DemParams p;  // real friction (30 deg) and rolling resistance
  // BENCH_TWIST=<alpha_tw>: with the twisting moment (the experiments use 2), to chart its cost
  if (const char* t = std::getenv("BENCH_TWIST")) p.twisting_stiffness = std::atof(t);
  // BENCH_SKIN=<fraction of the mean radius>: the Verlet skin (dem.verlet_skin), to chart its cost
  if (const char* t = std::getenv("BENCH_SKIN")) p.verlet_skin = std::atof(t);
  // BENCH_KERNEL=<vector|vector8|vector4|scalar>: the contact law's kernel (dem.kernel), to chart its cost
  if (const char* t = std::getenv("BENCH_KERNEL")) p.kernel = t;
  // BENCH_STORES=<auto|cached|streaming>: the cross-core stores (dem.cross_stores), to chart their cost
  if (const char* t = std::getenv("BENCH_STORES")) p.cross_stores = t;
  ServoParams sp;
  DemEngine e(s, p, sp, threads);
  e.run(50);  // warm up: contacts form
  const DemTimings before = e.timings();
  const double t0 = omp_get_wtime();
  const double c0 = cpu_seconds(threads == 1);
  e.run(k);
  const double t = omp_get_wtime() - t0;
  const double c = cpu_seconds(threads == 1) - c0;
  Result r;
  r.ns = t / (static_cast<double>(k) * s.particles.size()) * 1e9;
  r.cpu_ns = c / (static_cast<double>(k) * s.particles.size()) * 1e9 / threads;
  r.zc = e.contacts_per_particle();
  r.k = k;
  r.pairs = static_cast<double>(e.neighbour_pairs()) / s.particles.size();
  r.tm = e.timings();
  r.tm.forces -= before.forces;
  r.tm.integrate -= before.integrate;
  r.tm.neighbours -= before.neighbours;
  r.tm.rebuilds -= before.rebuilds;
  const size_t n = s.particles.size();
  const size_t state_bytes = n * (3 * sizeof(Vec3) + 2 * sizeof(double) + sizeof(int64_t) + 1);
  r.bytes = static_cast<double>(e.memory_bytes() + state_bytes) / n;
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<size_t> ns;
  std::vector<std::string> states;  // --state FILE: a packing made by the tools (make bench)
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--state" && i + 1 < argc) states.push_back(argv[++i]);
    else ns.push_back(std::strtoul(argv[i], nullptr, 10));
  }
  if (ns.empty() && states.empty()) ns = {5000, 20000};
  std::vector<State> inputs;
  for (const auto& f : states) {
    inputs.push_back(read_state(f));
    std::printf("N=%zu: packing read from %s (porosity %.3f, made by the tools)\n", inputs.back().particles.size(),
                f.c_str(), inputs.back().compute_porosity());
  }
  for (size_t n : ns) inputs.push_back(prepare(n));
  std::printf("%8s %12s %12s %8s %10s %10s %14s\n", "N", "ns/p-step 1t", "ns/p-step 2t", "speedup",
              "contacts/p", "bytes/p", "RSS kB");
  for (const State& s : inputs) {
    const size_t n = s.particles.size();
    const int64_t k = std::max<int64_t>(200, static_cast<int64_t>(1e7 / n));
    const bool one = std::getenv("BENCH_ONE_THREAD") != nullptr;
    const int rounds = std::getenv("BENCH_ROUNDS") ? std::max(1, std::atoi(std::getenv("BENCH_ROUNDS"))) : 3;
    std::vector<Result> a, b;
    std::vector<double> ratio, ceiling, handoff;
    for (int q = 0; q < rounds; ++q) {
      a.push_back(time_it(s, 1, k));
      if (!one) ceiling.push_back(ceiling_ratio()), handoff.push_back(handoff_ns());
      b.push_back(one ? a.back() : time_it(s, 2, k));
      if (!one) ceiling.back() = std::min(ceiling.back(), ceiling_ratio());  // before and after the 2-thread run
      ratio.push_back(a.back().ns / b.back().ns);
    }
    const auto by_ns = [](const Result& x, const Result& y) { return x.ns < y.ns; };
    // the round of the median time (of an odd count; the lower middle of an even one)
    const auto median = [&](std::vector<Result> v) {
      std::sort(v.begin(), v.end(), by_ns);
      return v[(v.size() - 1) / 2];
    };
    const Result r1 = median(a), r2 = median(b);
    const auto [a_lo, a_hi] = std::minmax_element(a.begin(), a.end(), by_ns);
    const auto [b_lo, b_hi] = std::minmax_element(b.begin(), b.end(), by_ns);
    const auto [q_lo, q_hi] = std::minmax_element(ratio.begin(), ratio.end());
    std::printf("%8zu %12.1f %12.1f %8.2f %10.2f %10.0f %14ld\n", n, r1.ns, r2.ns, r1.ns / r2.ns, r1.zc,
                r1.bytes, rss_kb());
    std::printf("    %d alternating rounds: 1t %.1f-%.1f ns, 2t %.1f-%.1f ns, speedup of a round %.2f-%.2f\n", rounds,
                a_lo->ns, a_hi->ns, b_lo->ns, b_hi->ns, *q_lo, *q_hi);
    if (!one) {
      std::vector<double> eff(ratio.size());
      for (size_t q = 0; q < ratio.size(); ++q) eff[q] = ratio[q] / ceiling[q];
      const auto [c_lo, c_hi] = std::minmax_element(ceiling.begin(), ceiling.end());
      const auto [e_lo, e_hi] = std::minmax_element(eff.begin(), eff.end());
      const auto [h_lo, h_hi] = std::minmax_element(handoff.begin(), handoff.end());
      std::printf("    the machine's own two-thread ratio in those rounds (an arithmetic loop without memory traffic, "
                  "the lower of before and after the 2-thread run): %.2f-%.2f; the DEM's ratio over it %.2f-%.2f; "
                  "a cache line handed between the two threads: %.0f-%.0f ns\n",
                  *c_lo, *c_hi, *e_lo, *e_hi, *h_lo, *h_hi);
    }
    for (const Result* r : {&r1, &r2}) {
      const double tot = r->tm.forces + r->tm.integrate + r->tm.neighbours;
      std::printf("    %s: %lld steps; forces+gather+integrate %.0f%%, reduce/servo/checks %.0f%%, "
                  "neighbours %.0f%% (%lld rebuilds), %.2f Verlet pairs/particle\n",
                  r == &r1 ? "1 thread " : "2 threads", static_cast<long long>(r->k), 100 * r->tm.forces / tot,
                  100 * r->tm.integrate / tot, 100 * r->tm.neighbours / tot,
                  static_cast<long long>(r->tm.rebuilds), r->pairs);
    }
    std::printf("    CPU time per particle-step and thread: 1t %.1f ns, 2t %.1f ns; load average %.2f on %d cores\n",
                r1.cpu_ns, r2.cpu_ns, load_average(), omp_get_num_procs());
    std::fflush(stdout);
  }
  return 0;
}
