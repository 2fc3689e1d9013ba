#include "dem.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "dem_engine.h"
#include "errors.h"

namespace suff {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

// ---------------------------------------------------------------- parameters

void DemParams::declare(ConfigSchema& s) {
  const std::string d = "dem";
  s.add(d, "young_modulus", &young_modulus, "Pa", "contact modulus E: Kn = 2 E R1 R2/(R1+R2)", 1.0, 1e15);
  s.add(d, "stiffness_ratio", &stiffness_ratio, "1", "Ks/Kn", 0.0, 10.0);
  s.add(d, "friction_angle", &friction_angle, "deg", "contact friction angle phi_c", 0.0, 89.0);
  s.add(d, "rolling_friction", &rolling_friction, "1",
        "eta_r: rolling moment cap |Mr| <= |Fn| eta_r min(R1,R2)", 0.0, 100.0);
  s.add(d, "rolling_stiffness", &rolling_stiffness, "1", "alpha_r: Kr = alpha_r Ks R1 R2", 0.0, 100.0);
  s.add(d, "twisting_stiffness", &twisting_stiffness, "1",
        "alpha_tw: twisting moment stiffness Ktw = alpha_tw Ks R1 R2 (0 = no twisting moment)", 0.0, 100.0);
  s.add(d, "twisting_friction", &twisting_friction, "1",
        "eta_tw: twisting moment cap |Mt| <= |Fn| eta_tw min(R1,R2); -1 = no cap (elastic)", -1.0, 100.0);
  s.add(d, "density", &density, "kg/m^3", "solid density (masses of new particles)", 1.0, 1e6);
  s.add(d, "local_damping", &local_damping, "1", "Cundall local damping lambda_d", 0.0, 0.99);
  s.add(d, "timestep_safety", &timestep_safety, "1",
        "dt = safety * min_i R_i sqrt(rho_i/E) (P-wave estimate, contact independent)", 1e-4, 10.0);
  s.add(d, "verlet_skin", &verlet_skin, "1", "Verlet skin as a fraction of the mean radius", 0.01, 2.0);
  s.add(d, "max_overlap_ratio", &max_overlap_ratio, "1",
        "blow-up: stop if an overlap exceeds this fraction of min(R1,R2)", 1e-4, 1.0);
  s.add(d, "max_energy_growth", &max_energy_growth, "1",
        "blow-up: stop if kinetic+elastic energy exceeds this factor times (initial energy + work input)",
        1.0, kInf);
  s.add(d, "cohesion", &cohesion, "Pa",
        "temporary adhesion: bonded contacts hold tension up to cohesion*min(R1,R2)^2 (0 = none)", 0.0, kInf);
  s.add(d, "kernel", &kernel,
        "contact law kernel: vector8 (eight pairs per AVX-512 batch), vector4 (four per batch), scalar "
        "(pair by pair, the reference), or vector (vector8 where the CPU has AVX-512, else vector4); "
        "bitwise the same results",
        {"vector", "vector8", "vector4", "scalar"});
  s.add(d, "cross_stores", &cross_stores,
        "with several threads, how a thread writes what another core reads in the same step: cached "
        "(ordinary stores), streaming (non-temporal stores to memory), or auto (the faster of the two in "
        "measured step times); bitwise the same results",
        {"auto", "cached", "streaming"});
  s.add(d, "min_particles", &min_particles, "",
        "the DEM stages refuse a state with fewer particles than this (a periodic sample needs many; the "
        "REV of the fidelity charts, thousands)",
        1, 1000000000);
}

void require_sample(const State& s, const DemParams& p, const std::string& stage) {
  require_min_particles(s, p.min_particles, stage, "a sample needs", "dem.min_particles");
}

void DemParams::validate() const { validate_declared(*this); }

void ServoParams::declare(ConfigSchema& s) {
  const std::string d = "servo";
  s.add(d, "max_strain_rate", &max_strain_rate, "1/s", "cap on the servo strain rate per axis", 1e-12, 1e6);
  s.add(d, "gain", &gain, "1",
        "fraction of (stress error / stiffness estimate) applied as strain per time step", 1e-9, 1.0);
  s.add(d, "smoothing", &smoothing, "1", "exponential smoothing of the servo strain rate", 0.0, 0.999);
  s.add(d, "stress_tolerance", &stress_tolerance, "1", "relative stress error for the goal", 1e-9, 1.0);
  s.add(d, "unbalanced_tolerance", &unbalanced_tolerance, "1", "unbalanced force ratio for the goal",
        1e-9, 1.0);
  s.add(d, "stall_cycles", &stall_cycles, "",
        "compress and relax fail as stalled when the unbalanced force, above its goal, has not halved within "
        "this many cycles (a time step too large for the goal, or a sample that keeps flowing); 0 = never",
        int64_t(0), std::numeric_limits<int64_t>::max());
}

void ServoParams::validate() const { validate_declared(*this); }

void assign_masses(Particles& p, double density) {
  p.mass.resize(p.radius.size());
  for (size_t i = 0; i < p.radius.size(); ++i)
    p.mass[i] = density * 4.0 / 3.0 * M_PI * p.radius[i] * p.radius[i] * p.radius[i];
}

double critical_time_step(const Particles& p, const DemParams& prm) {
  double best = kInf;
  for (size_t i = 0; i < p.size(); ++i) {
    // R sqrt(rho/E) with rho = m / (4/3 pi R^3)
    const double v = std::sqrt(3.0 * p.mass[i] / (4.0 * M_PI * p.radius[i] * prm.young_modulus));
    best = std::min(best, v);
  }
  // The stiffest mode relative to the normal spring (equal spheres, I = 0.4 m R^2): the tangential
  // spring (ks/kn) on translation, and the tangential, rolling and twisting springs on rotation,
  // omega^2 = 2.5 alpha ks/kn Kn/m with alpha = 1, alpha_r, alpha_tw. The P-wave estimate above
  // covers the normal spring; for the defaults (ks/kn 0.3, alpha_r 1) every other mode is softer and
  // c = 1 exactly. A rolling stiffness of 30 without this factor ran at 4.7 times its stable step and
  // gave a q/p 0.3 off without any check firing (make fidelity, dt_map).
  const double rot = 2.5 * prm.stiffness_ratio * std::max({1.0, prm.rolling_stiffness, prm.twisting_stiffness});
  const double c = std::max({1.0, prm.stiffness_ratio, rot});
  return prm.timestep_safety * best / std::sqrt(c);
}

// ---------------------------------------------------------------- mean-force removal

Vec3 mean_force_acceleration(const std::vector<Vec3>& forces, const std::vector<double>& mass) {
  Vec3 fsum = Vec3::Zero();
  double msum = 0;
  for (size_t i = 0; i < forces.size(); ++i) { fsum += forces[i]; msum += mass[i]; }
  return fsum / msum;
}

std::vector<Vec3> remove_mean_force(const std::vector<Vec3>& forces, const std::vector<double>& mass) {
  const Vec3 a = mean_force_acceleration(forces, mass);
  std::vector<Vec3> out(forces.size());
  for (size_t i = 0; i < forces.size(); ++i) out[i] = without_mean_force(forces[i], mass[i], a);
  return out;
}

// ---------------------------------------------------------------- public wrapper

namespace {
const State& with_particles(const State& s) {
  if (s.particles.size() == 0)
    throw InputError("dem: the state has no particles (a sample needs at least one to move; a packing, many)");
  return s;
}
}  // namespace

DemEngine::DemEngine(State& state, const DemParams& params, const ServoParams& servo, int threads)
    : state_((with_particles(state), state)), impl_(new DemEngineImpl(state, params, servo, threads)) {}
DemEngine::~DemEngine() = default;

void DemEngine::run(int64_t n) { impl_->run(n); }

void DemEngine::set_external_forces(const std::vector<Vec3>* forces, bool remove_mean) {
  if (forces && forces->size() != state_.particles.size())
    throw UsageError("dem: external force array has " + std::to_string(forces->size()) + " entries for " +
                     std::to_string(state_.particles.size()) + " particles");
  impl_->ext = forces;
  impl_->ext_remove_mean = remove_mean;
}

void DemEngine::set_params(const DemParams& p) {
  p.validate();
  impl_->unbalanced_force();  // cache the last step's value before the per-particle arrays reset
  impl_->prm = p;
  // recompute derived constants (time step, skin, friction) and the per-pair stiffnesses
  impl_->derive();
  impl_->drop_twist_if_off();
  impl_->rebuild();
}

const DemParams& DemEngine::params() const { return impl_->prm; }
const ServoParams& DemEngine::servo_params() const { return impl_->sprm; }
const Mat3& DemEngine::stress() const { return impl_->stress; }
double DemEngine::unbalanced_force() const { return impl_->unbalanced_force(); }
size_t DemEngine::contact_count() const { return impl_->n_contacts; }
double DemEngine::kinetic_energy() const { return impl_->kinetic(); }
double DemEngine::work_input() const { return impl_->work_in; }

ParticleContactSummary DemEngine::particle_contacts(size_t slot) const {
  if (slot >= state_.particles.size()) throw UsageError("dem: particle slot out of range");
  return impl_->summary(slot);
}

std::vector<ParticleContactSummary> DemEngine::all_particle_contacts() const {
  std::vector<ParticleContactSummary> v(state_.particles.size());
  for (size_t i = 0; i < v.size(); ++i) v[i] = impl_->summary(i);
  return v;
}

void DemEngine::sync_to_state() { impl_->sync(); }
size_t DemEngine::rest_rattlers() { return impl_->rest_rattlers(); }
const DemTimings& DemEngine::timings() const { return impl_->tm; }
size_t DemEngine::neighbour_pairs() const { return impl_->key.size(); }
size_t DemEngine::memory_bytes() const { return impl_->memory(); }

}  // namespace suff
