// PFV flow solver: the exact checks of lib/MODEL.md §3.9 and robustness cases.
#include <gtest/gtest.h>

#include <omp.h>

#include <array>
#include <cmath>
#include <cstring>
#include <random>
#include <Eigen/Dense>

#include "config.h"
#include "errors.h"
#include "flow_solver.h"
#include "triangulation.h"

using namespace suff;

namespace {

struct Packing {
  std::vector<Vec3> x;
  std::vector<double> r;
  Vec3 L;
};

Packing dense(int n, unsigned seed, double phi = 0.55) {
  Packing p;
  p.L = random_periodic_packing(n, 0.5e-3, 1.0e-3, phi, seed, 300, p.x, p.r);
  return p;
}

FlowParams params(double i = 1.0, const std::string& axis = "z") {
  FlowParams fp;
  fp.gradient = i;
  fp.axis = axis;
  // The exact checks need the iterative solves converged to round-off; the default tolerance (1e-10,
  // chosen by make fidelity on the error of the forces) is looser.
  fp.cg_tolerance = 1e-12;
  return fp;
}

double max_norm(const std::vector<Vec3>& f) {
  double m = 0;
  for (const Vec3& v : f) m = std::max(m, v.norm());
  return m;
}

double max_diff(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double m = 0;
  for (size_t i = 0; i < a.size(); ++i) m = std::max(m, (a[i] - b[i]).norm());
  return m;
}

void expect_total_force(const FlowResult& r, const Vec3& L, double tol = 1e-9) {
  Vec3 expected = -r.pressure_gradient * L.prod();
  Vec3 sum = Vec3::Zero();
  for (const Vec3& f : r.fluid_force) sum += f;
  EXPECT_LE((sum - expected).norm(), tol * expected.norm()) << "sum " << sum.transpose() << " expected "
                                                            << expected.transpose();
}

}  // namespace

TEST(Flow, TotalForceEqualsMinusGradientTimesVolume) {
  Packing p = dense(800, 1);
  FlowResult r = solve_flow(p.x, p.r, p.L, params(1.0));
  ASSERT_EQ(r.fluid_force.size(), p.x.size());
  expect_total_force(r, p.L);
  // Downward flow: the net force points to -z.
  EXPECT_LT(r.total_force[2], 0);
}

TEST(Flow, TotalForceOrthorhombicCellOtherAxes) {
  Packing p = dense(700, 2);
  // Stretch into a non-cubic cell (spheres then overlap or separate a little, which is fine here).
  Vec3 s(1.0, 1.25, 0.85);
  for (Vec3& x : p.x) x = x.cwiseProduct(s);
  p.L = p.L.cwiseProduct(s);
  for (const std::string axis : {"x", "y"}) {
    FlowParams fp = params(0.7, axis);
    fp.direction = "upward";
    FlowResult r = solve_flow(p.x, p.r, p.L, fp);
    expect_total_force(r, p.L);
    int a = axis == "x" ? 0 : 1;
    EXPECT_GT(r.total_force[a], 0);  // upward flow pushes toward +axis
    EXPECT_GT(r.permeability, 0);
  }
}

TEST(Flow, UniformPressureShiftChangesNoForce) {
  Packing p = dense(600, 3);
  FlowParams fp = params(2.0);
  FlowResult r = solve_flow(p.x, p.r, p.L, fp);
  std::vector<double> pr(r.net.pores.size()), shifted(r.net.pores.size());
  for (size_t i = 0; i < pr.size(); ++i) {
    pr[i] = r.net.pores[i].pressure;
    shifted[i] = pr[i] + 12345.678;
  }
  std::vector<Vec3> f0 = fluid_forces(r.net, pr, r.pressure_gradient);
  std::vector<Vec3> f1 = fluid_forces(r.net, shifted, r.pressure_gradient);
  EXPECT_LE(max_diff(f0, r.fluid_force), 0.0);
  EXPECT_LE(max_diff(f0, f1), 1e-8 * max_norm(f0));
}

TEST(Flow, TranslationChangesNoForce) {
  Packing p = dense(600, 4);
  FlowParams fp = params(1.0);
  FlowResult r0 = solve_flow(p.x, p.r, p.L, fp);
  Vec3 t(0.37 * p.L[0], -0.61 * p.L[1], 0.73 * p.L[2]);
  std::vector<Vec3> moved(p.x.size());
  for (size_t i = 0; i < p.x.size(); ++i) {
    Vec3 y = p.x[i] + t;
    for (int d = 0; d < 3; ++d) y[d] -= std::floor(y[d] / p.L[d]) * p.L[d];
    moved[i] = y;
  }
  FlowResult r1 = solve_flow(moved, p.r, p.L, fp);
  EXPECT_EQ(r0.net.pores.size(), r1.net.pores.size());
  EXPECT_EQ(r0.net.throats.size(), r1.net.throats.size());
  EXPECT_LE(max_diff(r0.fluid_force, r1.fluid_force), 1e-7 * max_norm(r0.fluid_force));
  EXPECT_NEAR(r0.permeability, r1.permeability, 1e-9 * r0.permeability);
}

