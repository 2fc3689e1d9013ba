// Periodic regular triangulation: tiling, adjacency, regular (empty orthosphere) property, invariance.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <set>
#include <tuple>

#include "errors.h"
#include "pore_network.h"
#include "triangulation.h"

using namespace suff;

namespace {

struct Packing {
  std::vector<Vec3> x;
  std::vector<double> r;
  Vec3 L;
};

Packing dense(int n, unsigned seed, double phi = 0.55, double rmin = 0.5e-3, double rmax = 1e-3) {
  Packing p;
  p.L = random_periodic_packing(n, rmin, rmax, phi, seed, 300, p.x, p.r);
  return p;
}

double tet_volume(const PeriodicTriangulation& tri, const PeriodicTet& t) {
  Vec3 a = tri.vertex(t, 0), b = tri.vertex(t, 1), c = tri.vertex(t, 2), d = tri.vertex(t, 3);
  return (b - a).dot((c - a).cross(d - a)) / 6.0;
}

// Canonical periodic identity of every tetrahedron (sorted (sphere, relative shift)).
std::set<std::vector<int>> canonical(const PeriodicTriangulation& tri) {
  std::set<std::vector<int>> out;
  for (const PeriodicTet& t : tri.tets) {
    std::vector<std::tuple<int, int, int, int>> v;
    for (int k = 0; k < 4; ++k) v.emplace_back(t.sphere[k], t.shift[k][0], t.shift[k][1], t.shift[k][2]);
    std::sort(v.begin(), v.end());
    std::vector<int> key;
    for (auto& e : v) {
      key.push_back(std::get<0>(e));
      key.push_back(std::get<1>(e) - std::get<1>(v[0]));
      key.push_back(std::get<2>(e) - std::get<2>(v[0]));
      key.push_back(std::get<3>(e) - std::get<3>(v[0]));
    }
    out.insert(key);
  }
  return out;
}

void check_structure(const PeriodicTriangulation& tri) {
  const Vec3 L = tri.edges;
  // 1. Real tetrahedra tile the cell exactly once, all positively oriented.
  double vol = 0;
  for (const PeriodicTet& t : tri.tets) {
    double v = tet_volume(tri, t);
    ASSERT_GT(v, 0);
    vol += v;
  }
  EXPECT_NEAR(vol, L.prod(), 1e-10 * L.prod());
  // 2. Barycentres in the base cell.
  for (const PeriodicTet& t : tri.tets) {
    Vec3 b = Vec3::Zero();
    for (int k = 0; k < 4; ++k) b += tri.vertex(t, k) / 4.0;
    for (int d = 0; d < 3; ++d) {
      EXPECT_GE(b[d], -1e-12 * L[d]);
      EXPECT_LT(b[d], L[d] * (1 + 1e-12));
    }
  }
  // 3. Adjacency is symmetric and neighbours share the facet's three vertices (as positioned images).
  for (int t = 0; t < static_cast<int>(tri.tets.size()); ++t) {
    const PeriodicTet& T = tri.tets[t];
    for (int f = 0; f < 4; ++f) {
      int j = T.neighbour[f];
      ASSERT_GE(j, 0);
      ASSERT_LT(j, static_cast<int>(tri.tets.size()));
      const PeriodicTet& N = tri.tets[j];
      Vec3 sh = T.neighbour_shift[f].cast<double>().cwiseProduct(L);
      int shared = 0, back = -1;
      for (int a = 0; a < 4; ++a) {
        bool found = false;
        for (int b = 0; b < 4; ++b)
          if (b != f && T.sphere[b] == N.sphere[a] && T.shift[b] == N.shift[a] + T.neighbour_shift[f]) found = true;
        if (found) ++shared;
        else back = a;
      }
      ASSERT_EQ(shared, 3) << "tet " << t << " facet " << f;
      EXPECT_EQ(N.neighbour[back], t);
      EXPECT_EQ(N.neighbour_shift[back], -T.neighbour_shift[f]);
      // Opposite vertices on opposite sides of the facet.
      Vec3 a0 = Vec3::Zero(), a1 = Vec3::Zero(), a2 = Vec3::Zero();
      int q = 0;
      for (int b = 0; b < 4; ++b)
        if (b != f) {
          (q == 0 ? a0 : q == 1 ? a1 : a2) = tri.vertex(T, b);
          ++q;
        }
      Vec3 n = (a1 - a0).cross(a2 - a0);
      double s1 = n.dot(tri.vertex(T, f) - a0), s2 = n.dot(tri.vertex(N, back) + sh - a0);
      EXPECT_LT(s1 * s2, 0);
    }
  }
}

// Brute-force regular property: no sphere image is closer (in power distance) to a real
// tetrahedron's power centre than its own vertices.
void check_empty_orthospheres(const PeriodicTriangulation& tri, double rel_tol = 1e-9) {
  const Vec3 L = tri.edges;
  const int n = static_cast<int>(tri.position.size());
  int violations = 0;
  for (const PeriodicTet& t : tri.tets) {
    Vec3 x[4];
    double w[4];
    for (int k = 0; k < 4; ++k) {
      x[k] = tri.vertex(t, k);
      w[k] = tri.radius[t.sphere[k]] * tri.radius[t.sphere[k]];
    }
    double rho2;
    Vec3 z = power_centre_of(x, w, &rho2);
    double scale = (x[1] - x[0]).squaredNorm();
    for (int i = 0; i < n; ++i) {
      Vec3 d = tri.position[i] - z;
      for (int q = 0; q < 3; ++q) d[q] -= std::round(d[q] / L[q]) * L[q];  // nearest image to z
      double pw = d.squaredNorm() - tri.radius[i] * tri.radius[i];
      if (pw < rho2 - rel_tol * scale) ++violations;
    }
  }
  EXPECT_EQ(violations, 0);
}

}  // namespace

