// The periodic orthorhombic cell (core). Edges L=(Lx,Ly,Lz) in m; it deforms homogeneously with a
// diagonal velocity gradient `strain_rate` (1/s, positive = extension). `strain` is the cumulative
// logarithmic strain ln(L/L_ref) per axis since the lineage's reference (set by `pack`),
// positive = extension. Positions of particles are kept wrapped in [0, L) per axis.
#pragma once
#include "vec3.h"

namespace suff {

struct Cell {
  Vec3 edges{1, 1, 1};             // m
  Vec3 reference_edges{1, 1, 1};   // m, edges when strain was zero
  Vec3 strain{0, 0, 0};            // ln(L / L_ref), per axis
  Vec3 strain_rate{0, 0, 0};       // 1/s, current diagonal velocity gradient

  double volume() const { return edges.prod(); }
  // Wrap x into [0, L); returns the number of periods removed per axis in `shift` if given
  // (x_original = x_wrapped + shift * L).
  Vec3 wrap(const Vec3& x, Int3* shift = nullptr) const;
  // Shortest periodic image of the separation d (minimum image), writing the shift applied.
  Vec3 minimum_image(const Vec3& d, Int3* shift = nullptr) const;
  // Volumetric strain since reference, compression positive: 1 - V/V_ref.
  double volumetric_strain() const;
};

}  // namespace suff
