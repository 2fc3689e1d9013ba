// Constriction sizes (flow/transport layer, lib/MODEL.md §4.3).
//
// The constriction radius of a facet (three spheres with centres c_k and radii r_k) is the radius of
// the largest circle of the facet plane whose centre lies in the triangle (c_0, c_1, c_2) and which
// does not intersect the three great circles (the spheres' sections by that plane):
//   r_c = max over p in the triangle of min_k (|p - c_k| - r_k), and 0 if that is negative.
// When the optimum is inside the triangle (the usual case) this is the circle tangent externally to
// the three great circles (Apollonius problem); three touching equal spheres of radius r give
// (2/sqrt(3) - 1) r. Otherwise the optimum lies on an edge (a gap between two circles). The maximum
// is found exactly from the finite set of candidates: Apollonius points, points of the edges where
// two of the distance functions are equal, and the vertices.
#pragma once
#include <vector>

#include "triangulation.h"
#include "vec3.h"

namespace suff {

// exhaustive: evaluate every candidate even when an open Apollonius point lies inside the triangle
// (which is then the maximum; the default stops there).
double constriction_radius(const Vec3 c[3], const double r[3], bool exhaustive = false);

// Constriction radius of the facet of real tetrahedron `tet` opposite its vertex `facet`.
double facet_constriction_radius(const PeriodicTriangulation& tri, int tet, int facet);

// Constriction radius of every facet of the periodic regular triangulation of the given spheres
// (each periodic facet once; e.g. the coarse fraction only). margin_factor as in triangulate_periodic.
std::vector<double> constriction_radii(const std::vector<Vec3>& position, const std::vector<double>& radius,
                                       const Vec3& cell_edges, double margin_factor = 1.0);

// Size below which `fraction` of the values lie, by number (e.g. Dc35: fraction 0.35 of the
// constriction sizes). Linear interpolation between order statistics: with s sorted ascending
// and h = fraction * (n - 1), the result is s[floor h] + (h - floor h) (s[floor h + 1] - s[floor h])
// (Hyndman-Fan type 7, the default of R and NumPy). fraction in [0, 1]; throws InputError if empty.
double percentile_by_number(std::vector<double> sizes, double fraction);

}  // namespace suff
