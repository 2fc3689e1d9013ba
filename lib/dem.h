// DEM engine (dem layer): spheres in a periodic orthorhombic cell with homogeneous diagonal
// deformation, linear contact law with Coulomb slip and rolling resistance (contact_law.h),
// leapfrog integration with Cundall local damping, Love-Weber stress, unbalanced force and a
// per-axis stress/strain-rate servo. See lib/MODEL.md §1.
//
// Ownership: the engine works IN PLACE on the State given to its constructor (positions,
// velocities, cell, servo, time, step, time_step are updated every step). Contact history lives in
// the engine between steps; `sync_to_state()` writes contacts, stress, unbalanced force and
// porosity back into the State. The State must outlive the engine and its particle arrays must not
// be resized while the engine exists (build a new engine after removing particles).
//
// Exact restart: "run n, sync_to_state, copy the State, build a new engine, run m" is bitwise
// identical to "run n+m" in one engine, for any number of threads (force sums are gathered per
// particle in pair-key order, global sums are taken over fixed blocks of particles).
//
// One step (leapfrog): forces from positions x(n) and half-step velocities v(n-1/2) and the
// current strain rate; velocities to v(n+1/2) with Cundall damping; x(n+1) = x(n)(1 + rate dt)
// + v dt; wrap into [0, L); L *= 1 + rate dt; then the servo computes the rate of the next step
// from the stress of this step. stress()/unbalanced_force()/particle_contacts() describe the
// force computation at the start of the last step.
//
// Servo: State::servo as loaded is obeyed. NOTE a default-constructed ServoState is "stress goal
// 0 Pa on every axis" (the cell expands under any compression); call set_strain_rate_goal(a, 0)
// for a fixed cell.
//
// Threads: the step runs on the engine's own team of threads (step_team.h: its barriers spin for
// at most 0.1 ms, then sleep, and sleep at once while waits are often longer; OMP_WAIT_POLICY
// does not apply to them); inside a caller's
// OpenMP parallel region it runs in a nested OpenMP region instead, with as many threads as
// OpenMP gives it. The rebuilds use OpenMP.
//
// Conventions:
//  - Contact c between slots i1 < i2; shift s: branch l = x2 + s*L - x1; normal n = l/|l|.
//  - Force on particle 1: F1 = -Kn dn n + Fs; particle 2 gets -F1.
//  - Fs is incremented by +Ks dUs where dUs is the tangential displacement of 2's contact point
//    relative to 1's (equivalently Fs -= Ks dUs with dUs of 1 relative to 2, paper eq. 2's form).
//  - Mr is the rolling moment on particle 1 (particle 2 gets -Mr), incremented by +Kr dTheta with
//    dTheta the part of (w2 - w1) dt normal to n (it opposes the relative rolling of 1 on 2).
//  - Twisting moment on particle 1 = mt n (particle 2 gets -mt n), mt incremented by
//    +Ktw ((w2 - w1) . n) dt, then capped at |Fn| eta_tw min(R1, R2) if eta_tw >= 0. mt is a
//    scalar along n, so it needs no rotation with the contact frame.
//  - Stress: sigma = (1/V) sum_c f_(on 2) (x) l, COMPRESSION POSITIVE (Pa).
//  - Strain rate: positive = extension (Cell::strain_rate).
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "config.h"
#include "state.h"
#include "vec3.h"