TEST(Flow, ReversingTheGradientReversesEveryForce) {
  Packing p = dense(500, 5);
  FlowParams down = params(1.5), up = params(1.5);
  up.direction = "upward";
  FlowResult a = solve_flow(p.x, p.r, p.L, down), b = solve_flow(p.x, p.r, p.L, up);
  std::vector<Vec3> neg(b.fluid_force.size());
  for (size_t i = 0; i < neg.size(); ++i) neg[i] = -b.fluid_force[i];
  EXPECT_LE(max_diff(a.fluid_force, neg), 1e-9 * max_norm(a.fluid_force));
  EXPECT_GT(max_norm(a.fluid_force), 0);
}

TEST(Flow, FluxConservedInEveryPore) {
  Packing p = dense(1000, 6);
  // Direct solver: conservation to round-off; default iterative solver: to its stopping tolerance.
  for (const std::string solver : {"cholmod", "amg"}) {
    FlowParams fp = params(1.0);
    fp.solver = solver;
    const double tol = solver == "cholmod" ? 1e-10 : 1e-7;
    FlowResult r = solve_flow(p.x, p.r, p.L, fp);
    std::vector<double> pr(r.net.pores.size());
    for (size_t i = 0; i < pr.size(); ++i) pr[i] = r.net.pores[i].pressure;
    std::vector<double> out, absq;
    flux_balance(r.net, pr, r.pressure_gradient, out, absq);
    double qscale = 0;
    for (double q : absq) qscale = std::max(qscale, q);
    ASSERT_GT(qscale, 0);
    int bad = 0;
    for (size_t i = 0; i < out.size(); ++i)
      if (std::abs(out[i]) > tol * qscale) ++bad;
    EXPECT_EQ(bad, 0) << solver;
    // A pressure that is not the solution must violate conservation (the check can fail).
    pr[pr.size() / 2] += 1.0;
    flux_balance(r.net, pr, r.pressure_gradient, out, absq);
    EXPECT_GT(std::abs(out[pr.size() / 2]), 1e-6 * qscale);
  }
}

TEST(Flow, IterativeSolversAgreeWithCholmod) {
  Packing p = dense(500, 7);
  FlowParams fp = params(1.0);
  fp.solver = "cholmod";
  FlowResult a = solve_flow(p.x, p.r, p.L, fp);
  for (const std::string s : {"amg", "cg"}) {
    fp.solver = s;
    FlowResult b = solve_flow(p.x, p.r, p.L, fp);
    EXPECT_LE(max_diff(a.fluid_force, b.fluid_force), 1e-6 * max_norm(a.fluid_force)) << s;
    EXPECT_NEAR(a.permeability, b.permeability, 1e-6 * a.permeability) << s;
    EXPECT_GT(b.solver.iterations, 0) << s;
    EXPECT_LE(b.solver.residual, 1e-12) << s;
  }
  fp.solver = "lu";
  EXPECT_ANY_THROW(solve_flow(p.x, p.r, p.L, fp));
}

TEST(Flow, BoomerAmgAgreesWithCholmod) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "MPI (hypre's) is not run under AddressSanitizer: its allocations outlive the process";
#else
  Packing p = dense(500, 7);
  FlowParams fp = params(1.0);
  fp.solver = "cholmod";
  FlowResult a = solve_flow(p.x, p.r, p.L, fp);
  fp.solver = "boomeramg";
  FlowResult b = solve_flow(p.x, p.r, p.L, fp);
  EXPECT_LE(max_diff(a.fluid_force, b.fluid_force), 1e-6 * max_norm(a.fluid_force));
  EXPECT_NEAR(a.permeability, b.permeability, 1e-6 * a.permeability);
  EXPECT_GT(b.solver.iterations, 0);
  EXPECT_LE(b.solver.residual, 1e-10);
  // a second solve in the same process (MPI and hypre are initialised once)
  FlowResult c = solve_flow(p.x, p.r, p.L, fp);
  EXPECT_EQ(max_diff(b.fluid_force, c.fluid_force), 0);
#endif
}

