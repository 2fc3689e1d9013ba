// Pore network of the PFV method (flow layer): pores = real tetrahedra of the periodic regular
// triangulation, throats = their shared facets, each throat stored once. All throat geometry is
// computed once here and reused for conductances, fluid forces and constriction sizes.
// Throats are the facets of lib/periodic_facets.h; a throat's constriction radius comes from
// lib/constriction.h (which does not depend on this header).
//
// Geometry (lib/MODEL.md §3):
// - pore centre c_i = power centre of the tetrahedron (in the frame of the real tetrahedron, whose
//   vertex barycentre lies in [0, L)^3; c_i itself may lie slightly outside);
// - throat length l = |c_i - c_j'| (c_j' = centre of the neighbour image), raised to at least
//   min_throat_length x (mean radius of the facet's three spheres);
// - solid area of sphere k on the facet = exact area of (disk of radius R_k centred at vertex k) ∩
//   (facet triangle): the sector 1/2 R_k^2 theta_k minus what lies past the opposite edge (the
//   "correction where a circle reaches past the opposite edge"). Overlap of two disks with each other
//   is not subtracted (it is second order for slightly overlapping spheres). Fluid area
//   A_f = A_tri - sum of solid areas, but at least min_fluid_area_fraction x A_tri; when that floor
//   applies the solid areas are scaled down so that always solid + fluid = A_tri exactly (this is
//   what makes the total fluid force exact);
// - hydraulic radius R_h = void volume / solid surface of the double cone (facet + both pore centres):
//   with Omega_k the solid angle at vertex k of the sub-tetrahedron (c, v1, v2, v3) on each side,
//   solid surface = sum R_k^2 Omega_k, solid volume = sum R_k^3 Omega_k / 3, void = |sub-tet volumes|
//   - solid volume (at least 1e-3 of the double-cone volume). When both pore centres lie on the facet
//   plane (co-spherical vertices: double cone of zero volume) R_h = sqrt(A_f / pi) / 2, the value of a
//   circular duct of the same fluid area, and the drag is shared in proportion to R_k^2;
// - conductance g = kappa A_f R_h^2 / (2 mu) (m^4 / (Pa s)), flux q = g (p_i - p_j') / l (m^3/s);
// - viscous drag share of sphere k = its solid surface R_k^2 (Omega_k^i + Omega_k^j) / total; the throat
//   keeps drag_area_k = share_k x A_f, the part of the fluid area whose drag sphere k takes.
// A throat keeps what the solve and the forces need (104 bytes; a network holds about 12.8 throats
// per sphere, so at 100,000 spheres the throats are the largest part of a flow job's peak memory).
// The diagnostics (conductance and length apart, triangle area, fluid area, hydraulic radius,
// constriction radius) are kept beside them only on request (NetworkOptions::details: the flow
// stage's export_network, the tests).
#pragma once
#include <array>
#include <vector>

#include "triangulation.h"
#include "vec3.h"

namespace suff {

struct Pore {
  Vec3 centre;               // power centre (m)
  double void_volume = 0;    // tet volume minus the sphere sectors at its vertices (m^3), >= 0
  double inscribed_radius = 0;  // min over its 4 spheres of |centre - x_k| - R_k (m; < 0 if the centre is in a sphere)
  double pressure = 0;       // full pressure (periodic part + grad p . x) at this real pore (Pa)
};

struct Throat {
  std::array<int, 2> pore;            // pore[1] is taken at its image translated by shift * L
  // whole periods (0 or 1 in magnitude except in cells a few spheres wide; build_pore_network
  // refuses beyond 127), in 8 bits
  Eigen::Matrix<int8_t, 3, 1> shift{0, 0, 0};
  std::array<int, 3> sphere;          // the facet's spheres
  Vec3 normal{0, 0, 0};               // unit normal from pore[0] into pore[1]
  std::array<double, 3> solid_area;   // m^2, sum = triangle area - fluid area
  std::array<double, 3> drag_area;    // m^2: drag share x fluid area (the shares sum to 1)
  double transmissibility = 0;        // g / l (m^3 / (Pa s)): the flux is q = (g / l) (p_i - p_j')
};

// What a throat's geometry gives besides the solve and the forces (NetworkOptions::details).
struct ThroatDetail {
  double conductance = 0;             // g (m^4 / (Pa s))
  double length = 0;                  // l (m), after the guard
  double area = 0;                    // triangle area (m^2)
  double fluid_area = 0;              // m^2
  double hydraulic_radius = 0;        // m
  double constriction_radius = 0;     // m (0 if closed)
};

struct NetworkOptions {
  double image_margin = 1.0;             // initial image margin in units of the largest diameter
  double degeneracy_jitter = 1e-9;       // x largest radius (triangulate_periodic)
  double min_throat_length = 1e-3;       // x mean facet radius
  double min_fluid_area_fraction = 0.01; // x triangle area
  // Throat conductance model (lib/MODEL.md §3.5). hydraulic_radius applies the orifice too when
  // orifice_weight > 0 (the option's behaviour before conductance_model existed).
  enum class Conductance { hydraulic_radius, orifice, constriction };
  Conductance conductance_model = Conductance::constriction;
  double orifice_weight = 0;             // beta: Sampson orifice in series (0 = hydraulic radius alone)
  double constriction_scale = 0.495;     // C of the constriction model
  double constriction_weight = 0.6;      // w_c: exponent share of the constriction radius
  double pore_weight = 0.15;             // w_p: exponent share of the larger pore's inscribed radius
  double min_radius_fraction = 0.01;     // floor on r_c and r_p, x mean facet radius
  bool details = true;                   // keep every throat's ThroatDetail (with its constriction radius)
};

struct PoreNetwork {
  std::vector<Pore> pores;
  std::vector<Throat> throats;
  std::vector<ThroatDetail> throat_details;  // one per throat when NetworkOptions::details, else empty
  int spheres = 0;
  int hidden_spheres = 0;
  std::vector<char> hidden;  // per sphere
  Vec3 edges{1, 1, 1};
  double margin = 0;         // image margin used (m)
  int margin_retries = 0;
  bool degeneracy_moved = false;  // triangulated from centres moved by the degeneracy jitter
  int inserted_points = 0;   // real + image points in the triangulation
  int guarded_lengths = 0;   // throats whose length was raised to the floor
  int clamped_fluid_areas = 0;
  double conductance_min = 0, conductance_max = 0;  // over the throats (m^4 / (Pa s))
  double triangulate_seconds = 0, geometry_seconds = 0;
  double insert_seconds = 0, classify_seconds = 0;  // parts of triangulate_seconds
};

// Triangulate and compute every pore's and throat's geometry (conductance with kappa / mu).
PoreNetwork build_pore_network(const std::vector<Vec3>& position, const std::vector<double>& radius,
                               const Vec3& cell_edges, const NetworkOptions& opt, double kappa, double viscosity);
// Geometry from an existing triangulation.
PoreNetwork build_pore_network(const PeriodicTriangulation& tri, const NetworkOptions& opt, double kappa,
                               double viscosity);

// Solid angle subtended at `apex` by the triangle (a, b, c), in [0, 2 pi).
double solid_angle(const Vec3& apex, const Vec3& a, const Vec3& b, const Vec3& c);
// Area of (disk of radius r centred at a) ∩ triangle (a, b, c).
double disk_triangle_area(const Vec3& a, const Vec3& b, const Vec3& c, double r);

}  // namespace suff