namespace suff {

struct DemParams {
  double young_modulus = 1e8;       // Pa, Kn = 2 E R1 R2 / (R1 + R2)
  double stiffness_ratio = 0.3;     // Ks / Kn
  double friction_angle = 30;       // degrees, Coulomb contact friction
  double rolling_friction = 0.3;    // eta_r: |Mr| <= |Fn| eta_r min(R1, R2)
  double rolling_stiffness = 1;     // alpha_r: Kr = alpha_r Ks R1 R2
  // alpha_tw: twisting stiffness Ktw = alpha_tw Ks R1 R2 (0 = no twisting moment, the paper's law;
  // YADE's CohFrictMat default is 2, elastic and uncapped).
  double twisting_stiffness = 0;
  // eta_tw: |Mt| <= |Fn| eta_tw min(R1, R2); negative = no cap (purely elastic twist).
  double twisting_friction = -1;
  double density = 2650;            // kg/m^3 (used by assign_masses; the engine uses Particles::mass)
  double local_damping = 0.2;       // Cundall lambda_d
  // dt = timestep_safety * min_i R_i sqrt(rho_i / E) (P-wave estimate, rho_i = m_i / (4/3 pi R_i^3));
  // contact-independent so dt never jumps. Equals 0.49 sqrt(m_i / Kn_ii) for equal spheres.
  double timestep_safety = 0.5;
  double verlet_skin = 0.3;         // Verlet skin as a fraction of the mean radius
  // Blow-up if dn / min(R1, R2) exceeds this. 0.3 because force chains in a triaxial test carry
  // several times the mean force (0.1 stopped real triaxial tests at ~11 % axial strain).
  double max_overlap_ratio = 0.3;
  // Blow-up if kinetic + elastic energy exceeds this factor times (energy at engine start + work
  // done by the cell deformation and external forces since); checked every 100 steps.
  double max_energy_growth = 10;
  // Pa. Temporary adhesion (moist tamping): a contact that forms is bonded, it carries tension up
  // to cohesion * min(R1,R2)^2 and breaks (contact lost) beyond. 0 = no cohesion (paper's law).
  double cohesion = 0;
  // How the contact law runs: "vector8" computes eight pairs at once in AVX-512 lanes, "vector4"
  // four (AVX2 lanes in the default build), "scalar" one by one (the reference); "vector" is
  // vector8 where the CPU has AVX-512 (x86-64-v4) and vector4 elsewhere. All give bitwise the same
  // results.
  std::string kernel = "vector";
  // How a thread writes what another core reads in the same step, with several threads (the halo
  // and the packed cross-pair outputs): cached (ordinary stores: the reader takes the lines from
  // the writer's cache, and the writer first waits to own lines the reader held), streaming
  // (non-temporal stores to memory: the writer does not wait, the reader reads memory), or auto
  // (the faster of the two in measured step times, tried again now and then: which one wins
  // depends on how far apart the two cores are). Bitwise the same results; only the time differs.
  std::string cross_stores = "auto";
  // A sample: the DEM stages (compress, relax, detach, triaxial) refuse a state with fewer particles.
  int64_t min_particles = 20;

  void declare(ConfigSchema& schema);  // section "dem"
  void validate() const;               // the declared ranges (validate_declared); throws ConfigError
};

struct ServoParams {
  double max_strain_rate = 10;      // 1/s, cap on |strain rate| per axis
  // Fraction of the stress error (divided by the stiffness estimate) corrected per time step.
  double gain = 0.05;
  // Exponential smoothing of the commanded rate: r <- s r_prev + (1 - s) r_new.
  double smoothing = 0.9;
  double stress_tolerance = 0.01;     // relative |sigma_aa - goal| / |goal|
  double unbalanced_tolerance = 1e-3; // unbalanced force ratio
  // An equilibrium search (compress, relax) fails as stalled when the unbalanced force, while above
  // unbalanced_tolerance, has not fallen to half its last mark within this many cycles (0 = never).
  int64_t stall_cycles = 500000;

  void declare(ConfigSchema& schema);  // section "servo"
  void validate() const;               // the declared ranges (validate_declared)
};

// Contact summary of one particle from the last force computation (for the detachment criterion).
struct ParticleContactSummary {
  Vec3 force_sum{0, 0, 0};        // N, vector sum of the contact forces on the particle
  double mean_force = 0;          // N, mean magnitude of its contact forces (0 if none)
  int32_t contact_count = 0;
};

// The rule of a summary, in one place (the engine's and a stored state's, lib/analysis.h): add each
// contact force acting on the particle (magnitude_sum accumulates |f|), then finish.
inline void add_contact_force(ParticleContactSummary& s, double& magnitude_sum, const Vec3& f) {
  s.force_sum += f;
  magnitude_sum += f.norm();
  ++s.contact_count;
}
inline void finish_contact_summary(ParticleContactSummary& s, double magnitude_sum) {
  s.mean_force = s.contact_count ? magnitude_sum / s.contact_count : 0;
}

// Per-phase wall-clock timing (seconds, accumulated since construction). `forces` covers the
// fused force + gather + integration sweep, `integrate` the reductions, servo and checks after it,
// `neighbours` the Verlet list rebuilds.
struct DemTimings {
  double forces = 0, integrate = 0, neighbours = 0;
  int64_t rebuilds = 0;
};

class DemEngineImpl;

class DemEngine {
 public:
  // threads <= 0: OpenMP default. Throws ConfigError on bad params, InputError on an inconsistent
  // State (sizes, non-positive radius/mass), RuntimeFailure if a cell edge is < 2 R_max.
  // Contacts in state.contacts (any i1/i2 order) are loaded as history.
  DemEngine(State& state, const DemParams& params, const ServoParams& servo = ServoParams(),
            int threads = 1);
  ~DemEngine();
  DemEngine(const DemEngine&) = delete;
  DemEngine& operator=(const DemEngine&) = delete;

  // Advance n steps. Throws RuntimeFailure on blow-up (naming particle id, ratio/energy, step).
  void run(int64_t n);
  void step() { run(1); }
  // Run until servo_goal_reached() (tested every check_every steps) or max_steps; returns the
  // number of steps done; `reached` tells which.
  int64_t run_until_goal(int64_t max_steps, int64_t check_every, bool* reached = nullptr);