TEST(Flow, PermeabilityIndependentOfViscosityAndGradientForcesOfViscosityAndKappa) {
  Packing p = dense(500, 8);
  FlowParams fp = params(1.0);
  FlowResult a = solve_flow(p.x, p.r, p.L, fp);
  FlowParams fq = fp;
  fq.viscosity = 7.3e-3;
  fq.permeability_factor = 2.5;
  FlowResult b = solve_flow(p.x, p.r, p.L, fq);
  EXPECT_LE(max_diff(a.fluid_force, b.fluid_force), 1e-9 * max_norm(a.fluid_force));
  EXPECT_NEAR(b.permeability, 2.5 * a.permeability, 1e-9 * a.permeability);  // k proportional to kappa
  FlowParams fm = fp;
  fm.viscosity = 0.02;
  EXPECT_NEAR(solve_flow(p.x, p.r, p.L, fm).permeability, a.permeability, 1e-9 * a.permeability);
  FlowParams fg = fp;
  fg.gradient = 4.0;
  FlowResult g = solve_flow(p.x, p.r, p.L, fg);
  EXPECT_NEAR(g.permeability, a.permeability, 1e-9 * a.permeability);
  std::vector<Vec3> scaled(a.fluid_force.size());
  for (size_t i = 0; i < scaled.size(); ++i) scaled[i] = 4.0 * a.fluid_force[i];
  EXPECT_LE(max_diff(g.fluid_force, scaled), 1e-9 * max_norm(scaled));
  // Physical order of magnitude: k within a factor 10 of Kozeny-Carman for this packing.
  double vs = 0, dsum = 0;
  for (double r : p.r) {
    vs += 4.0 / 3.0 * M_PI * r * r * r;
    dsum += 2 * r;
  }
  double n = 1 - vs / p.L.prod(), d = dsum / p.r.size();
  double kc = d * d * n * n * n / (180 * (1 - n) * (1 - n));
  EXPECT_GT(a.permeability, 0.1 * kc);
  EXPECT_LT(a.permeability, 10 * kc);
}

TEST(Flow, ZeroGradientGivesZeroForces) {
  Packing p = dense(300, 9);
  FlowResult r = solve_flow(p.x, p.r, p.L, params(0.0));
  EXPECT_LE(max_norm(r.fluid_force), 0.0);
  EXPECT_EQ(r.permeability, 0.0);
}

TEST(Flow, SimpleCubicLatticeIsFiniteAndExact) {
  // Co-spherical points: every cube of 8 centres is degenerate (tetrahedra share power centres).
  const int m = 6;
  const double a = 1e-3;
  for (double rr : {0.45 * a, 0.5 * a}) {
    std::vector<Vec3> x;
    std::vector<double> r;
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < m; ++j)
        for (int k = 0; k < m; ++k) {
          x.emplace_back((i + 0.5) * a, (j + 0.5) * a, (k + 0.5) * a);
          r.push_back(rr);
        }
    Vec3 L(m * a, m * a, m * a);
    FlowResult res = solve_flow(x, r, L, params(1.0));
    for (const Vec3& f : res.fluid_force) ASSERT_TRUE(f.allFinite());
    EXPECT_TRUE(std::isfinite(res.permeability));
    EXPECT_GT(res.permeability, 0);
    EXPECT_EQ(res.hidden_spheres, 0);
    expect_total_force(res, L);
    EXPECT_GT(res.net.guarded_lengths, 0);  // the degenerate throats were met and guarded
  }
}

TEST(Flow, HiddenSphereIsCountedAndGetsNoForce) {
  Packing p = dense(400, 10);
  // A tiny sphere deep inside sphere 0: its power cell is empty.
  p.x.push_back(p.x[0] + Vec3(0.1 * p.r[0], 0, 0));
  p.r.push_back(0.05 * p.r[0]);
  FlowResult r = solve_flow(p.x, p.r, p.L, params(1.0));
  EXPECT_EQ(r.hidden_spheres, 1);
  ASSERT_EQ(r.net.hidden.size(), p.x.size());
  EXPECT_EQ(r.net.hidden.back(), 1);
  EXPECT_EQ(r.fluid_force.back(), Vec3::Zero());
  expect_total_force(r, p.L);
}

TEST(Flow, NoContactsStillSolves) {
  Packing p = dense(400, 11, 0.25);
  for (double& r : p.r) r *= 0.9;  // the relaxation leaves spheres just touching
  // Check that the packing really has no contact.
  double minGap = 1e9;
  for (size_t i = 0; i < p.x.size(); ++i)
    for (size_t j = i + 1; j < p.x.size(); ++j) {
      Vec3 d = p.x[j] - p.x[i];
      for (int q = 0; q < 3; ++q) d[q] -= std::round(d[q] / p.L[q]) * p.L[q];
      minGap = std::min(minGap, d.norm() - p.r[i] - p.r[j]);
    }
  ASSERT_GT(minGap, 0);
  FlowResult r = solve_flow(p.x, p.r, p.L, params(1.0));
  expect_total_force(r, p.L);
  EXPECT_GT(r.permeability, 0);
  EXPECT_LE(r.max_flux_residual, 1e-6);
}

