#include "stage_relax.h"

#include <limits>
#include <string>

#include "dem_engine.h"
#include "errors.h"
#include "stage_compress.h"

namespace suff {

void RelaxParams::declare(ConfigSchema& s) {
  s.add("relax", "pressure", &pressure, "Pa", "isotropic stress held by the servo; 0 = the lineage's p0", 0.0, 1e9);
  s.add("relax", "max_cycles", &max_cycles, "", "cycle limit; no equilibrium by then is an error",
        1, std::numeric_limits<int64_t>::max());
  s.add("relax", "check_every", &check_every, "", "cycles between equilibrium checks", 1, 1000000);
  s.add("relax", "remove_drift", &remove_drift,
        "subtract the packing's mass-weighted mean velocity (the drift left by detach) before relaxing");
  s.add("relax", "timestep_safety", &timestep_safety, "1",
        "DEM time-step factor of relax alone (as dem.timestep_safety; 0 = dem.timestep_safety); relax is a "
        "search for equilibrium, the experiments' dominant cost, charted by make fidelity (relax_timestep)",
        0.0, 10.0);
  s.add("relax", "rattler_rest_below", &rattler_rest_below, "1",
        "at every equilibrium check whose unbalanced force ratio is below this, the particles without a "
        "contact (rattlers in free flight, which local damping never slows) are set at rest; above it (a "
        "collapse, the start of the search) nothing is touched; 0 = never; charted by make fidelity "
        "(relax_rattlers)",
        0.0, 1.0);
}

void RelaxParams::validate() const {
  validate_declared(*this);
  if (timestep_safety != 0 && timestep_safety < 1e-4)
    throw ConfigError("relax.timestep_safety = " + dem_detail::fmt(timestep_safety) +
                      " is outside 0 (use dem.timestep_safety) or [0.0001, 10]");
}

DemParams relax_dem_params(const DemParams& dem, const RelaxParams& p) {
  DemParams d = dem;
  if (p.timestep_safety > 0) d.timestep_safety = p.timestep_safety;
  return d;
}

double remove_mean_velocity(Particles& p) {
  Vec3 q = Vec3::Zero();
  double m = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    q += p.mass[i] * p.velocity[i];
    m += p.mass[i];
  }
  if (!(m > 0)) return 0;
  const Vec3 v = q / m;
  for (auto& x : p.velocity) x -= v;
  return v.norm();
}

double lineage_pressure(const State& s, double pressure, const char* stage) {
  if (pressure > 0) return pressure;
  auto it = s.scalars.find("pressure_goal");
  if (it == s.scalars.end() || !(it->second > 0))
    throw InputError(std::string(stage) + ": the input has no /observables/pressure_goal (not made by compress); "
                     "give " + stage + ".pressure");
  return it->second;
}

int64_t run_relax(State& s, const DemParams& dem, const ServoParams& servo, const RelaxParams& p, int threads) {
  p.validate();
  const double p0 = lineage_pressure(s, p.pressure, "relax");
  const DemParams law = relax_dem_params(dem, p);
  require_sample(s, law, "relax");
  s.particles.clear_extraction_fields();
  s.scalars["relax_removed_drift_velocity"] = p.remove_drift ? remove_mean_velocity(s.particles) : 0.0;
  DemEngine e(s, law, servo, threads);
  e.set_isotropic_stress_goal(p0);
  int64_t cycles = 0, rests = 0;
  try {
    cycles = equilibrate_or_fail(e, p.max_cycles, p.check_every, "relax", p.rattler_rest_below, &rests);
  } catch (const RuntimeFailure& f) {
    if (!(p.timestep_safety > 0)) throw;
    // the equilibrium search and the DEM checks (stall, blow-up) name dem.timestep_safety; here the
    // factor in use is relax's own
    throw RuntimeFailure(std::string(f.what()) + " [relax runs at relax.timestep_safety = " +
                         dem_detail::fmt(p.timestep_safety) + " in place of dem.timestep_safety]");
  }
  e.sync_to_state();
  s.scalars["relax_cycles"] = static_cast<double>(cycles);
  s.scalars["relax_rattler_rests"] = static_cast<double>(rests);
  return cycles;
}

}  // namespace suff