  // Servo: per axis (0..2) a stress goal (Pa, compression positive) or a strain-rate goal (1/s).
  // Stored in State::servo (so it persists in files).
  void set_stress_goal(int axis, double pa);
  void set_strain_rate_goal(int axis, double rate);
  void set_isotropic_stress_goal(double pa) { for (int a = 0; a < 3; ++a) set_stress_goal(a, pa); }
  // Every stress axis within stress_tolerance and unbalanced force < unbalanced_tolerance.
  bool servo_goal_reached() const;
  // How far from that goal: the largest of unbalanced force / unbalanced_tolerance and, per stress
  // axis, |stress - goal| / (stress_tolerance |goal|); the goal is reached about where it falls
  // below 1. The measure the progress of an equilibration follows.
  double servo_goal_distance() const;

  // External per-particle forces (N, by slot) applied every step; nullptr = none. The vector must
  // stay alive (and of size N) while set. remove_mean: subtract m_i * (sum F)/(sum m) so the net
  // external force is zero (mean_force_acceleration / without_mean_force below, every step).
  void set_external_forces(const std::vector<Vec3>* forces, bool remove_mean = false);

  // Change parameters between steps (e.g. friction 0 during compression, then restored; cohesion
  // removed). The time step is recomputed (it depends only on E, masses, radii, safety).
  void set_params(const DemParams& p);
  void set_servo_params(const ServoParams& p);
  const DemParams& params() const;
  const ServoParams& servo_params() const;

  // Observables from the last force computation (start of the last step).
  const Mat3& stress() const;          // Pa, compression positive
  double mean_stress() const { return stress().trace() / 3; }
  // Mean over ALL particles of |sum of contact + external forces| divided by the mean over active
  // contacts of |contact force| (normal + shear); 1 when there is no contact force.
  double unbalanced_force() const;
  size_t contact_count() const;        // active contacts
  double contacts_per_particle() const { return state_.particles.size() ? 2.0 * contact_count() / state_.particles.size() : 0; }
  double kinetic_energy() const;       // J, fluctuation velocities, translation + rotation
  // J: the work put in since the engine started (each step's boundary work plus external forces'
  // work, when positive), the blow-up check's allowance
  double work_input() const;
  double time_step() const { return state_.time_step; }
  ParticleContactSummary particle_contacts(size_t slot) const;
  std::vector<ParticleContactSummary> all_particle_contacts() const;

  // Set at rest (zero velocity and angular velocity) every particle without an active contact, a
  // rattler flying through its cage; returns how many there are. Between steps only. Cundall's local
  // damping acts through a particle's force, so a particle in free flight is never damped, and its
  // hits on the skeleton keep the unbalanced force of an equilibrium search above its goal long after
  // the skeleton has stopped (relax.rattler_rest_below).
  size_t rest_rattlers();

  // Write contacts (i1 < i2), stress, unbalanced force and porosity into the State.
  void sync_to_state();
  State& state() { return state_; }
  const State& state() const { return state_; }

  const DemTimings& timings() const;
  size_t neighbour_pairs() const;      // pairs in the Verlet list
  size_t memory_bytes() const;         // engine-owned memory (container capacities)

 private:
  State& state_;
  std::unique_ptr<DemEngineImpl> impl_;
};

// Whether this CPU runs dem.kernel `kernel` (vector8 needs AVX-512, x86-64-v4; the others run
// everywhere).
bool dem_kernel_available(const std::string& kernel);

// Mass-weighted mean-force removal, the one rule used by the engine (set_external_forces with
// remove_mean) and by whoever needs the forces as applied (the detachment check): particle i gets
// F_i - m_i a with a = (sum_i F_i) / (sum_i m_i), sums in slot order, so the net force is zero up
// to rounding. The numbers are bitwise those the engine applies.
Vec3 mean_force_acceleration(const std::vector<Vec3>& forces, const std::vector<double>& mass);
inline Vec3 without_mean_force(const Vec3& force, double mass, const Vec3& mean_acceleration) {
  return force - mass * mean_acceleration;
}
std::vector<Vec3> remove_mean_force(const std::vector<Vec3>& forces, const std::vector<double>& mass);

// Set mass = density * 4/3 pi R^3 for every particle.
void assign_masses(Particles& p, double density);

// Throws InputError naming the stage when the state has fewer than p.min_particles particles.
void require_sample(const State& s, const DemParams& p, const std::string& stage);

// Time step (lib/MODEL.md §1.9): safety * min_i R_i sqrt(rho_i / E), rho_i from the particle's mass.
double critical_time_step(const Particles& p, const DemParams& params);

}  // namespace suff