TEST(Flow, RejectsBadInput) {
  Packing p = dense(50, 12);
  std::vector<double> r = p.r;
  r.pop_back();
  EXPECT_ANY_THROW(solve_flow(p.x, r, p.L, params(1.0)));
  FlowParams bad = params(1.0);
  bad.axis = "w";
  EXPECT_ANY_THROW(solve_flow(p.x, p.r, p.L, bad));
}

// flow.viscous_force = false (the ablation of the viscous throat drag): the same pressures, each
// force minus exactly its fluid-area term, so the total falls short of -grad p V by the drag's share.
TEST(Flow, ViscousDragCanBeLeftOut) {
  Packing p = dense(300, 11);
  FlowParams fp = params(1.0);
  FlowResult a = solve_flow(p.x, p.r, p.L, fp);
  fp.viscous_force = false;
  FlowResult b = solve_flow(p.x, p.r, p.L, fp);
  ASSERT_EQ(a.fluid_force.size(), b.fluid_force.size());
  Vec3 ta = Vec3::Zero(), tb = Vec3::Zero();
  for (size_t i = 0; i < a.fluid_force.size(); ++i) ta += a.fluid_force[i], tb += b.fluid_force[i];
  EXPECT_EQ(a.permeability, b.permeability);  // the flow itself is unchanged
  // the full forces sum to -grad p V (paper's exact check); without the drag the sum is smaller
  EXPECT_LT(std::abs(tb.z()), 0.999 * std::abs(ta.z()));
  EXPECT_GT(std::abs(tb.z()), 0.0);
  // and each force is the pressures' own, with and without the drag term
  std::vector<double> pr(a.net.pores.size());
  for (size_t i = 0; i < pr.size(); ++i) pr[i] = a.net.pores[i].pressure;
  EXPECT_LE(max_diff(fluid_forces(a.net, pr, a.pressure_gradient, true), a.fluid_force), 0.0);
  EXPECT_LE(max_diff(fluid_forces(a.net, pr, a.pressure_gradient, false), b.fluid_force), 0.0);
}

TEST(Flow, OrificeInSeriesLowersEachThroatByItsRatio) {
  // flow.orifice_weight beta: every throat's conductance is the hydraulic-radius one divided by
  // 1 + beta 3 pi R_h^2 / (2 l a), a = sqrt(A_f / pi) (recomputed here from the throat's own fields);
  // the exact checks hold as they do without it, and the permeability falls.
  Packing p = dense(300, 11);
  FlowParams fp = params(1.0);
  fp.conductance_model = "hydraulic_radius";  // the orifice is an option of the paper's model
  fp.constrictions = true;  // keeps each throat's fluid area and hydraulic radius (ThroatDetail)
  const FlowResult a = solve_flow(p.x, p.r, p.L, fp);
  fp.orifice_weight = 0.3;
  const FlowResult b = solve_flow(p.x, p.r, p.L, fp);
  ASSERT_EQ(a.net.throats.size(), b.net.throats.size());
  for (size_t t = 0; t < a.net.throats.size(); ++t) {
    const Throat& ta = a.net.throats[t];
    const Throat& tb = b.net.throats[t];
    const ThroatDetail& da = a.net.throat_details.at(t);
    const ThroatDetail& db = b.net.throat_details.at(t);
    ASSERT_EQ(da.length, db.length);
    ASSERT_EQ(da.fluid_area, db.fluid_area);
    ASSERT_EQ(da.hydraulic_radius, db.hydraulic_radius);
    const double ar = std::sqrt(da.fluid_area / M_PI), rh = da.hydraulic_radius;
    const double expect = da.conductance / (1 + 0.3 * 3 * M_PI * rh * rh / (2 * da.length * ar));
    EXPECT_NEAR(db.conductance, expect, 1e-12 * expect);
    EXPECT_LT(db.conductance, da.conductance);
    EXPECT_EQ(ta.transmissibility, da.conductance / da.length);
    EXPECT_EQ(tb.transmissibility, db.conductance / db.length);
  }
  EXPECT_LT(b.permeability, 0.95 * a.permeability);
  expect_total_force(b, p.L);
}

namespace {

// Body-centred cubic lattice, n^3 cells of step s, spheres of radius a at (1/4, 1/4, 1/4) and
// (3/4, 3/4, 3/4) of the step (as tests/bench/cubic_lattices.h). Its Delaunay tetrahedra are all the
// same disphenoid, e.g. A (0,0,0), B (1,0,0), C (1/2,1/2,1/2), D (1/2,-1/2,1/2) (AB = CD = s, the other
// edges s sqrt(3)/2), so every throat is the same triangle ABC.
Packing bcc(int n, double s, double a) {
  Packing p;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k)
        for (double o : {0.25, 0.75}) {
          p.x.emplace_back((i + o) * s, (j + o) * s, (k + o) * s);
          p.r.push_back(a);
        }
  p.L = Vec3(n * s, n * s, n * s);
  return p;
}

}  // namespace