TEST(Triangulation, DensePackingTilesAndIsRegular) {
  Packing p = dense(600, 21);
  PeriodicTriangulation tri = triangulate_periodic(p.x, p.r, p.L, 1.0);
  EXPECT_EQ(tri.hidden_spheres, 0);
  check_structure(tri);
  check_empty_orthospheres(tri);
  // Euler characteristic of the 3-torus: V - E + F - T = 0 with F = 2T, so E = V + T.
  std::set<std::vector<int>> edges;
  for (const PeriodicTet& t : tri.tets)
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b) {
        int i = a, j = b;
        if (std::make_tuple(t.sphere[j], t.shift[j][0], t.shift[j][1], t.shift[j][2]) <
            std::make_tuple(t.sphere[i], t.shift[i][0], t.shift[i][1], t.shift[i][2]))
          std::swap(i, j);
        Int3 rel = t.shift[j] - t.shift[i];
        edges.insert({t.sphere[i], t.sphere[j], rel[0], rel[1], rel[2]});
      }
  EXPECT_EQ(static_cast<long>(edges.size()), static_cast<long>(p.x.size() + tri.tets.size()));
}

// A face-centred cubic lattice (co-spherical centres whose split into tetrahedra differs between a
// cell and its periodic image): refused with a message naming the degeneracy when the jitter is 0;
// with a jitter, built from moved centres, tiling the cell, with the moved positions reported.
TEST(Triangulation, FaceCentredLatticeIsRefusedClearlyOrMovedByTheJitter) {
  const double step = 1e-3, r = 0.3e-3;
  const Vec3 basis[4] = {{0.25, 0.25, 0.25}, {0.75, 0.75, 0.25}, {0.75, 0.25, 0.75}, {0.25, 0.75, 0.75}};
  std::vector<Vec3> x;
  std::vector<double> rad;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        for (const Vec3& b : basis) x.push_back((Vec3(i, j, k) + b) * step), rad.push_back(r);
  const Vec3 L(3 * step, 3 * step, 3 * step);
  try {
    triangulate_periodic(x, rad, L, 1.0, 0.0);
    FAIL() << "the lattice was triangulated without a jitter (then this test no longer exercises the retry)";
  } catch (const RuntimeFailure& e) {
    EXPECT_NE(std::string(e.what()).find("degenerate"), std::string::npos) << e.what();
  }
  const PeriodicTriangulation tri = triangulate_periodic(x, rad, L, 1.0, 1e-9);
  EXPECT_TRUE(tri.degeneracy_moved);
  check_structure(tri);
  double v = 0, moved = 0;
  for (const PeriodicTet& t : tri.tets) v += std::abs(tet_volume(tri, t));
  EXPECT_NEAR(v, L.prod(), 1e-9 * L.prod());
  for (size_t i = 0; i < x.size(); ++i) moved = std::max(moved, (tri.position[i] - x[i]).cwiseAbs().maxCoeff());
  EXPECT_GT(moved, 0.0);
  EXPECT_LE(moved, 1e-9 * r * (1 + 1e-12));
  EXPECT_THROW(triangulate_periodic(x, rad, L, 1.0, -1.0), InputError);
}

