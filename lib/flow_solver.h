// PFV flow solve in the periodic cell (flow layer, lib/MODEL.md §3): pressure field, fluid forces and
// permeability for a static packing under a macroscopic hydraulic gradient.
//
// Pressure = periodic part + grad_p . x. With `direction` = "downward" the flow goes toward -axis,
// so grad_p = +i * fluid_unit_weight * e_axis; "upward" reverses it. The total fluid force on the
// spheres is then -grad_p * V_cell (along the flow).
// Unknowns: the full pressure p_i of every real pore (at its real position); an image pore has
// p_j' = p_j + grad_p . (shift * L). Row i: sum_j (g_ij / l_ij)(p_i - p_j') = 0, image jumps on the
// right-hand side. The constant null space is removed by fixing p = 0 in pore 0 (the discarded row is
// implied by the others). Solvers:
//  - "amg" (default): conjugate gradient preconditioned by one V-cycle of smoothed-aggregation
//    algebraic multigrid (lib/amg.h; aggregates of strongly coupled pores, |a_ij| >= 0.08 sqrt(a_ii a_jj);
//    prolongation smoothed by one damped Jacobi step on the filtered operator; symmetric
//    Gauss-Seidel smoothing; sparse LDL^T on the coarsest level), stopped at relative residual
//    cg_tolerance (36-49 iterations from 5,000 to 50,000 spheres; cost close to linear).
//  - "boomeramg": conjugate gradient preconditioned by hypre's BoomerAMG (lib/pressure_hypre.h), to the
//    same relative residual: 9-10 iterations, 1.3-1.5x faster than "amg" from 5,000 to 50,000 spheres
//    on one core (build/bench/bench_hypre); needs MPI (a singleton, initialised on first use).
//  - "cholmod": direct sparse Cholesky (cholmod_analyze picks AMD/METIS). Exact to round-off, but the
//    fill-in of this 3-D graph makes it superlinear (2.8 GFlop at 5,000 spheres, ~100x that at 50,000;
//    the Debian reference BLAS makes supernodal factorisation slow).
//  - "cg": Eigen CG with a diagonal preconditioner (slow: conductances span ~6 decades).
//
// Force on sphere k from each throat (facet) it belongs to, with dp = p_i - p_j' and n the unit
// normal from pore i into pore j:  dp * (solid_area_k + drag_area_k) * n (drag_area_k = drag_share_k
// x fluid area), i.e. pressure part -p_i * A_k * n_into_i - p_j' * A_k * n_into_j plus the throat
// drag dp * A_f * n shared by solid surface. Summed over images onto the real sphere; hidden spheres get zero; no torque.
//
// Permeability: superficial velocity u = (1/V) sum_throats q_ij (c_j' - c_i) (equal, for a conserved
// flux, to the total flux through a cross-section divided by its area), k = -mu u . grad_p / |grad_p|^2.
#pragma once
#include <string>
#include <vector>

#include "amg.h"
#include "pore_network.h"
#include "vec3.h"

namespace suff {

class ConfigSchema;

struct FlowParams {                        // section "flow"
  double gradient = 0;                     // hydraulic gradient i (-)
  std::string axis = "z";                  // x | y | z
  std::string direction = "downward";      // downward: flow toward -axis; upward: toward +axis
  double fluid_unit_weight = 9810;         // rho_w g (Pa/m)
  double viscosity = 1e-3;                 // Pa s
  double permeability_factor = 1;          // kappa (-)
  double image_margin = 1.0;               // x largest diameter (grown automatically if too small)
  double degeneracy_jitter = 1e-9;         // x largest radius: centres moved if a lattice cannot be triangulated
  double min_throat_length = 1e-3;         // x mean radius of the facet's spheres
  double min_fluid_area_fraction = 0.01;   // x facet triangle area
  std::string conductance_model = "constriction";  // constriction (session 15) | hydraulic_radius (the paper's) | orifice
  double orifice_weight = 0;               // beta of the orifice resistance in series (0 = the paper's model)
  double constriction_scale = 0.495;       // conductance_model = constriction: C
  double constriction_weight = 0.6;        // ... w_c, share of the constriction radius
  double pore_weight = 0.15;               // ... w_p, share of the larger pore's inscribed radius
  double min_radius_fraction = 0.01;       // ... floor on r_c and r_p, x mean facet radius
  std::string solver = "amg";              // amg | boomeramg | cholmod | cg (see below)
  double cg_tolerance = 1e-10;             // relative residual for solver = amg | cg (make fidelity: solver)
  AmgOptions amg;  // flow.amg_strength, amg_strength_decay, amg_coarse_size, amg_prune, max_iterations
  bool constrictions = false;              // also keep every throat's ThroatDetail: areas, R_h,
                                           // constriction radius (export_network turns it on)
  bool viscous_force = true;               // the viscous throat drag of eq. 6 (false: pressure on the solid area only)
  void declare(ConfigSchema& schema);