TEST(Flow, ConstrictionModelMatchesItsFormulaOnABccThroat) {
  // Every throat of a BCC lattice is the triangle ABC above; by hand, with step s and radius a:
  //  - fluid area A_f = area - pi a^2 / 2 (three sectors, angles summing to pi; 2a < s sqrt(3)/2, so
  //    the disks neither overlap nor reach the opposite edges), area = s^2 sqrt(2) / 4;
  //  - constriction radius r_c = R_ABC - a, R_ABC = s^3 (3/4) / (4 area) the triangle's circumradius
  //    (acute triangle: the circle tangent to the three disks is centred at its circumcentre);
  //  - pore inscribed radius r_p = s sqrt(5) / 4 - a (circumcentre (1/2, 0, 1/4) of ABCD, equal radii:
  //    the power centre), the same for both pores;
  //  - pore-to-pore length l = s sqrt(2) / 4 (the neighbour across ABC is ABCE, E = (1/2,1/2,-1/2),
  //    circumcentre (1/2, 1/4, 0)).
  // The constriction model's g must be C A_f R_h^(2 w_h) r_c^(2 w_c) r_p^(2 w_p) / (2 mu) with those values
  // (R_h, the double cone's, from the throat's detail: it is the paper model's, unchanged).
  const double s = 1e-3, a = 0.35e-3;
  const Packing p = bcc(3, s, a);
  FlowParams fp = params(1.0);
  fp.solver = "cholmod";
  fp.constrictions = true;
  fp.conductance_model = "hydraulic_radius";
  const FlowResult hr = solve_flow(p.x, p.r, p.L, fp);
  fp.conductance_model = "constriction";
  const FlowResult cn = solve_flow(p.x, p.r, p.L, fp);
  const double area = s * s * std::sqrt(2.0) / 4, af = area - M_PI * a * a / 2;
  const double rc = s * s * s * 0.75 / (4 * area) - a, rp = s * std::sqrt(5.0) / 4 - a, l = s * std::sqrt(2.0) / 4;
  const double wc = fp.constriction_weight, wp = fp.pore_weight, wh = 1 - wc - wp;
  ASSERT_EQ(cn.net.throats.size(), hr.net.throats.size());
  ASSERT_EQ(cn.net.throats.size(), 12u * p.x.size());  // 6 tetrahedra (volume s^3 / 12) per sphere, 2 facets each
  for (size_t t = 0; t < cn.net.throats.size(); ++t) {
    const ThroatDetail& d = cn.net.throat_details.at(t);
    const ThroatDetail& d0 = hr.net.throat_details.at(t);
    ASSERT_NEAR(d.area, area, 1e-9 * area);
    ASSERT_NEAR(d.fluid_area, af, 1e-9 * af);
    ASSERT_NEAR(d.constriction_radius, rc, 1e-9 * rc);
    ASSERT_NEAR(d.length, l, 1e-9 * l);
    ASSERT_EQ(d.hydraulic_radius, d0.hydraulic_radius);
    const double rh = d.hydraulic_radius;
    // the paper's model on the same throat
    ASSERT_NEAR(d0.conductance, af * rh * rh / (2 * fp.viscosity), 1e-9 * d0.conductance);
    const double expect = fp.constriction_scale * af * std::pow(rh, 2 * wh) * std::pow(rc, 2 * wc) *
                          std::pow(rp, 2 * wp) / (2 * fp.viscosity);
    ASSERT_NEAR(d.conductance, expect, 1e-9 * expect) << "throat " << t;
    ASSERT_NEAR(cn.net.throats[t].transmissibility, expect / l, 1e-9 * expect / l);
  }
  for (const Pore& q : cn.net.pores) ASSERT_NEAR(q.inscribed_radius, rp, 1e-9 * rp);
  expect_total_force(cn, p.L);
  EXPECT_LE(cn.max_flux_residual, 1e-8);
}

