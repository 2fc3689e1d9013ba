// PFV benchmark: seconds per phase, peak RSS and permeability vs Kozeny-Carman.
//
// Usage: bench_flow --state STATE.h5   a state made by the tools (make bench uses dense 100 kPa packings)
//        bench_flow [N ...]            random relaxed packings of N spheres (default 5000 50000)
//        bench_flow --file state.bin   a raw little-endian float64 file: Lx Ly Lz, then x y z r per sphere
// Options: --solver amg|cholmod|cg, --repeat k (best of k), --seed s, --margin f, --min-length f,
//          --amg-strength theta (flow.amg_strength), --rmin r (smallest radius of generated packings, m; largest is 1.5e-3), --tol t (iterative solvers), --no-constrictions (skip throat constriction radii), --save prefix (write each generated
//          packing as prefix<N>.bin in the --file format).
// One core: run with OMP_NUM_THREADS=1 (the geometry loops are OpenMP-parallel).
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "flow_solver.h"
#include "stage_flow.h"  // kozeny_carman
#include "state_io.h"
#include "tool.h"  // peak_resident_bytes
#include "triangulation.h"

using namespace suff;

namespace {

double cpu_seconds() {
  rusage u;
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

bool read_raw(const std::string& path, std::vector<Vec3>& x, std::vector<double>& r, Vec3& L) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return false;
  f.clear();
  f.seekg(0, std::ios::end);
  size_t bytes = static_cast<size_t>(f.tellg());
  f.seekg(0);
  std::vector<double> d(bytes / sizeof(double));
  f.read(reinterpret_cast<char*>(d.data()), static_cast<std::streamsize>(d.size() * sizeof(double)));
  if (d.size() < 3 || (d.size() - 3) % 4 != 0) return false;
  L = Vec3(d[0], d[1], d[2]);
  size_t n = (d.size() - 3) / 4;
  x.resize(n);
  r.resize(n);
  for (size_t i = 0; i < n; ++i) {
    x[i] = Vec3(d[3 + 4 * i], d[4 + 4 * i], d[5 + 4 * i]);
    r[i] = d[6 + 4 * i];
  }
  return true;
}

void run(const std::string& label, const std::vector<Vec3>& x, const std::vector<double>& r, const Vec3& L,
         const FlowParams& fp, int repeat) {
  FlowResult best;
  double best_total = 1e300, best_cpu = 0;
  for (int k = 0; k < repeat; ++k) {
    double c0 = cpu_seconds();
    FlowResult res = solve_flow(x, r, L, fp);
    double cpu = cpu_seconds() - c0;
    if (res.timings.total() < best_total) {
      best_total = res.timings.total();
      best_cpu = cpu;
      best = std::move(res);
    }
  }
  double vs = 0, dsum = 0;
  for (double q : r) {
    vs += 4.0 / 3.0 * M_PI * q * q * q;
    dsum += 2 * q;
  }
  const double n = 1 - vs / L.prod(), d = dsum / r.size();
  const double kc = kozeny_carman(d, n);
  const FlowTimings& t = best.timings;
  Vec3 expected = -best.pressure_gradient * L.prod();
  if (std::getenv("SUFF_COND")) {
    std::vector<double> c;
    for (const Throat& th : best.net.throats) c.push_back(th.transmissibility);
    std::sort(c.begin(), c.end());
    for (double f : {0.0, 0.001, 0.01, 0.1, 0.5, 0.9, 0.99, 0.999, 1.0})
      std::printf("  g/l quantile %.3f: %.3g\n", f, c[static_cast<size_t>(f * (c.size() - 1))]);
  }
  std::printf("%s: spheres %zu, pores %zu, throats %zu, hidden %d, margin %.3g m (retries %d)\n", label.c_str(),
              x.size(), best.net.pores.size(), best.net.throats.size(), best.hidden_spheres, best.net.margin,
              best.net.margin_retries);
  std::printf("  seconds: triangulate %.4f  geometry %.4f  assemble %.4f  factorise %.4f  solve %.4f  forces %.4f"
              "  total %.4f  (best of %d, solver %s)\n",
              t.triangulate, t.geometry, t.assemble, t.factorise, t.solve, t.forces, t.total(), repeat,
              fp.solver.c_str());
  std::printf("  per sphere: %.2f us;  process CPU time of that solve %.4f s;  peak RSS %.1f MB\n",
              1e6 * t.total() / x.size(), best_cpu, peak_resident_bytes() / (1024.0 * 1024.0));
  {
    // Process CPU time per phase (robust to other load on the machine), from the building blocks.
    double c0 = cpu_seconds();
    PeriodicTriangulation tri = triangulate_periodic(x, r, L, fp.image_margin);
    double c1 = cpu_seconds();
    PoreNetwork net = build_pore_network(tri, fp.network_options(), fp.permeability_factor, fp.viscosity);
    double c2 = cpu_seconds();
    std::vector<double> p =
        solve_pressure(net, fp.pressure_gradient(), fp.solver, fp.cg_tolerance, nullptr, nullptr, fp.amg);
    double c3 = cpu_seconds();
    std::vector<Vec3> f = fluid_forces(net, p, fp.pressure_gradient());
    double c4 = cpu_seconds();
    std::printf("  CPU seconds (separate run): triangulate %.4f  geometry %.4f  pressure (assemble+factorise+solve) "
                "%.4f  forces %.4f  total %.4f\n",
                c1 - c0, c2 - c1, c3 - c2, c4 - c3, c4 - c0);
  }
  std::printf("  triangulate = CGAL insertion %.4f + classification/matching/check %.4f (%d points inserted)\n",
              best.net.insert_seconds, best.net.classify_seconds, best.net.inserted_points);
  std::printf("  solver: %d iterations, %d levels, relative residual %.2e\n", best.solver.iterations, best.solver.levels,
              best.solver.residual);
  std::printf("  porosity %.4f, mean d %.4g m: k = %.4g m^2, Kozeny-Carman %.4g m^2, ratio %.3f\n", n, d,
              best.permeability, kc, best.permeability / kc);
  std::printf("  total force error %.2e (relative), max flux residual %.2e, guarded lengths %d, clamped areas %d\n",
              (best.total_force - expected).norm() / expected.norm(), best.max_flux_residual,
              best.net.guarded_lengths, best.net.clamped_fluid_areas);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> sizes;
  std::string file, save, state_file;
  FlowParams fp;
  fp.gradient = 1.0;
  int repeat = 3;
  double rmin = 0.5e-3;
  unsigned seed = 1;
  for (int a = 1; a < argc; ++a) {
    std::string s = argv[a];
    if (s == "--file" && a + 1 < argc) file = argv[++a];
    else if (s == "--state" && a + 1 < argc) state_file = argv[++a];
    else if (s == "--solver" && a + 1 < argc) fp.solver = argv[++a];
    else if (s == "--repeat" && a + 1 < argc) repeat = std::max(1, std::atoi(argv[++a]));
    else if (s == "--seed" && a + 1 < argc) seed = static_cast<unsigned>(std::atoi(argv[++a]));
    else if (s == "--margin" && a + 1 < argc) fp.image_margin = std::atof(argv[++a]);
    else if (s == "--min-length" && a + 1 < argc) fp.min_throat_length = std::atof(argv[++a]);
    else if (s == "--rmin" && a + 1 < argc) rmin = std::atof(argv[++a]);
    else if (s == "--tol" && a + 1 < argc) fp.cg_tolerance = std::atof(argv[++a]);
    else if (s == "--amg-strength" && a + 1 < argc) fp.amg.strength = std::atof(argv[++a]);
    else if (s == "--amg-decay" && a + 1 < argc) fp.amg.strength_decay = std::atof(argv[++a]);
    else if (s == "--no-constrictions") fp.constrictions = false;
    else if (s == "--constrictions") fp.constrictions = true;
    else if (s == "--save" && a + 1 < argc) save = argv[++a];
    else if (!s.empty() && std::isdigit(static_cast<unsigned char>(s[0]))) sizes.push_back(std::atoi(s.c_str()));
    else {
      std::fprintf(stderr, "usage: bench_flow [N ...] [--state state.h5] [--file raw.bin] [--solver cholmod|cg] [--repeat k]\n");
      return 2;
    }
  }
  try {
    if (!state_file.empty()) {  // a state made by the tools (e.g. bin/compress)
      State st = read_state(state_file);
      run(state_file + " (N=" + std::to_string(st.particles.size()) + ")", st.particles.position, st.particles.radius,
          st.cell.edges, fp, st.particles.size() > 20000 ? 1 : repeat);
      return 0;
    }
    if (!file.empty()) {
      std::vector<Vec3> x;
      std::vector<double> r;
      Vec3 L;
      if (!read_raw(file, x, r, L)) {
        std::fprintf(stderr, "bench_flow: cannot read %s\n", file.c_str());
        return 3;
      }
      run(file, x, r, L, fp, repeat);
      return 0;
    }
    if (sizes.empty()) sizes = {5000, 50000};
    for (int n : sizes) {
      std::vector<Vec3> x;
      std::vector<double> r;
      auto t0 = std::chrono::steady_clock::now();
      // Radii uniform in [rmin, 1.5 mm] (default diameters 1-3 mm), relaxed from a random placement at
      // solid fraction 0.6.
      Vec3 L = random_periodic_packing(n, rmin, 1.5e-3, 0.6, seed, 400, x, r);
      double tg = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::printf("packing of %d spheres generated in %.2f s (not timed below)\n", n, tg);
      if (!save.empty()) {
        std::ofstream o(save + std::to_string(n) + ".bin", std::ios::binary);
        o.write(reinterpret_cast<const char*>(L.data()), 3 * sizeof(double));
        for (int i = 0; i < n; ++i) {
          double rec[4] = {x[i][0], x[i][1], x[i][2], r[i]};
          o.write(reinterpret_cast<const char*>(rec), sizeof rec);
        }
      }
      run("random N=" + std::to_string(n), x, r, L, fp, n > 20000 ? 1 : repeat);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_flow: %s\n", e.what());
    return 1;
  }
  return 0;
}
