#include "pore_network.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "constriction.h"
#include "errors.h"
#include "periodic_facets.h"

namespace suff {
namespace {

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

double solid_angle(const Vec3& apex, const Vec3& A, const Vec3& B, const Vec3& C) {
  // Van Oosterom & Strackee: tan(Omega/2) = |a.(b x c)| / (abc + (a.b)c + (a.c)b + (b.c)a).
  Vec3 a = A - apex, b = B - apex, c = C - apex;
  double la = a.norm(), lb = b.norm(), lc = c.norm();
  double num = std::abs(a.dot(b.cross(c)));
  double den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
  double om = 2.0 * std::atan2(num, den);
  if (om < 0) om += 2.0 * M_PI;
  return om;
}

double disk_triangle_area(const Vec3& a, const Vec3& b, const Vec3& c, double r) {
  // In polar coordinates around a: area = int_{psi1}^{psi2} 1/2 min(r, h / cos psi)^2 dpsi, psi measured
  // from the foot of the perpendicular from a onto line bc (h = distance from a to that line).
  Vec3 bc = c - b;
  double lbc = bc.norm();
  if (!(lbc > 0)) return 0.0;
  Vec3 u = bc / lbc;
  double tb = -(a - b).dot(u);
  double h = ((a - b) - (-tb) * u).norm();
  if (!(h > 0)) return 0.0;
  double tc = tb + lbc;
  double p1 = std::atan(tb / h), p2 = std::atan(tc / h);
  if (r <= h) return 0.5 * r * r * (p2 - p1);
  double al = std::acos(h / r);
  double lo = std::max(p1, -al), hi = std::min(p2, al);
  double inner = 0, inner_angle = 0;
  if (hi > lo) {
    inner = 0.5 * h * h * (std::tan(hi) - std::tan(lo));
    inner_angle = hi - lo;
  }
  return inner + 0.5 * r * r * ((p2 - p1) - inner_angle);
}

namespace {

// Centre, volume and void volume of every pore (real tetrahedron).
void pore_geometry(const PeriodicTriangulation& tri, std::vector<Pore>& pores) {
  const int nt = static_cast<int>(tri.tets.size());
  pores.resize(nt);

#pragma omp parallel for schedule(static)
  for (int t = 0; t < nt; ++t) {
    const PeriodicTet& T = tri.tets[t];
    Vec3 x[4];
    double w[4], R[4];
    for (int k = 0; k < 4; ++k) {
      x[k] = tri.vertex(T, k);
      R[k] = tri.radius[T.sphere[k]];
      w[k] = R[k] * R[k];
    }
    Pore& P = pores[t];
    P.centre = power_centre_of(x, w);
    const double tet_volume = std::abs((x[1] - x[0]).dot((x[2] - x[0]).cross(x[3] - x[0]))) / 6.0;
    double solid = 0;
    for (int k = 0; k < 4; ++k)
      solid += R[k] * R[k] * R[k] * solid_angle(x[k], x[(k + 1) % 4], x[(k + 2) % 4], x[(k + 3) % 4]) / 3.0;
    P.void_volume = std::max(0.0, tet_volume - solid);
    double rin = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 4; ++k) rin = std::min(rin, (P.centre - x[k]).norm() - R[k]);
    P.inscribed_radius = rin;
  }
}

}  // namespace

PoreNetwork build_pore_network(const std::vector<Vec3>& position, const std::vector<double>& radius,
                               const Vec3& cell_edges, const NetworkOptions& opt, double kappa, double viscosity) {
  double t0 = now_seconds();
  PeriodicTriangulation tri = triangulate_periodic(position, radius, cell_edges, opt.image_margin, opt.degeneracy_jitter);
  double t1 = now_seconds();
  PoreNetwork net = build_pore_network(tri, opt, kappa, viscosity);
  net.triangulate_seconds = t1 - t0;
  return net;
}

PoreNetwork build_pore_network(const PeriodicTriangulation& tri, const NetworkOptions& opt, double kappa,
                               double viscosity) {
  if (!(viscosity > 0)) throw InputError("build_pore_network: viscosity must be positive");
  if (!(kappa > 0)) throw InputError("build_pore_network: permeability factor must be positive");
  double t0 = now_seconds();
  PoreNetwork net;
  const Vec3 L = tri.edges;
  net.edges = L;
  net.spheres = static_cast<int>(tri.position.size());
  net.hidden = tri.hidden;
  net.hidden_spheres = tri.hidden_spheres;
  net.margin = tri.margin;
  net.margin_retries = tri.margin_retries;
  net.degeneracy_moved = tri.degeneracy_moved;
  net.insert_seconds = tri.insert_seconds;
  net.inserted_points = tri.inserted_points;
  net.classify_seconds = tri.classify_seconds;
  pore_geometry(tri, net.pores);

  const std::vector<std::pair<int, int>> owned = owned_facets(tri);
  const int nth = static_cast<int>(owned.size());
  net.throats.resize(nth);
  if (opt.details) net.throat_details.resize(nth);
  const double cond_factor = kappa / (2.0 * viscosity);
  int guarded = 0, clamped = 0;
  double gmin = std::numeric_limits<double>::infinity(), gmax = 0;

  for (int q = 0; q < nth; ++q)
    if (tri.tets[owned[q].first].neighbour_shift[owned[q].second].cwiseAbs().maxCoeff() > 127)
      throw RuntimeFailure("build_pore_network: a throat crosses more than 127 periods of the cell");
#pragma omp parallel for schedule(static) reduction(+ : guarded, clamped) reduction(min : gmin) reduction(max : gmax)
  for (int q = 0; q < nth; ++q) {
    const int t = owned[q].first, f = owned[q].second;
    const PeriodicTet& T = tri.tets[t];
    Throat& th = net.throats[q];
    th.pore = {t, T.neighbour[f]};
    th.shift = T.neighbour_shift[f].cast<int8_t>();
    Vec3 v[3];
    double R[3];
    for (int s = 0, k = 0; s < 4; ++s) {
      if (s == f) continue;
      th.sphere[k] = T.sphere[s];
      v[k] = tri.vertex(T, s);
      R[k] = tri.radius[T.sphere[s]];
      ++k;
    }
    const Vec3 xf = tri.vertex(T, f);
    Vec3 n = (v[1] - v[0]).cross(v[2] - v[0]);
    double n2 = n.norm();
    const double area = 0.5 * n2;
    if (n2 > 0) n /= n2;
    if (n.dot(xf - v[0]) > 0) n = -n;  // outward of pore[0], i.e. into pore[1]
    th.normal = n;

    const Vec3 ci = net.pores[t].centre;
    const Vec3 cj = net.pores[th.pore[1]].centre + th.shift.cast<double>().cwiseProduct(L);
    const double rmean = (R[0] + R[1] + R[2]) / 3.0;
    double len = (ci - cj).norm();
    const double lmin = opt.min_throat_length * rmean;
    if (!(len >= lmin)) {
      len = lmin;
      ++guarded;
    }

    // Solid and fluid areas.
    double solid = 0;
    for (int k = 0; k < 3; ++k) {
      th.solid_area[k] = disk_triangle_area(v[k], v[(k + 1) % 3], v[(k + 2) % 3], R[k]);
      solid += th.solid_area[k];
    }
    double af = area - solid;
    const double afmin = opt.min_fluid_area_fraction * area;
    if (!(af >= afmin)) {
      af = afmin;
      ++clamped;
      double scale = solid > 0 ? (area - af) / solid : 0.0;
      for (int k = 0; k < 3; ++k) th.solid_area[k] *= scale;
    }

    // Hydraulic radius over the double cone.
    double surf[3] = {0, 0, 0};
    double cone_volume = 0, solid_volume = 0;
    for (const Vec3* c : {&ci, &cj}) {
      cone_volume += std::abs((v[1] - v[0]).dot((v[2] - v[0]).cross(*c - v[0]))) / 6.0;
      for (int k = 0; k < 3; ++k) {
        double om = solid_angle(v[k], *c, v[(k + 1) % 3], v[(k + 2) % 3]);
        surf[k] += R[k] * R[k] * om;
        solid_volume += R[k] * R[k] * R[k] * om / 3.0;
      }
    }
    double stot = surf[0] + surf[1] + surf[2];
    double rh;
    if (stot > 0 && cone_volume > 1e-9 * area * rmean) {
      double vvoid = std::max(cone_volume - solid_volume, 1e-3 * cone_volume);
      rh = vvoid / stot;
      for (int k = 0; k < 3; ++k) th.drag_area[k] = surf[k] / stot * af;
    } else {
      // Both pore centres on the facet plane (co-spherical vertices): duct of circular section.
      rh = 0.5 * std::sqrt(af / M_PI);
      double r2 = R[0] * R[0] + R[1] * R[1] + R[2] * R[2];
      for (int k = 0; k < 3; ++k) th.drag_area[k] = R[k] * R[k] / r2 * af;
    }
    using Model = NetworkOptions::Conductance;
    const bool want_rc = opt.details || opt.conductance_model == Model::constriction;
    const double rc = want_rc ? constriction_radius(v, R) : 0.0;
    double g;
    if (opt.conductance_model == Model::constriction) {
      // The resistance of the pore-to-pore passage is set mostly by its neck (the constriction radius r_c,
      // which the double cone's mean R_h overstates in open packings: the wide gaps between spheres that do
      // not touch enlarge the void volume without carrying much flow), widened by the larger of the two
      // pores it opens into (r_p); R_h keeps a share. R^2 = R_h^(2 w_h) r_c^(2 w_c) r_p^(2 w_p), w_h + w_c
      // + w_p = 1 (a weighted geometric mean of the three radii), g = C A_f R^2 / (2 mu).
      const double floor_r = opt.min_radius_fraction * rmean;
      const double rp = std::max({net.pores[t].inscribed_radius, net.pores[th.pore[1]].inscribed_radius, floor_r});
      const double wh = 1.0 - opt.constriction_weight - opt.pore_weight;
      g = cond_factor * opt.constriction_scale * af * std::pow(rh, 2.0 * wh) *
          std::pow(std::max(rc, floor_r), 2.0 * opt.constriction_weight) * std::pow(rp, 2.0 * opt.pore_weight);
    } else {
      g = cond_factor * af * rh * rh;
    }
    if (opt.conductance_model != Model::constriction && opt.orifice_weight > 0) {
      // The throat's short, wide passage resists more than a duct of its hydraulic radius: a Sampson
      // orifice (a hole of radius a in a thin wall, flux a^3 dp / (3 mu)) in series with the
      // Poiseuille duct (flux A_f R_h^2 dp / (2 mu l)); their ratio is 3 pi R_h^2 / (2 l a).
      const double a = std::sqrt(af / M_PI);
      g /= 1.0 + opt.orifice_weight * 3.0 * M_PI * rh * rh / (2.0 * len * a);
    }
    th.transmissibility = g / len;
    gmin = std::min(gmin, g);
    gmax = std::max(gmax, g);
    if (opt.details) net.throat_details[q] = ThroatDetail{g, len, area, af, rh, rc};
  }
  net.guarded_lengths = guarded;
  net.clamped_fluid_areas = clamped;
  net.conductance_min = gmin;
  net.conductance_max = gmax;
  net.geometry_seconds = now_seconds() - t0;
  return net;
}

}  // namespace suff
