#include "flow_solver.h"

#include "pressure_hypre.h"
#include "solver_plugin.h"

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/OrderingMethods>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "amg.h"
#include "config.h"
#include "errors.h"

namespace suff {
namespace {

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Pressure jump of pore[1]'s image: grad_p . (shift * L).
inline double jump(const Throat& th, const Vec3& grad_p, const Vec3& L) {
  return grad_p[0] * th.shift[0] * L[0] + grad_p[1] * th.shift[1] * L[1] + grad_p[2] * th.shift[2] * L[2];
}

// The pressure system of a network (pore 0 fixed, p = 0): the lower triangle and diagonal of the
// symmetric matrix as triplets (rows ti, columns tj, values tx) and the right-hand side.
struct PressureSystem {
  int n = 0;
  std::vector<int> ti, tj;
  std::vector<double> tx, rhs;
};

PressureSystem assemble(const PoreNetwork& net, const Vec3& grad_p) {
  PressureSystem sys;
  const int n = sys.n = static_cast<int>(net.pores.size());
  const Vec3 L = net.edges;
  // Assembly: diagonal accumulated, off-diagonal (lower) as triplets; pore 0 fixed (p = 0).
  std::vector<double> diag(n, 0.0);
  std::vector<double>& rhs = sys.rhs;
  rhs.assign(n, 0.0);
  std::vector<int>& ti = sys.ti;
  std::vector<int>& tj = sys.tj;
  std::vector<double>& tx = sys.tx;
  const size_t nth = net.throats.size();
  ti.reserve(nth + n);
  tj.reserve(nth + n);
  tx.reserve(nth + n);
  for (const Throat& th : net.throats) {
    const double c = th.transmissibility;
    const int a = th.pore[0], b = th.pore[1];
    const double J = jump(th, grad_p, L);
    rhs[a] += c * J;
    rhs[b] -= c * J;
    if (a == b) continue;
    diag[a] += c;
    diag[b] += c;
    if (a == 0 || b == 0) continue;
    ti.push_back(std::max(a, b));
    tj.push_back(std::min(a, b));
    tx.push_back(-c);
  }
  for (int i = 0; i < n; ++i)
    if (!(diag[i] > 0)) throw RuntimeFailure("solve_pressure: pore " + std::to_string(i) + " has no conductance");
  diag[0] = 1.0;
  rhs[0] = 0.0;
  for (int i = 0; i < n; ++i) {
    ti.push_back(i);
    tj.push_back(i);
    tx.push_back(diag[i]);
  }
  return sys;
}

// Both triangles of the system as Eigen triplets.
std::vector<Eigen::Triplet<double>> symmetric_triplets(const PressureSystem& sys) {
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(sys.tx.size() * 2);
  for (size_t k = 0; k < sys.tx.size(); ++k) {
    trip.emplace_back(sys.ti[k], sys.tj[k], sys.tx[k]);
    if (sys.ti[k] != sys.tj[k]) trip.emplace_back(sys.tj[k], sys.ti[k], sys.tx[k]);
  }
  return trip;
}

// Each solver fills p and sets t1 (end of the matrix set-up) and t2 (end of the factorisation or
// preconditioner set-up), for the phase timings.
void solve_cholmod(const PressureSystem& sys, std::vector<double>& p, double& t1, double& t2) {
  const double t0 = now_seconds();
  double setup = 0, factor = 0;
  cholmod_solve_lower(sys.n, sys.ti, sys.tj, sys.tx, sys.rhs, p, setup, factor);  // lib/solver_plugin.h
  t1 = t0 + setup;
  t2 = t1 + factor;
}

// The whole symmetric matrix of the system, for the multigrid solvers.
AmgMatrix system_matrix(const PressureSystem& sys) {
  const std::vector<Eigen::Triplet<double>> trip = symmetric_triplets(sys);
  AmgMatrix A(sys.n, sys.n);
  A.setFromTriplets(trip.begin(), trip.end());
  return A;
}

constexpr int kSerialSolveBelow = 100000;  // unknowns (pores) below which the AMG-CG solve runs on one thread

// Eigen's products on one thread while it lives (when on), as they were after it.
struct SerialEigen {
  explicit SerialEigen(bool on) : saved(Eigen::nbThreads()), on(on) {
    if (on) Eigen::setNbThreads(1);
  }
  ~SerialEigen() {
    if (on) Eigen::setNbThreads(saved);
  }
  SerialEigen(const SerialEigen&) = delete;
  SerialEigen& operator=(const SerialEigen&) = delete;
  const int saved;
  const bool on;
};

void solve_amg(PressureSystem& sys, double cg_tolerance, const AmgOptions& o, std::vector<double>& p, double& t1,
               double& t2, SolverStats* stats) {
  const int n = sys.n;
  AmgMatrix A = system_matrix(sys);
  // the triplets are in A now: freed before the hierarchy is built (the stage's peak of memory)
  std::vector<int>().swap(sys.ti);
  std::vector<int>().swap(sys.tj);
  std::vector<double>().swap(sys.tx);
  t1 = now_seconds();
  Amg amg;
  amg.build(std::move(A), o);  // the hierarchy keeps the one copy of the matrix (amg.fine())
  t2 = now_seconds();
  const Eigen::Map<const Eigen::VectorXd> b(sys.rhs.data(), n);  // no copy of the right-hand side
  Eigen::VectorXd x;
  double res = 0;
  // Eigen shares a large row-major product's rows among the OpenMP threads (each row summed as on
  // one thread: bitwise the same). Below kSerialSolveBelow unknowns the products of this solve are
  // short and many (two or three per iteration), the vectors cross between the cores at each, and
  // the serial Gauss-Seidel smoother dominates anyway: the solve runs on one thread there. A flow
  // job at 5,000 spheres (29,455 pores, two threads, the pipelines' environment): 150.8-152.3 ms
  // against 157.8-158.9 (perf stat -r 10, alternating); at 50,000 spheres (about 300,000 pores) the
  // threads still gain 4 % of the solve (0.449-0.453 s against 0.470, build/bench/bench_flow).
  const SerialEigen serial(n < kSerialSolveBelow);
  int it = amg_pcg(amg.fine(), amg, b, x, cg_tolerance, static_cast<int>(o.max_iterations), &res);
  if (stats) {
    stats->iterations = it;
    stats->levels = amg.levels();
    stats->residual = res;
  }
  std::copy(x.data(), x.data() + n, p.begin());
}

void solve_boomeramg(const PressureSystem& sys, double cg_tolerance, int max_iterations, std::vector<double>& p,
                     double& t1, double& t2, SolverStats* stats) {
  const int n = sys.n;
  const AmgMatrix A = system_matrix(sys);
  t1 = t2 = now_seconds();  // hypre's set-up and solve are one call here: both count as the solve
  Eigen::Map<const Eigen::VectorXd> bm(sys.rhs.data(), n);
  Eigen::VectorXd b = bm, x;
  double res = 0;
  const int it = boomeramg_pcg(A, b, x, cg_tolerance, max_iterations, &res);
  if (stats) {
    stats->iterations = it;
    stats->residual = res;
  }
  std::copy(x.data(), x.data() + n, p.begin());
}

void solve_jacobi_cg(const PressureSystem& sys, double cg_tolerance, std::vector<double>& p, double& t1,
                     double& t2, SolverStats* stats) {
  const int n = sys.n;
  Eigen::SparseMatrix<double> A(n, n);
  std::vector<Eigen::Triplet<double>> trip = symmetric_triplets(sys);
  A.setFromTriplets(trip.begin(), trip.end());
  Eigen::Map<const Eigen::VectorXd> b(sys.rhs.data(), n);
  Eigen::VectorXd x;
  int iters = 0;
  double err = 0;
  bool conv = false;
  {
    Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper> cg;
    cg.setTolerance(cg_tolerance);
    cg.setMaxIterations(std::max(1000, 10 * n));
    t1 = now_seconds();
    cg.compute(A);
    t2 = now_seconds();
    x = cg.solve(b);
    iters = static_cast<int>(cg.iterations());
    err = cg.error();
    conv = cg.info() == Eigen::Success;
  }
  if (stats) {
    stats->iterations = iters;
    stats->residual = err;
  }
  if (!conv)
    throw RuntimeFailure("solve_pressure: conjugate gradient did not converge (residual " + std::to_string(err) + ")");
  std::copy(x.data(), x.data() + n, p.begin());
}
}  // namespace

void FlowParams::declare(ConfigSchema& s) {
  const double inf = std::numeric_limits<double>::infinity();
  s.add("flow", "gradient", &gradient, "-", "hydraulic gradient i; |grad p| = i * fluid_unit_weight", 0, inf);
  s.add("flow", "axis", &axis, "flow axis", {"x", "y", "z"});
  s.add("flow", "direction", &direction,
        "downward: flow toward -axis (pressure grows with the axis coordinate); upward: toward +axis",
        {"downward", "upward"});
  s.add("flow", "fluid_unit_weight", &fluid_unit_weight, "Pa/m", "rho_w g of the pore fluid", 1e-12, inf);
  s.add("flow", "viscosity", &viscosity, "Pa s", "dynamic viscosity of the pore fluid", 1e-12, inf);
  s.add("flow", "permeability_factor", &permeability_factor, "-", "kappa, global factor on every conductance",
        1e-12, inf);
  s.add("flow", "image_margin", &image_margin, "max diameters",
        "initial margin of periodic images around the cell (grown automatically until the triangulation "
        "is verified correct)",
        0.05, 100);
  s.add("flow", "degeneracy_jitter", &degeneracy_jitter, "max radii",
        "when the centres as they are give no correct periodic triangulation (a lattice: co-spherical centres), "
        "triangulate once more from centres moved by at most this x the largest radius, each in a fixed direction "
        "(recorded as flow_triangulation_moved = 1); 0 = refuse such inputs",
        0.0, 1e-3);
  s.add("flow", "min_throat_length", &min_throat_length, "mean facet radii",
        "floor on the throat length l_ij (degenerate, co-spherical tetrahedra share their power centre)", 1e-12, 1);
  s.add("flow", "min_fluid_area_fraction", &min_fluid_area_fraction, "-",
        "floor on the throat fluid area as a fraction of the facet area (overlapping spheres)", 1e-9, 0.5);
  s.add("flow", "orifice_weight", &orifice_weight, "-",
        "conductance model: beta, the weight of a Sampson orifice of the throat's fluid area (radius a = "
        "sqrt(A_f / pi), conductance a^3 / (3 mu)) in series with the hydraulic-radius (Poiseuille) conductance: "
        "g = g_hr / (1 + beta 3 pi R_h^2 / (2 l a)); 0 = the paper's hydraulic-radius model alone (lib/MODEL.md 3.5)",
        0.0, 100.0);
  s.add("flow", "conductance_model", &conductance_model,
        "throat conductance (lib/MODEL.md 3.5): constriction (the default since session 15) or the paper's; "
        "hydraulic_radius = the paper's g = A_f R_h^2 / (2 mu) (with the "
        "orifice when orifice_weight > 0, as before this key existed); orifice = the same with the Sampson orifice of "
        "weight orifice_weight (> 0 required); constriction = g = C A_f R_h^(2 w_h) r_c^(2 w_c) r_p^(2 w_p) / (2 mu), "
        "w_h = 1 - w_c - w_p, r_c the throat's constriction radius, r_p the larger inscribed radius of its two pores "
        "(session 15: SC, BCC, FCC lattices at phi 0.34 to touching and random arrays at 0.30-0.64 within 10 % of "
        "exact Stokes values)",
        {"hydraulic_radius", "orifice", "constriction"});
  s.add("flow", "constriction_scale", &constriction_scale, "-",
        "conductance_model = constriction: C, the factor on A_f R^2 / (2 mu) (fitted, session 15: 0.495)", 1e-3, 10.0);
  s.add("flow", "constriction_weight", &constriction_weight, "-",
        "conductance_model = constriction: w_c, the constriction radius's share of the effective radius's exponent "
        "(fitted: 0.6; w_c + pore_weight <= 1)",
        0.0, 1.0);
  s.add("flow", "pore_weight", &pore_weight, "-",
        "conductance_model = constriction: w_p, the share of the larger pore inscribed radius (fitted: 0.15; "
        "constriction_weight + w_p <= 1)",
        0.0, 1.0);
  s.add("flow", "min_radius_fraction", &min_radius_fraction, "mean facet radii",
        "conductance_model = constriction: floor on the constriction and pore radii (a closed throat, r_c = 0, "
        "keeps a small conductance so that no pore is cut off)",
        1e-9, 0.5);
  s.add("flow", "solver", &solver,
        "linear solver: amg (CG + our smoothed-aggregation multigrid, near-linear), boomeramg (CG + hypre's "
        "BoomerAMG; needs MPI, initialised on first use), cholmod (direct sparse Cholesky, superlinear), cg (CG + "
        "diagonal preconditioner, slow)",
        {"amg", "boomeramg", "cholmod", "cg"});
  s.add("flow", "cg_tolerance", &cg_tolerance, "-", "relative residual at which solver = amg | boomeramg | cg stops", 1e-16,
        1e-3);
  s.add("flow", "max_iterations", &amg.max_iterations, "",
        "CG iterations at most for solver = amg | boomeramg; a solve that has not reached cg_tolerance by then fails (exit 1)", 1, 100000);
  s.add("flow", "amg_strength", &amg.strength, "-",
        "solver = amg: pores i, j are strongly coupled when |a_ij| >= this x sqrt(a_ii a_jj) (aggregation and the "
        "filtered smoother)",
        1e-6, 0.9);
  s.add("flow", "amg_strength_decay", &amg.strength_decay, "-",
        "solver = amg: the strength threshold of each coarser level is the finer level's times this (1: the same "
        "threshold on every level, which stalls the coarsening of large loose packings above about 0.1)",
        0.01, 1.0);
  s.add("flow", "amg_coarse_size", &amg.coarse_size, "",
        "solver = amg: levels are added until at most this many unknowns remain, solved directly", 1, 1000000);
  s.add("flow", "amg_prune", &amg.prune, "-",
        "solver = amg: smoothed prolongation entries below this are dropped (an aggregate never loses its whole "
        "column)",
        0.0, 0.5);
  s.add("flow", "constrictions", &constrictions,
        "also keep every throat's triangle and fluid area, hydraulic radius and constriction radius (memory: 48 "
        "bytes per throat)");
  s.add("flow", "viscous_force", &viscous_force,
        "include the viscous throat drag in the fluid forces (eq. 6); false = pressure on the solid area only "
        "(an ablation: the forces then no longer sum to -grad p V)");
}

Vec3 FlowParams::pressure_gradient() const {
  int a = axis == "x" ? 0 : axis == "y" ? 1 : axis == "z" ? 2 : -1;
  if (a < 0) throw ConfigError("flow.axis must be x, y or z, got '" + axis + "'");
  double sign = direction == "downward" ? 1.0 : direction == "upward" ? -1.0 : 0.0;
  if (sign == 0) throw ConfigError("flow.direction must be downward or upward, got '" + direction + "'");
  Vec3 g = Vec3::Zero();
  g[a] = sign * gradient * fluid_unit_weight;
  return g;
}

NetworkOptions FlowParams::network_options() const {
  NetworkOptions o;
  o.image_margin = image_margin;
  o.degeneracy_jitter = degeneracy_jitter;
  o.min_throat_length = min_throat_length;
  o.min_fluid_area_fraction = min_fluid_area_fraction;
  o.orifice_weight = orifice_weight;
  using Model = NetworkOptions::Conductance;
  if (conductance_model == "hydraulic_radius") o.conductance_model = Model::hydraulic_radius;
  else if (conductance_model == "orifice") {
    if (!(orifice_weight > 0))
      throw ConfigError("flow.conductance_model = orifice needs flow.orifice_weight > 0 (e.g. 0.3)");
    o.conductance_model = Model::orifice;
  } else if (conductance_model == "constriction") {
    if (orifice_weight > 0)
      throw ConfigError("flow.orifice_weight applies to conductance_model = hydraulic_radius | orifice, not constriction");
    if (constriction_weight + pore_weight > 1)
      throw ConfigError("flow.constriction_weight + flow.pore_weight must be at most 1, got " +
                        std::to_string(constriction_weight + pore_weight));
    o.conductance_model = Model::constriction;
  } else
    throw ConfigError("flow.conductance_model must be hydraulic_radius, orifice or constriction, got '" +
                      conductance_model + "'");
  o.constriction_scale = constriction_scale;
  o.constriction_weight = constriction_weight;
  o.pore_weight = pore_weight;
  o.min_radius_fraction = min_radius_fraction;
  o.details = constrictions;
  return o;
}

void pressure_system(const PoreNetwork& net, const Vec3& grad_p, AmgMatrix& A, Eigen::VectorXd& b) {
  const PressureSystem sys = assemble(net, grad_p);
  A = system_matrix(sys);
  b = Eigen::Map<const Eigen::VectorXd>(sys.rhs.data(), sys.n);
}

std::vector<double> solve_pressure(const PoreNetwork& net, const Vec3& grad_p, const std::string& solver,
                                   double cg_tolerance, FlowTimings* timings, SolverStats* stats,
                                   const AmgOptions& amg) {
  const int n = static_cast<int>(net.pores.size());
  std::vector<double> p(n, 0.0);
  if (n == 0) return p;
  double t0 = now_seconds();
  PressureSystem sys = assemble(net, grad_p);
  double t1 = now_seconds();
  double t2 = t1;
  if (solver == "cholmod") solve_cholmod(sys, p, t1, t2);
  else if (solver == "amg") solve_amg(sys, cg_tolerance, amg, p, t1, t2, stats);
  else if (solver == "cg") solve_jacobi_cg(sys, cg_tolerance, p, t1, t2, stats);
  else if (solver == "boomeramg") solve_boomeramg(sys, cg_tolerance, static_cast<int>(amg.max_iterations), p, t1, t2, stats);
  else throw ConfigError("flow.solver must be amg, boomeramg, cholmod or cg, got '" + solver + "'");
  double t3 = now_seconds();
  if (timings) {
    timings->assemble += t1 - t0;
    timings->factorise += t2 - t1;
    timings->solve += t3 - t2;
  }
  return p;
}

std::vector<Vec3> fluid_forces(const PoreNetwork& net, const std::vector<double>& p, const Vec3& grad_p,
                               bool viscous) {
  std::vector<Vec3> F(net.spheres, Vec3::Zero());
  const Vec3 L = net.edges;
  const double v = viscous ? 1.0 : 0.0;
  for (const Throat& th : net.throats) {
    const double dp = p[th.pore[0]] - (p[th.pore[1]] + jump(th, grad_p, L));
    for (int k = 0; k < 3; ++k)
      F[th.sphere[k]] += (dp * (th.solid_area[k] + v * th.drag_area[k])) * th.normal;
  }
  return F;
}

void flux_balance(const PoreNetwork& net, const std::vector<double>& p, const Vec3& grad_p,
                  std::vector<double>& out, std::vector<double>& absq) {
  out.assign(net.pores.size(), 0.0);
  absq.assign(net.pores.size(), 0.0);
  const Vec3 L = net.edges;
  for (const Throat& th : net.throats) {
    const double q = th.transmissibility * (p[th.pore[0]] - (p[th.pore[1]] + jump(th, grad_p, L)));
    out[th.pore[0]] += q;
    out[th.pore[1]] -= q;
    absq[th.pore[0]] += std::abs(q);
    absq[th.pore[1]] += std::abs(q);
  }
}

Vec3 superficial_velocity(const PoreNetwork& net, const std::vector<double>& p, const Vec3& grad_p) {
  const Vec3 L = net.edges;
  Vec3 s = Vec3::Zero();
  for (const Throat& th : net.throats) {
    const double q = th.transmissibility * (p[th.pore[0]] - (p[th.pore[1]] + jump(th, grad_p, L)));
    const Vec3 cj = net.pores[th.pore[1]].centre + th.shift.cast<double>().cwiseProduct(L);
    s += q * (cj - net.pores[th.pore[0]].centre);
  }
  return s / L.prod();
}

FlowResult solve_flow(const std::vector<Vec3>& position, const std::vector<double>& radius, const Vec3& cell_edges,
                      const FlowParams& params) {
  FlowResult r;
  r.pressure_gradient = params.pressure_gradient();
  r.net = build_pore_network(position, radius, cell_edges, params.network_options(), params.permeability_factor,
                             params.viscosity);
  r.timings.triangulate = r.net.triangulate_seconds;
  r.timings.geometry = r.net.geometry_seconds;
  r.hidden_spheres = r.net.hidden_spheres;
  std::vector<double> p = solve_pressure(r.net, r.pressure_gradient, params.solver, params.cg_tolerance, &r.timings,
                                         &r.solver, params.amg);
  double t0 = now_seconds();
  for (size_t i = 0; i < p.size(); ++i) r.net.pores[i].pressure = p[i];
  r.fluid_force = fluid_forces(r.net, p, r.pressure_gradient, params.viscous_force);
  r.total_force = Vec3::Zero();
  for (const Vec3& f : r.fluid_force) r.total_force += f;
  r.timings.forces = now_seconds() - t0;

  r.conductance_min = r.net.conductance_min;
  r.conductance_max = r.net.conductance_max;
  std::vector<double> out, absq;
  flux_balance(r.net, p, r.pressure_gradient, out, absq);
  r.max_flux_residual = 0;
  for (size_t i = 0; i < out.size(); ++i)
    if (absq[i] > 0) r.max_flux_residual = std::max(r.max_flux_residual, std::abs(out[i]) / absq[i]);
  r.mean_velocity = superficial_velocity(r.net, p, r.pressure_gradient);
  double g2 = r.pressure_gradient.squaredNorm();
  r.permeability = g2 > 0 ? -params.viscosity * r.mean_velocity.dot(r.pressure_gradient) / g2 : 0.0;
  return r;
}

}  // namespace suff