TEST(Flow, ConstrictionModelIsTheDefaultAndWithinTenPercentOfStokesOnBcc) {
  // BCC at solid fraction 0.45: lattice-Boltzmann drag K = 31.668 (data/stokes_cubic_arrays_lbm.csv),
  // k = 2 a^2 / (9 phi K). The paper's model is 1.96 x that, the constriction model within 10 %
  // (session 15: 1.012).
  const double s = 1e-3, phi = 0.45, a = s * std::cbrt(3 * phi / (8 * M_PI));
  const double k_exact = 2 * a * a / (9 * phi * 31.668);
  const Packing p = bcc(3, s, a);
  FlowParams fp = params(1.0);
  fp.solver = "cholmod";
  EXPECT_EQ(fp.conductance_model, "constriction");  // the default since session 15
  EXPECT_EQ(FlowParams().network_options().conductance_model, NetworkOptions().conductance_model);
  const double k_cn = solve_flow(p.x, p.r, p.L, fp).permeability;
  fp.conductance_model = "hydraulic_radius";
  const double k_paper = solve_flow(p.x, p.r, p.L, fp).permeability;
  EXPECT_GT(k_paper / k_exact, 1.8);
  EXPECT_NEAR(k_cn / k_exact, 1.0, 0.1);
}

TEST(Flow, HydraulicRadiusModelIsBitwiseThePapers) {
  // flow.conductance_model = hydraulic_radius (orifice_weight 0) is the paper's
  // g = kappa A_f R_h^2 / (2 mu), to the bit; orifice is the hydraulic_radius model with the same beta.
  Packing p = dense(300, 11);
  FlowParams fp = params(1.0);
  fp.constrictions = true;
  fp.permeability_factor = 1.7;
  fp.conductance_model = "hydraulic_radius";
  const FlowResult a = solve_flow(p.x, p.r, p.L, fp);
  const double cf = fp.permeability_factor / (2.0 * fp.viscosity);
  for (size_t t = 0; t < a.net.throats.size(); ++t) {
    const ThroatDetail& d = a.net.throat_details.at(t);
    ASSERT_EQ(d.conductance, cf * d.fluid_area * d.hydraulic_radius * d.hydraulic_radius) << "throat " << t;
    ASSERT_EQ(a.net.throats[t].transmissibility, d.conductance / d.length);
  }
  fp.orifice_weight = 0.3;
  const FlowResult b = solve_flow(p.x, p.r, p.L, fp);
  fp.conductance_model = "orifice";
  const FlowResult c = solve_flow(p.x, p.r, p.L, fp);
  ASSERT_EQ(b.net.throats.size(), c.net.throats.size());
  for (size_t t = 0; t < b.net.throats.size(); ++t)
    ASSERT_EQ(b.net.throats[t].transmissibility, c.net.throats[t].transmissibility);
  EXPECT_EQ(b.permeability, c.permeability);
  EXPECT_LT(b.permeability, a.permeability);
  // the constriction model: another conductance, the exact checks still hold (polydisperse packing)
  fp.conductance_model = "constriction";
  fp.orifice_weight = 0;
  const FlowResult d = solve_flow(p.x, p.r, p.L, fp);
  EXPECT_NE(d.permeability, a.permeability);
  EXPECT_GT(d.permeability, 0);
  expect_total_force(d, p.L);
  EXPECT_LE(d.max_flux_residual, 1e-6);
}

TEST(Flow, ConductanceModelOptionsAreChecked) {
  FlowParams fp;
  ConfigSchema schema;
  fp.declare(schema);
  schema.apply_set("flow.conductance_model=constriction");
  schema.apply_set("flow.constriction_scale=0.6");
  schema.apply_set("flow.constriction_weight=0.5");
  schema.apply_set("flow.pore_weight=0.2");
  schema.apply_set("flow.min_radius_fraction=0.02");
  const NetworkOptions o = fp.network_options();
  EXPECT_EQ(o.conductance_model, NetworkOptions::Conductance::constriction);
  EXPECT_EQ(o.constriction_scale, 0.6);
  EXPECT_EQ(o.constriction_weight, 0.5);
  EXPECT_EQ(o.pore_weight, 0.2);
  EXPECT_EQ(o.min_radius_fraction, 0.02);
  EXPECT_THROW(schema.apply_set("flow.conductance_model=kozeny"), ConfigError);
  EXPECT_THROW(schema.apply_set("flow.pore_weight=1.5"), ConfigError);
  schema.apply_set("flow.pore_weight=0.6");  // w_c + w_p = 1.1 > 1
  EXPECT_THROW(fp.network_options(), ConfigError);
  schema.apply_set("flow.pore_weight=0.2");
  schema.apply_set("flow.orifice_weight=0.3");  // the orifice is not part of the constriction model
  EXPECT_THROW(fp.network_options(), ConfigError);
  schema.apply_set("flow.conductance_model=orifice");
  EXPECT_EQ(fp.network_options().conductance_model, NetworkOptions::Conductance::orifice);
  schema.apply_set("flow.orifice_weight=0");  // orifice needs beta > 0
  EXPECT_THROW(fp.network_options(), ConfigError);
}

