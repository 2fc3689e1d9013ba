// Contact law pieces (dem layer), each small and testable by hand: stiffnesses, normal force,
// rotation of history into the new contact plane, incremental tangential force with Coulomb cap,
// incremental rolling moment with its cap. lib/MODEL.md §1. Sign conventions: see dem.h.
#pragma once
#include <Eigen/Geometry>
#include <cmath>

#include "vec3.h"

namespace suff {

struct ContactStiffness {
  double kn, ks, kr, ktw;
};

// Ktw = alpha_tw Ks R1 R2 with Ks = ks_over_kn Kn (the engine computes it per contact rather than
// storing it, so this is the one place of the formula).
inline double twisting_stiffness(double alpha_tw, double ks_over_kn, double kn, double r1, double r2) {
  return alpha_tw * ks_over_kn * kn * r1 * r2;
}

// Kn = 2 E R1 R2/(R1+R2), Ks = ratio Kn, Kr = alpha_r Ks R1 R2, Ktw = alpha_tw Ks R1 R2.
inline ContactStiffness contact_stiffness(double r1, double r2, double young, double ks_over_kn,
                                          double alpha_r, double alpha_tw = 0) {
  ContactStiffness k;
  k.kn = 2.0 * young * r1 * r2 / (r1 + r2);
  k.ks = ks_over_kn * k.kn;
  k.kr = alpha_r * k.ks * r1 * r2;
  k.ktw = twisting_stiffness(alpha_tw, ks_over_kn, k.kn, r1, r2);
  return k;
}

// Magnitude of the normal force, compression positive: Kn * dn (negative dn gives tension, only
// used for bonded contacts with cohesion).
inline double normal_force(double kn, double overlap) { return kn * overlap; }

// Rotate a stored tangential vector into the plane normal to n (unit): project out the normal
// component and restore the original magnitude. The normal turns by a tiny angle per step, so
// the magnitude factor sqrt(|v|^2/|p|^2) = sqrt(1 + x), x = (v.n)^2/|p|^2, is taken from its
// series 1 + x/2 - x^2/8 when x < 1e-4 (relative error < 1e-13), exactly otherwise.
inline Vec3 rotate_into_plane(const Vec3& v, const Vec3& n) {
  const double vn = v.dot(n);
  if (vn == 0) return v;
  const Vec3 p = v - vn * n;
  const double p2 = p.squaredNorm();
  if (p2 == 0) return Vec3::Zero();
  const double x = vn * vn / p2;
  const double f = x < 1e-4 ? 1 + x * (0.5 - 0.125 * x) : std::sqrt(1 + x);
  return p * f;
}

// Scale v down to magnitude cap if it exceeds it (direction kept). Returns true if capped.
inline bool cap_magnitude(Vec3& v, double cap) {
  const double m2 = v.squaredNorm();
  if (m2 <= cap * cap) return false;
  if (cap <= 0) { v.setZero(); return true; }
  v *= cap / std::sqrt(m2);
  return true;
}

// Tangential force on particle 1: rotate the stored fs into the plane of n, add Ks * (tangential
// part of du) where du is the relative displacement of 2's contact point w.r.t. 1's this step,
// then cap at fn_cap * tan_phi (fn_cap >= 0). Returns true when sliding.
inline bool update_shear_force(Vec3& fs, const Vec3& n, const Vec3& du, double ks, double fn_cap,
                               double tan_phi) {
  fs = rotate_into_plane(fs, n);
  const Vec3 dut = du - du.dot(n) * n;
  fs += ks * dut;
  return cap_magnitude(fs, fn_cap * tan_phi);
}

// Rolling moment on particle 1: rotate into the plane of n, add Kr * (part of dw_dt normal to n)
// where dw_dt = (w2 - w1) dt, then cap at fn_cap * eta_r * min(R1, R2). Returns true when capped.
inline bool update_rolling_moment(Vec3& mr, const Vec3& n, const Vec3& dw_dt, double kr,
                                  double fn_cap, double eta_r, double rmin) {
  mr = rotate_into_plane(mr, n);
  const Vec3 dr = dw_dt - dw_dt.dot(n) * n;
  mr += kr * dr;
  return cap_magnitude(mr, fn_cap * eta_r * rmin);
}

// Twisting moment on particle 1 along n (scalar mt, moment mt n): add Ktw (dw_dt . n) where
// dw_dt = (w2 - w1) dt, then cap |mt| at fn_cap * eta_tw * rmin when eta_tw >= 0 (negative: no
// cap). Returns true when capped.
inline bool update_twisting_moment(double& mt, const Vec3& n, const Vec3& dw_dt, double ktw,
                                   double fn_cap, double eta_tw, double rmin) {
  mt += ktw * dw_dt.dot(n);
  if (eta_tw < 0) return false;
  const double cap = fn_cap * eta_tw * rmin;
  if (std::abs(mt) <= cap) return false;
  mt = mt > 0 ? cap : -cap;
  return true;
}

}  // namespace suff