  Vec3 pressure_gradient() const;          // Pa/m
  NetworkOptions network_options() const;
};

struct SolverStats {
  int iterations = 0;   // CG iterations (0 for cholmod)
  int levels = 0;       // AMG levels (amg only)
  double residual = 0;  // final relative residual (iterative solvers)
};

// Wall-clock seconds per phase. factorise = CHOLMOD analyze + factorize, or the AMG hierarchy set-up;
// solve = CHOLMOD triangular solves, or the (P)CG iterations.
struct FlowTimings {
  double triangulate = 0, geometry = 0, assemble = 0, factorise = 0, solve = 0, forces = 0;
  double total() const { return triangulate + geometry + assemble + factorise + solve + forces; }
};

struct FlowResult {
  std::vector<Vec3> fluid_force;   // N, per sphere
  Vec3 total_force{0, 0, 0};       // N
  Vec3 pressure_gradient{0, 0, 0}; // Pa/m
  Vec3 mean_velocity{0, 0, 0};     // superficial velocity (m/s)
  double permeability = 0;         // m^2 (0 if the gradient is zero)
  double max_flux_residual = 0;    // max_i |sum_j q_ij| / (sum_j |q_ij|) over pores, dimensionless
  double conductance_min = 0, conductance_max = 0;  // m^4 / (Pa s)
  int hidden_spheres = 0;
  SolverStats solver;
  PoreNetwork net;                 // pores carry the solved full pressure
  FlowTimings timings;             // s
};

// Full solve: triangulation, geometry, pressure, forces, permeability.
FlowResult solve_flow(const std::vector<Vec3>& position, const std::vector<double>& radius, const Vec3& cell_edges,
                      const FlowParams& params);

// Building blocks (also used by the tests).
// Solve the pressure (full pressures of the real pores) for a given network and gradient.
std::vector<double> solve_pressure(const PoreNetwork& net, const Vec3& grad_p, const std::string& solver,
                                   double cg_tolerance = 1e-12, FlowTimings* timings = nullptr,
                                   SolverStats* stats = nullptr, const AmgOptions& amg = AmgOptions());
// The system solve_pressure solves (pore 0 pinned at p = 0): the symmetric positive definite matrix
// and the right-hand side, for comparisons with other solvers (tests/bench/bench_hypre.cpp).
void pressure_system(const PoreNetwork& net, const Vec3& grad_p, AmgMatrix& A, Eigen::VectorXd& b);
// Fluid force on every sphere from a pore pressure vector (any vector: the tests shift it).
// viscous = false leaves out the viscous throat drag (the fluid-area term of eq. 6): an ablation.
std::vector<Vec3> fluid_forces(const PoreNetwork& net, const std::vector<double>& pressure, const Vec3& grad_p,
                               bool viscous = true);
// Net flux out of every pore (m^3/s) and the sum of |q| through its throats (for a relative measure).
void flux_balance(const PoreNetwork& net, const std::vector<double>& pressure, const Vec3& grad_p,
                  std::vector<double>& net_outflow, std::vector<double>& abs_flux);
// Superficial velocity (m/s) from throat fluxes: (1/V) sum q_ij (c_j' - c_i).
Vec3 superficial_velocity(const PoreNetwork& net, const std::vector<double>& pressure, const Vec3& grad_p);

}  // namespace suff