TEST(Flow, ParametersAreDeclared) {
  FlowParams fp;
  ConfigSchema schema;
  fp.declare(schema);
  schema.apply_set("flow.gradient=2.5");
  schema.apply_set("flow.axis=x");
  schema.apply_set("flow.solver=cholmod");
  EXPECT_EQ(fp.gradient, 2.5);
  EXPECT_EQ(fp.axis, "x");
  EXPECT_EQ(fp.solver, "cholmod");
  EXPECT_EQ(fp.pressure_gradient(), Vec3(2.5 * 9810, 0, 0));
  EXPECT_THROW(schema.apply_set("flow.gradient=-1"), ConfigError);
  EXPECT_THROW(schema.apply_set("flow.axis=w"), ConfigError);
  EXPECT_THROW(schema.apply_set("flow.viscosity=0"), ConfigError);
  schema.apply_set("flow.amg_strength=0.2");
  schema.apply_set("flow.amg_coarse_size=50");
  schema.apply_set("flow.amg_prune=0");
  schema.apply_set("flow.max_iterations=20");
  EXPECT_EQ(fp.amg.strength, 0.2);
  EXPECT_EQ(fp.amg.coarse_size, 50);
  EXPECT_EQ(fp.amg.prune, 0.0);
  EXPECT_EQ(fp.amg.max_iterations, 20);
  EXPECT_THROW(schema.apply_set("flow.amg_strength=0"), ConfigError);
  EXPECT_THROW(schema.apply_set("flow.amg_coarse_size=0"), ConfigError);
  EXPECT_THROW(schema.apply_set("flow.max_iterations=0"), ConfigError);
}

TEST(Flow, AmgSettingsReachTheSolver) {
  // ~5,000 pores: a hierarchy of several levels. Other settings of the multigrid change the
  // preconditioner, not the solution; too few iterations are a clear error, not a silent answer.
  Packing p = dense(600, 17, 0.45);
  FlowParams ref = params(1.0, "z");
  ref.solver = "cholmod";
  const FlowResult direct = solve_flow(p.x, p.r, p.L, ref);
  double fmax = 0;
  for (const Vec3& f : direct.fluid_force) fmax = std::max(fmax, f.norm());
  int levels[3] = {0, 0, 0};
  for (int variant = 0; variant < 3; ++variant) {
    FlowParams fp = params(1.0, "z");
    fp.solver = "amg";
    if (variant == 1) fp.amg.prune = 0;
    if (variant == 2) {
      fp.amg.strength = 0.25;
      fp.amg.coarse_size = 40;
    }
    const FlowResult r = solve_flow(p.x, p.r, p.L, fp);
    EXPECT_GE(r.solver.levels, 2) << variant;
    levels[variant] = r.solver.levels;
    double err = 0;
    for (size_t i = 0; i < r.fluid_force.size(); ++i) err = std::max(err, (r.fluid_force[i] - direct.fluid_force[i]).norm());
    EXPECT_LT(err, 1e-6 * fmax) << variant;
  }
  EXPECT_GT(levels[2], levels[0]);  // a smaller coarse size takes more levels
  FlowParams few = params(1.0, "z");
  few.solver = "amg";
  few.amg.max_iterations = 1;
  EXPECT_THROW(solve_flow(p.x, p.r, p.L, few), RuntimeFailure);
}

TEST(Flow, TinyCellAllSolversExact) {
  // ~150 pores: the AMG hierarchy is a single (direct) level; cell only a few diameters wide.
  Packing p = dense(24, 13, 0.45);
  for (const std::string s : {"amg", "cholmod", "cg"}) {
    FlowParams fp = params(1.0, "y");
    fp.solver = s;
    FlowResult r = solve_flow(p.x, p.r, p.L, fp);
    expect_total_force(r, p.L);
    EXPECT_LE(r.max_flux_residual, 1e-6) << s;
    EXPECT_GT(r.permeability, 0) << s;
  }
}

TEST(Amg, KeepEveryAggregateRestoresAnEmptyColumn) {
  // P of 3 pores and 2 aggregates ({0}, {1, 2}) whose second column was pruned away.
  AmgMatrix P(3, 2);
  std::vector<Eigen::Triplet<double>> t = {{0, 0, 0.7}, {1, 0, -0.2}};
  P.setFromTriplets(t.begin(), t.end());
  const std::vector<int> agg = {0, 1, 1};
  EXPECT_EQ(keep_every_aggregate(P, agg), 1);
  EXPECT_EQ(P.nonZeros(), 4);
  EXPECT_EQ(P.coeff(0, 0), 0.7);
  EXPECT_EQ(P.coeff(1, 0), -0.2);
  EXPECT_EQ(P.coeff(1, 1), 1.0);
  EXPECT_EQ(P.coeff(2, 1), 1.0);
  EXPECT_EQ(P.coeff(0, 1), 0.0);
  // Nothing to restore: P is left as it is.
  const AmgMatrix before = P;
  EXPECT_EQ(keep_every_aggregate(P, agg), 0);
  EXPECT_EQ(P.nonZeros(), before.nonZeros());
  EXPECT_EQ((Eigen::MatrixXd(P) - Eigen::MatrixXd(before)).norm(), 0.0);
}

