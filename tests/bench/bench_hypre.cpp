// Our AMG against hypre's BoomerAMG (issue 12 item 7) on the PFV pressure system of a packing: the
// same matrix and right-hand side (lib/flow_solver.h pressure_system), each as the preconditioner
// of a conjugate gradient to the same relative residual (flow.solver = amg and boomeramg), on one
// core; times (best of --repeat runs; for BoomerAMG set-up and solve together, as hypre is called
// once, including the copy into hypre's matrix), iterations, and the largest difference of each
// solution from CHOLMOD's direct solve, relative to the largest pressure.
//
// Usage: bench_hypre --state STATE.h5 [--tol 1e-10] [--repeat 3]   (make bench: the dense packings)
//        bench_hypre --n N ...                                       a random relaxed packing of N spheres
//                                                                    (bench_flow's: radii 1-1.5 mm, seed 1)

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "flow_solver.h"
#include "pressure_hypre.h"
#include "state_io.h"
#include "triangulation.h"

using namespace suff;

namespace {

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

struct Run {
  double setup = 1e300, solve = 1e300;  // setup < 0: counted in solve
  int iterations = 0;
  double residual = 0;
  Eigen::VectorXd x;
};

void ours(const AmgMatrix& A, const Eigen::VectorXd& b, double tol, Run& r) {
  const double t0 = now();
  const AmgOptions o;  // flow's defaults
  Amg amg;
  amg.build(A, o);
  const double t1 = now();
  r.iterations = amg_pcg(A, amg, b, r.x, tol, static_cast<int>(o.max_iterations), &r.residual);
  const double t2 = now();
  r.setup = std::min(r.setup, t1 - t0);
  r.solve = std::min(r.solve, t2 - t1);
}

void boomer(const AmgMatrix& A, const Eigen::VectorXd& b, double tol, Run& r) {
  // lib/pressure_hypre.h: one call builds hypre's matrix, sets BoomerAMG up and solves
  const double t0 = now();
  r.iterations = boomeramg_pcg(A, b, r.x, tol, 500, &r.residual);
  r.solve = std::min(r.solve, now() - t0);
  r.setup = -1;  // not separable: hypre sets up and solves in one call
}

}  // namespace

int main(int argc, char** argv) {
  std::string state;
  int n_random = 0;
  double tol = 1e-10;
  int repeat = 3;
  for (int k = 1; k < argc; ++k) {
    if (!std::strcmp(argv[k], "--state") && k + 1 < argc) state = argv[++k];
    else if (!std::strcmp(argv[k], "--n") && k + 1 < argc) n_random = std::atoi(argv[++k]);
    else if (!std::strcmp(argv[k], "--tol") && k + 1 < argc) tol = std::atof(argv[++k]);
    else if (!std::strcmp(argv[k], "--repeat") && k + 1 < argc) repeat = std::atoi(argv[++k]);
    else {
      std::fprintf(stderr, "usage: bench_hypre --state STATE.h5 | --n N [--tol t] [--repeat k]\n");
      return 2;
    }
  }
  if (state.empty() == (n_random == 0)) {
    std::fprintf(stderr, "bench_hypre: give --state (a dense packing made by the tools) or --n N\n");
    return 2;
  }
  State s;
  if (n_random > 0) {
    s.cell.edges = random_periodic_packing(n_random, 1e-3, 1.5e-3, 0.6, 1, 400, s.particles.position, s.particles.radius);
    state = "random relaxed packing";
  } else {
    s = read_state(state);
  }
  FlowParams fp;
  fp.gradient = 1;
  fp.solver = "cholmod";
  const FlowResult ref = solve_flow(s.particles.position, s.particles.radius, s.cell.edges, fp);
  AmgMatrix A;
  Eigen::VectorXd b;
  pressure_system(ref.net, fp.pressure_gradient(), A, b);
  const std::vector<double> direct = solve_pressure(ref.net, fp.pressure_gradient(), "cholmod");
  Eigen::Map<const Eigen::VectorXd> xd(direct.data(), static_cast<Eigen::Index>(direct.size()));
  Run a, h;
  for (int k = 0; k < repeat; ++k) {
    ours(A, b, tol, a);
    boomer(A, b, tol, h);
  }
  const double scale = xd.cwiseAbs().maxCoeff();
  std::printf("## flow solver: our AMG against hypre BoomerAMG (%s, %zu spheres, %lld pores, %lld nonzeros, "
              "tolerance %g, best of %d, 1 core)\n",
              state.c_str(), s.particles.size(), static_cast<long long>(A.rows()), static_cast<long long>(A.nonZeros()),
              tol, repeat);
  for (const auto& [name, r] : {std::pair<const char*, const Run&>{"ours (smoothed aggregation)", a},
                                std::pair<const char*, const Run&>{"hypre BoomerAMG", h}}) {
    const double err = (r.x - xd).cwiseAbs().maxCoeff() / scale;
    char setup[32];
    if (r.setup < 0) std::snprintf(setup, sizeof setup, "in the solve");
    else std::snprintf(setup, sizeof setup, "%.4f s", r.setup);
    std::printf("  %-28s set-up %s, solve %.4f s, total %.4f s, %d iterations, residual %.2e, "
                "max |p - p_cholmod| / max |p_cholmod| = %.2e\n",
                name, setup, r.solve, std::max(r.setup, 0.0) + r.solve, r.iterations, r.residual, err);
  }
  return 0;
}