TEST(Triangulation, TranslationGivesTheSameTetrahedra) {
  Packing p = dense(400, 22);
  PeriodicTriangulation a = triangulate_periodic(p.x, p.r, p.L, 1.0);
  std::vector<Vec3> y = p.x;
  for (Vec3& v : y) {
    v += Vec3(0.41 * p.L[0], 0.77 * p.L[1], -0.29 * p.L[2]);
    for (int d = 0; d < 3; ++d) v[d] -= std::floor(v[d] / p.L[d]) * p.L[d];
  }
  PeriodicTriangulation b = triangulate_periodic(y, p.r, p.L, 1.0);
  ASSERT_EQ(a.tets.size(), b.tets.size());
  // Relative shifts change with the wrapping, so compare sphere quadruples only.
  auto quads = [](const PeriodicTriangulation& t) {
    std::multiset<std::array<int, 4>> s;
    for (const PeriodicTet& q : t.tets) {
      std::array<int, 4> v = q.sphere;
      std::sort(v.begin(), v.end());
      s.insert(v);
    }
    return s;
  };
  EXPECT_EQ(quads(a), quads(b));
}

TEST(Triangulation, TooSmallMarginIsGrownAndStillCorrect) {
  Packing p = dense(300, 23);
  PeriodicTriangulation tri = triangulate_periodic(p.x, p.r, p.L, 0.06);
  EXPECT_GT(tri.margin_retries, 0);
  check_structure(tri);
  check_empty_orthospheres(tri);
  PeriodicTriangulation ref = triangulate_periodic(p.x, p.r, p.L, 2.0);
  EXPECT_EQ(canonical(tri), canonical(ref));
}

TEST(Triangulation, SmallOrthorhombicCell) {
  // Only a couple of diameters per axis: images of a sphere meet in one tetrahedron.
  Packing p = dense(24, 24, 0.45);
  Vec3 s(1.0, 1.4, 0.7);
  for (Vec3& v : p.x) v = v.cwiseProduct(s);
  p.L = p.L.cwiseProduct(s);
  PeriodicTriangulation tri = triangulate_periodic(p.x, p.r, p.L, 1.0);
  check_structure(tri);
  check_empty_orthospheres(tri);
}

TEST(Triangulation, PolydisperseWithHiddenSphere) {
  Packing p = dense(500, 25, 0.5, 0.2e-3, 1.5e-3);
  // A tiny sphere near the centre of a big one: its power cell would start beyond 5 big radii.
  p.x.push_back(p.x[3] + Vec3(0, 0.1 * p.r[3], 0));
  p.r.push_back(0.05 * p.r[3]);
  PeriodicTriangulation tri = triangulate_periodic(p.x, p.r, p.L, 1.0);
  EXPECT_GE(tri.hidden_spheres, 1);
  EXPECT_EQ(tri.hidden.back(), 1);
  for (const PeriodicTet& t : tri.tets)
    for (int k = 0; k < 4; ++k) ASSERT_EQ(tri.hidden[t.sphere[k]], 0);
  check_structure(tri);
  check_empty_orthospheres(tri);
}

TEST(Triangulation, PositionsOutsideTheCellAreWrapped) {
  Packing p = dense(200, 26);
  PeriodicTriangulation a = triangulate_periodic(p.x, p.r, p.L, 1.0);
  std::vector<Vec3> y = p.x;
  for (size_t i = 0; i < y.size(); ++i) y[i] += Vec3((i % 3) - 1.0, 2.0 * (i % 2), -3.0).cwiseProduct(p.L);
  PeriodicTriangulation b = triangulate_periodic(y, p.r, p.L, 1.0);
  EXPECT_EQ(a.tets.size(), b.tets.size());
  check_structure(b);
}

