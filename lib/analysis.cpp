#include "analysis.h"

#include <cmath>
#include <limits>
#include <sstream>

#include "errors.h"

namespace suff {

double scalar_or(const State& s, const std::string& name, double fallback) {
  auto it = s.scalars.find(name);
  return it == s.scalars.end() ? fallback : it->second;
}

std::vector<ParticleContactSummary> contact_summaries(const State& s) {
  const size_t n = s.particles.size();
  std::vector<ParticleContactSummary> r(n);
  const auto& C = s.contacts;
  if (C.normal_force.size() != C.size()) throw InputError("state has no /contacts/normal_force");
  std::vector<double> sum_mag(n, 0.0);
  for (size_t c = 0; c < C.size(); ++c) {
    const Vec3 f = C.normal_force[c] + C.shear_force[c];
    const double m = f.norm();
    r[C.i1[c]].force_sum += f;
    r[C.i2[c]].force_sum -= f;
    sum_mag[C.i1[c]] += m;
    sum_mag[C.i2[c]] += m;
    ++r[C.i1[c]].contact_count;
    ++r[C.i2[c]].contact_count;
  }
  for (size_t i = 0; i < n; ++i)
    if (r[i].contact_count) r[i].mean_force = sum_mag[i] / r[i].contact_count;
  return r;
}

std::vector<double> detachment_ratio(const State& s) {
  auto c = contact_summaries(s);
  const auto& ff = s.particles.fluid_force;
  std::vector<double> q(c.size());
  for (size_t i = 0; i < c.size(); ++i) {
    Vec3 f = ff.size() == c.size() ? ff[i] : Vec3::Zero();
    double u = (c[i].force_sum + f).norm();
    if (c[i].contact_count == 0)
      q[i] = f.squaredNorm() > 0 ? std::numeric_limits<double>::infinity() : 0.0;
    else
      q[i] = c[i].mean_force > 0 ? u / c[i].mean_force : std::numeric_limits<double>::infinity();
  }
  return q;
}

ExtractionRow extraction_row(const State& s) {
  const double m0 = scalar_or(s, "fines_mass_initial", 0);
  if (!(m0 > 0)) throw InputError("state has no /observables/fines_mass_initial (not made by pack)");
  ExtractionRow r;
  r.gradient = scalar_or(s, "gradient", 0);
  r.step = static_cast<int>(scalar_or(s, "extraction_step", 0));
  r.repetition = static_cast<int>(scalar_or(s, "extraction_repetition", 0));
  r.detached_ratio = scalar_or(s, "detached_mass", 0) / m0;
  r.eroded_ratio_step = scalar_or(s, "eroded_mass_step", 0) / m0;
  r.eroded_active_ratio_step = scalar_or(s, "eroded_active_mass_step", 0) / m0;
  double cm = 0, cma = 0;
  for (const auto& e : s.erosion) {
    cm += e.mass;
    if (e.active) cma += e.mass;
  }
  r.eroded_ratio = cm / m0;
  r.eroded_active_ratio = cma / m0;
  r.porosity = s.compute_porosity();
  const double v0 = scalar_or(s, "erosion_reference_volume", s.cell.volume());
  r.volumetric_strain = 1 - s.cell.volume() / v0;
  r.dc_controlling = scalar_or(s, "dc_controlling", 0);
  r.permeability = scalar_or(s, "permeability", 0);
  r.cycles = static_cast<int64_t>(scalar_or(s, "detach_cycles", 0) + scalar_or(s, "relax_cycles", 0));
  r.eroded_count_step = static_cast<int64_t>(scalar_or(s, "eroded_count_step", 0));
  return r;
}

std::string extraction_table_csv(const std::vector<ExtractionRow>& rows) {
  std::ostringstream o;
  o.precision(10);
  o << "step,gradient,repetition,Md_over_M0,Me_step_over_M0,Mea_step_over_M0,Md_cum_over_M0,Me_cum_over_M0,"
       "Mea_cum_over_M0,eroded_count,porosity,volumetric_strain,Dc_m,permeability_m2,cycles\n";
  double md_cum = 0;
  for (const auto& r : rows) {
    md_cum += r.detached_ratio;
    o << r.step << "," << r.gradient << "," << r.repetition << "," << r.detached_ratio << "," << r.eroded_ratio_step
      << "," << r.eroded_active_ratio_step << "," << md_cum << "," << r.eroded_ratio << "," << r.eroded_active_ratio
      << "," << r.eroded_count_step << "," << r.porosity << "," << r.volumetric_strain << "," << r.dc_controlling << ","
      << r.permeability << "," << r.cycles << "\n";
  }
  return o.str();
}

std::vector<int> contacts_per_particle(const State& s) {
  std::vector<int> z(s.particles.size(), 0);
  for (size_t c = 0; c < s.contacts.size(); ++c) {
    ++z[s.contacts.i1[c]];
    ++z[s.contacts.i2[c]];
  }
  return z;
}

double mechanical_coordination(const std::vector<int>& z) {
  long long two_nc = 0, n0 = 0, n1 = 0;
  for (int k : z) {
    two_nc += k;
    if (k == 0) ++n0;
    if (k == 1) ++n1;
  }
  long long den = static_cast<long long>(z.size()) - n0 - n1;
  return den > 0 ? double(two_nc - n1) / double(den) : 0.0;
}

}  // namespace suff