TEST(Amg, AggregateWhoseSmoothedEntriesVanishStillSolves) {
  // A chain of 20 pores, the first of them with a large diagonal (100), and one pore s (diagonal 1)
  // coupled to that first pore by eps, a weak coupling (eps < theta sqrt(100 * 1) = 0.8). s is an
  // aggregate of its own whose smoothed entry is its only one, 1 - omega (1 - eps), with omega =
  // 4 / (3 rho) about 1.1 here (rho from the build's power iterations): it passes through zero near
  // eps = 0.09. Within 1e-3 of zero it was pruned, the column vanished, R A P got a zero row and
  // column and the coarse factorisation failed (found on an eroded state of make paper, session 9).
  // Every eps must build and solve to the direct solution.
  const int m = 20, n = m + 1;
  int checked = 0;
  for (int k = 0; k <= 1000; ++k) {
    const double eps = 0.05 + 1e-4 * k;
    std::vector<Eigen::Triplet<double>> t;
    for (int i = 0; i < m; ++i) {
      t.emplace_back(i, i, i == 0 ? 100.0 : 1.0);
      if (i + 1 < m) {
        t.emplace_back(i, i + 1, -1.0 / 6);
        t.emplace_back(i + 1, i, -1.0 / 6);
      }
    }
    t.emplace_back(m, m, 1.0);
    t.emplace_back(0, m, -eps);
    t.emplace_back(m, 0, -eps);
    AmgMatrix A(n, n);
    A.setFromTriplets(t.begin(), t.end());
    AmgOptions o;
    o.coarse_size = 10;
    Amg amg;
    ASSERT_NO_THROW(amg.build(A, o)) << "eps = " << eps;
    ASSERT_GE(amg.levels(), 1);
    const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, -1.0, 1.0);
    Eigen::VectorXd x;
    double res = 1;
    amg_pcg(A, amg, b, x, 1e-12, 200, &res);
    const Eigen::VectorXd xd = Eigen::MatrixXd(A).ldlt().solve(b);
    ASSERT_LT((x - xd).norm(), 1e-9 * xd.norm()) << "eps = " << eps;
    ++checked;
  }
  EXPECT_EQ(checked, 1001);
}

// The multigrid's products share their rows among the threads from 4,096 rows on; every row is
// computed as on one thread, so the hierarchy and a V-cycle are the same bits on one and two.
TEST(Amg, OneAndTwoThreadsBuildTheSameHierarchy) {
  const int m = 24, n = m * m * m;  // a 3D grid Laplacian with random positive couplings
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.5, 2.0);
  std::vector<Eigen::Triplet<double>> t;
  std::vector<double> diag(n, 1e-3);
  const auto id = [m](int i, int j, int k) { return (i * m + j) * m + k; };
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j)
      for (int k = 0; k < m; ++k)
        for (const auto& [a, b, c] : {std::array<int, 3>{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}) {
          if (i + a >= m || j + b >= m || k + c >= m) continue;
          const int p = id(i, j, k), q = id(i + a, j + b, k + c);
          const double g = u(rng);
          t.emplace_back(p, q, -g);
          t.emplace_back(q, p, -g);
          diag[p] += g;
          diag[q] += g;
        }
  for (int p = 0; p < n; ++p) t.emplace_back(p, p, diag[p]);
  AmgMatrix A(n, n);
  A.setFromTriplets(t.begin(), t.end());
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, -1.0, 1.0);
  const int before = omp_get_max_threads();
  Eigen::VectorXd x[2];
  int levels[2] = {0, 0};
  for (int r = 0; r < 2; ++r) {
    omp_set_num_threads(r + 1);
    AmgOptions o;
    o.strength = 0.05;  // a grid's seven-point couplings are weaker than a pore network's four
    Amg amg;
    amg.build(A, o);
    levels[r] = amg.levels();
    amg.apply(b, x[r]);
  }
  omp_set_num_threads(before);
  EXPECT_GE(levels[0], 3);  // the finest products are shared (n = 13,824 rows)
  EXPECT_EQ(levels[0], levels[1]);
  ASSERT_EQ(x[0].size(), x[1].size());
  EXPECT_EQ(0, std::memcmp(x[0].data(), x[1].data(), sizeof(double) * x[0].size()));
}
