#include "constriction.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "errors.h"
#include "periodic_facets.h"
#include "triangulation.h"

namespace suff {
namespace {

using V2 = Eigen::Vector2d;

double objective(const V2 P[3], const double r[3], const V2& p) {
  double m = (p - P[0]).norm() - r[0];
  m = std::min(m, (p - P[1]).norm() - r[1]);
  m = std::min(m, (p - P[2]).norm() - r[2]);
  return m;
}

double cross2(const V2& a, const V2& b) { return a[0] * b[1] - a[1] * b[0]; }

// Real roots of a2 t^2 + a1 t + a0 = 0 (degree drops handled), appended to out.
void roots(double a2, double a1, double a0, double scale, std::vector<double>& out) {
  if (std::abs(a2) <= 1e-14 * scale) {
    if (std::abs(a1) > 0) out.push_back(-a0 / a1);
    return;
  }
  double disc = a1 * a1 - 4 * a2 * a0;
  if (disc < 0) {
    if (disc > -1e-12 * a1 * a1) disc = 0;
    else return;
  }
  double sq = std::sqrt(disc);
  double q = -0.5 * (a1 + (a1 >= 0 ? sq : -sq));
  if (q != 0) {
    out.push_back(q / a2);
    out.push_back(a0 / q);
  } else {
    out.push_back(0.0);
  }
}

}  // namespace

double constriction_radius(const Vec3 c[3], const double r[3], bool exhaustive) {
  Vec3 e1 = c[1] - c[0];
  double l1 = e1.norm();
  Vec3 nrm = e1.cross(c[2] - c[0]);
  double nn = nrm.norm();
  if (!(l1 > 0) || !(nn > 0)) return 0.0;  // degenerate facet
  e1 /= l1;
  Vec3 e2 = (nrm / nn).cross(e1);
  V2 P[3];
  for (int k = 0; k < 3; ++k) {
    Vec3 d = c[k] - c[0];
    P[k] = V2(d.dot(e1), d.dot(e2));
  }
  const double scale = std::max({l1, (c[2] - c[0]).norm(), (c[2] - c[1]).norm()});
  double best = -std::numeric_limits<double>::infinity();
  auto inside = [&](const V2& p) {
    const double tol = -1e-12 * scale * scale;
    double s = cross2(P[1] - P[0], P[2] - P[0]) > 0 ? 1.0 : -1.0;
    return s * cross2(P[1] - P[0], p - P[0]) >= tol && s * cross2(P[2] - P[1], p - P[1]) >= tol &&
           s * cross2(P[0] - P[2], p - P[2]) >= tol;
  };
  // 1. Apollonius points: |p - P_k| = rho + r_k.
  {
    Eigen::Matrix2d M;
    V2 a, b;
    for (int k = 1; k < 3; ++k) {
      M.row(k - 1) = 2.0 * (P[k] - P[0]).transpose();
      a[k - 1] = P[k].squaredNorm() - P[0].squaredNorm() - (r[k] * r[k] - r[0] * r[0]);
      b[k - 1] = -2.0 * (r[k] - r[0]);
    }
    double det = M(0, 0) * M(1, 1) - M(0, 1) * M(1, 0);
    if (std::abs(det) > 0) {
      Eigen::Matrix2d Mi;
      Mi << M(1, 1), -M(0, 1), -M(1, 0), M(0, 0);
      Mi /= det;
      V2 u = Mi * a, v = Mi * b;
      V2 w = u - P[0];
      std::vector<double> rho;
      roots(v.squaredNorm() - 1.0, 2.0 * (w.dot(v) - r[0]), w.squaredNorm() - r[0] * r[0], 1.0, rho);
      for (double q : rho) {
        V2 p = u + v * q;
        if (std::isfinite(p[0]) && std::isfinite(p[1]) && inside(p)) best = std::max(best, objective(P, r, p));
      }
    }
  }
  // The maximum is an Apollonius point inside the triangle or a point of its sides (the objective, a
  // minimum of distance functions, has no other interior maximum). On side k-m the objective is at
  // most half the gap (|P_k - P_m| - r_k - r_m) / 2, since the two distances sum to the side's
  // length; so an inside Apollonius point at least that open on every side is the maximum, and the
  // usual throat stops here (the same radius as the exhaustive search: tests/unit/test_constriction.cpp).
  if (!exhaustive && best > 0) {
    double gap = -std::numeric_limits<double>::infinity();
    for (int k = 0; k < 3; ++k)
      gap = std::max(gap, 0.5 * ((P[(k + 1) % 3] - P[k]).norm() - r[k] - r[(k + 1) % 3]));
    if (best >= gap) return best;
  }
  // 2. Edge points where two distance functions are equal; 3. vertices.
  std::vector<double> ts;
  for (int e = 0; e < 3; ++e) {
    const V2 A = P[e], B = P[(e + 1) % 3];
    best = std::max(best, objective(P, r, A));
    V2 u = B - A;
    double len = u.norm();
    if (!(len > 0)) continue;
    u /= len;
    for (int k = 0; k < 3; ++k)
      for (int m = k + 1; m < 3; ++m) {
        ts.clear();
        double dR = r[k] - r[m];
        double alpha = (A - P[k]).squaredNorm() - (A - P[m]).squaredNorm() - dR * dR;
        double beta = 2.0 * u.dot(P[m] - P[k]);
        V2 w = A - P[m];
        if (std::abs(dR) <= 1e-15 * scale) {
          if (std::abs(beta) > 0) ts.push_back(-alpha / beta);
        } else {
          double d2 = 4 * dR * dR;
          roots(beta * beta - d2, 2 * alpha * beta - 2 * d2 * w.dot(u), alpha * alpha - d2 * w.squaredNorm(),
                scale * scale, ts);
        }
        for (double t : ts)
          if (t >= 0 && t <= len) best = std::max(best, objective(P, r, A + t * u));
      }
  }
  return std::max(0.0, best);
}

std::vector<double> constriction_radii(const std::vector<Vec3>& position, const std::vector<double>& radius,
                                       const Vec3& cell_edges, double margin_factor) {
  PeriodicTriangulation tri = triangulate_periodic(position, radius, cell_edges, margin_factor);
  std::vector<double> out;
  out.reserve(tri.tets.size() * 2);
  for (const auto& [t, f] : owned_facets(tri)) out.push_back(facet_constriction_radius(tri, t, f));
  return out;
}

double facet_constriction_radius(const PeriodicTriangulation& tri, int tet, int facet) {
  const PeriodicTet& T = tri.tets[tet];
  Vec3 c[3];
  double r[3];
  for (int q = 0, k = 0; q < 4; ++q) {
    if (q == facet) continue;
    c[k] = tri.vertex(T, q);
    r[k] = tri.radius[T.sphere[q]];
    ++k;
  }
  return constriction_radius(c, r);
}

double percentile_by_number(std::vector<double> sizes, double fraction) {
  if (sizes.empty()) throw InputError("percentile_by_number: no values");
  if (!(fraction >= 0 && fraction <= 1)) throw InputError("percentile_by_number: fraction must be in [0, 1]");
  std::sort(sizes.begin(), sizes.end());
  double h = fraction * static_cast<double>(sizes.size() - 1);
  size_t lo = static_cast<size_t>(std::floor(h));
  if (lo + 1 >= sizes.size()) return sizes.back();
  return sizes[lo] + (h - static_cast<double>(lo)) * (sizes[lo + 1] - sizes[lo]);
}

}  // namespace suff