TEST(Triangulation, RejectsBadInput) {
  Packing p = dense(20, 27);
  std::vector<double> r = p.r;
  r[2] = -1;
  EXPECT_ANY_THROW(triangulate_periodic(p.x, r, p.L, 1.0));
  EXPECT_ANY_THROW(triangulate_periodic(p.x, p.r, Vec3(1, 0, 1), 1.0));
  std::vector<Vec3> x3(p.x.begin(), p.x.begin() + 3);
  std::vector<double> r3(p.r.begin(), p.r.begin() + 3);
  EXPECT_ANY_THROW(triangulate_periodic(x3, r3, p.L, 1.0));
}

TEST(PoreNetwork, GeometryIdentities) {
  Packing p = dense(500, 28);
  const PeriodicTriangulation tri = triangulate_periodic(p.x, p.r, p.L, 1.0);
  PoreNetwork net = build_pore_network(tri, NetworkOptions{}, 1.0, 1e-3);
  // Each tetrahedron has 4 facets, each throat is shared by 2: throats = 2 pores.
  EXPECT_EQ(net.throats.size(), 2 * net.pores.size());
  ASSERT_EQ(net.throat_details.size(), net.throats.size());
  double vt = 0, vv = 0, vs = 0;
  for (const PeriodicTet& t : tri.tets) vt += std::abs(tet_volume(tri, t));
  for (const Pore& q : net.pores) vv += q.void_volume;
  for (double r : p.r) vs += 4.0 / 3.0 * M_PI * r * r * r;
  EXPECT_NEAR(vt, p.L.prod(), 1e-10 * vt);
  // Sum of pore void volumes = cell volume - solid volume (up to overlaps of the relaxed packing).
  EXPECT_NEAR(vv, p.L.prod() - vs, 0.01 * (p.L.prod() - vs));
  for (size_t k = 0; k < net.throats.size(); ++k) {
    const Throat& th = net.throats[k];
    const ThroatDetail& d = net.throat_details[k];
    double sa = th.solid_area[0] + th.solid_area[1] + th.solid_area[2];
    ASSERT_NEAR(sa + d.fluid_area, d.area, 1e-12 * d.area);
    ASSERT_GT(d.fluid_area, 0);
    // the drag shares sum to 1: the drag areas to the fluid area
    ASSERT_NEAR(th.drag_area[0] + th.drag_area[1] + th.drag_area[2], d.fluid_area, 1e-12 * d.fluid_area);
    ASSERT_NEAR(th.normal.norm(), 1.0, 1e-12);
    ASSERT_GT(d.length, 0);
    ASSERT_GT(d.conductance, 0);
    ASSERT_GE(d.conductance, net.conductance_min);
    ASSERT_LE(d.conductance, net.conductance_max);
    ASSERT_EQ(th.transmissibility, d.conductance / d.length);
    ASSERT_GT(d.hydraulic_radius, 0);
    ASSERT_GE(d.constriction_radius, 0);
  }
  // without the details the throats are the same and nothing else is kept
  NetworkOptions lean;
  lean.details = false;
  PoreNetwork net2 = build_pore_network(tri, lean, 1.0, 1e-3);
  EXPECT_TRUE(net2.throat_details.empty());
  ASSERT_EQ(net2.throats.size(), net.throats.size());
  for (size_t k = 0; k < net.throats.size(); ++k) {
    ASSERT_EQ(net2.throats[k].transmissibility, net.throats[k].transmissibility);
    ASSERT_EQ(net2.throats[k].drag_area, net.throats[k].drag_area);
  }
}

TEST(PoreNetwork, SolidAngleAndDiskArea) {
  // Octant: the solid angle of the three axes' triangle seen from the origin is 4 pi / 8.
  EXPECT_NEAR(solid_angle(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)), M_PI / 2, 1e-14);
  // Disk fully inside the wedge: sector 1/2 r^2 theta (right angle at the origin).
  Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  EXPECT_NEAR(disk_triangle_area(a, b, c, 0.3), 0.5 * 0.09 * M_PI / 2, 1e-14);
  // Disk covering the whole triangle: the triangle's area.
  EXPECT_NEAR(disk_triangle_area(a, b, c, 5.0), 0.5, 1e-14);
  // Past the opposite edge: compare with a fine quadrature of the indicator.
  double r = 0.85, sum = 0;
  const int m = 2000;
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m - i; ++j) {
      double x = (i + 0.5) / m, y = (j + 0.5) / m;
      if (x + y < 1 && x * x + y * y < r * r) sum += 1.0;
    }
  EXPECT_NEAR(disk_triangle_area(a, b, c, r), sum / (double(m) * m), 2e-3);
}
