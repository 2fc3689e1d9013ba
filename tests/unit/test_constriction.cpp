// Constriction radius (inscribed circle between three great circles) and the CSD percentile.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "constriction.h"
#include "pore_network.h"
#include "triangulation.h"

using namespace suff;

namespace {

// Brute force: max over a dense grid of points of the triangle of min_k (|p - c_k| - r_k).
// The objective is 1-Lipschitz, so the grid value is within one grid spacing of the true maximum.
double brute_force(const Vec3 c[3], const double r[3], int m, double* spacing) {
  double best = -1e300;
  for (int i = 0; i <= m; ++i)
    for (int j = 0; j <= m - i; ++j) {
      double a = double(i) / m, b = double(j) / m;
      Vec3 p = c[0] + a * (c[1] - c[0]) + b * (c[2] - c[0]);
      double v = 1e300;
      for (int k = 0; k < 3; ++k) v = std::min(v, (p - c[k]).norm() - r[k]);
      best = std::max(best, v);
    }
  *spacing = std::max({(c[1] - c[0]).norm(), (c[2] - c[0]).norm()}) / m;
  return std::max(0.0, best);
}

// An arbitrary rigid placement in 3-D of planar points.
Vec3 place(double x, double y) {
  Eigen::Matrix3d R = (Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()) * Eigen::AngleAxisd(-1.1, Vec3::UnitX()))
                          .toRotationMatrix();
  return R * Vec3(x, y, 0) + Vec3(0.3, -2.0, 5.0);
}

}  // namespace

TEST(Constriction, ThreeTouchingEqualSpheres) {
  for (double r : {1.0, 2.5e-4}) {
    Vec3 c[3] = {place(0, 0), place(2 * r, 0), place(r, std::sqrt(3.0) * r)};
    double rr[3] = {r, r, r};
    EXPECT_NEAR(constriction_radius(c, rr), (2.0 / std::sqrt(3.0) - 1.0) * r, 1e-12 * r);
  }
}

TEST(Constriction, UnequalTriplesMatchBruteForce) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> U(0, 1);
  int open = 0;
  for (int trial = 0; trial < 60; ++trial) {
    Vec3 c[3];
    double r[3];
    for (int k = 0; k < 3; ++k) {
      c[k] = place(3 * U(rng), 3 * U(rng));
      r[k] = 0.2 + 1.2 * U(rng);
    }
    double h;
    double bf = brute_force(c, r, 700, &h);
    double ex = constriction_radius(c, r);
    EXPECT_GE(ex, bf - 1e-12) << "trial " << trial;   // exact is the true maximum
    EXPECT_LE(ex, bf + 1.5 * h) << "trial " << trial;  // within the grid resolution
    if (ex > 0) ++open;
  }
  EXPECT_GT(open, 20);  // most random triples have an open constriction
}

TEST(Constriction, StoppingAtAnOpenApolloniusPointChangesNothing) {
  // The default stops at an open Apollonius point inside the triangle; the exhaustive search over
  // every candidate gives the same radius on random triangles of every shape (acute and obtuse,
  // unequal, touching and overlapping circles), and many of them take the short path.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(0, 1);
  int open = 0, differ = 0, short_path = 0;
  double worst = 0;
  for (int trial = 0; trial < 200000; ++trial) {
    Vec3 c[3];
    double r[3];
    for (int k = 0; k < 3; ++k) {
      c[k] = place(3 * U(rng), 3 * U(rng));
      r[k] = 0.05 + 1.5 * U(rng) * U(rng);
    }
    const double fast = constriction_radius(c, r), full = constriction_radius(c, r, true);
    if (full > 0) ++open;
    // the short path's condition, from the outside: an open radius at least every side's half gap
    double gap = -1e300;
    for (int k = 0; k < 3; ++k)
      gap = std::max(gap, 0.5 * ((c[(k + 1) % 3] - c[k]).norm() - r[k] - r[(k + 1) % 3]));
    if (full > 0 && full >= gap) ++short_path;
    if (fast != full) {
      ++differ;
      worst = std::max(worst, std::abs(fast - full) / std::max(full, 1e-300));
    }
  }
  EXPECT_GT(open, 50000);
  EXPECT_GT(short_path, open / 10);  // the short path is taken (on packings far more often)
  EXPECT_LE(worst, 1e-12) << differ << " differ";
  std::printf("open %d, of which maximal at an inside Apollonius point %d; %d differ\n", open, short_path, differ);
}

TEST(Constriction, ObtuseFacetWithOptimumOnAnEdge) {
  // Two small circles far apart on the long edge, a big one at the apex close to that edge: the
  // Apollonius circle centre falls outside the triangle.
  Vec3 c[3] = {place(0, 0), place(10, 0), place(5, 0.8)};
  double r[3] = {0.5, 0.5, 0.7};
  double h;
  double bf = brute_force(c, r, 2000, &h);
  double ex = constriction_radius(c, r);
  EXPECT_GE(ex, bf - 1e-12);
  EXPECT_LE(ex, bf + 1.5 * h);
  EXPECT_GT(ex, 0.5);
}

TEST(Constriction, ClosedWhenCirclesCoverTheFacet) {
  Vec3 c[3] = {place(0, 0), place(1, 0), place(0.5, 0.8)};
  double r[3] = {0.9, 0.9, 0.9};
  EXPECT_EQ(constriction_radius(c, r), 0.0);
}

TEST(Constriction, NetworkRadiiMatchDirectComputationAndBounds) {
  std::vector<Vec3> x;
  std::vector<double> r;
  Vec3 L = random_periodic_packing(400, 0.5e-3, 1e-3, 0.55, 31, 300, x, r);
  std::vector<double> cr = constriction_radii(x, r, L);
  PoreNetwork net = build_pore_network(x, r, L, NetworkOptions{}, 1.0, 1e-3);
  ASSERT_EQ(cr.size(), net.throats.size());
  for (size_t i = 0; i < cr.size(); ++i) {
    ASSERT_EQ(cr[i], net.throat_details[i].constriction_radius);
    ASSERT_GE(cr[i], 0);
  }
  // A constriction circle lies in the void: smaller than the facet's circumradius.
  double dc35 = 2 * percentile_by_number(cr, 0.35);
  EXPECT_GT(dc35, 0);
  EXPECT_LT(dc35, 2e-3);
}

TEST(Percentile, LinearInterpolationByNumber) {
  std::vector<double> v = {5, 1, 4, 2, 3};
  EXPECT_DOUBLE_EQ(percentile_by_number(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(percentile_by_number(v, 1.0), 5.0);
  EXPECT_DOUBLE_EQ(percentile_by_number(v, 0.5), 3.0);
  EXPECT_DOUBLE_EQ(percentile_by_number(v, 0.35), 2.4);  // h = 0.35 * 4 = 1.4
  EXPECT_DOUBLE_EQ(percentile_by_number({7.0}, 0.35), 7.0);
  EXPECT_ANY_THROW(percentile_by_number({}, 0.35));
  EXPECT_ANY_THROW(percentile_by_number(v, 1.5));
}
