// `relax` stage (paper §3.2, last step of an extraction): DEM cycles without fluid forces under the
// stress servo until equilibrium at p0. The sample may compact. The flags and fluid forces of the
// previous extraction are dropped from the state (they described the state before removal).
// remove_drift: the net fluid force of `detach` has nothing to balance it in a periodic cell and
// leaves the packing translating as a whole; a uniform translation has no mechanical meaning there,
// so relax subtracts the mass-weighted mean velocity first (recorded as relax_removed_drift_velocity)
// rather than carrying it into every later stage.
#pragma once
#include <cstdint>

#include "config.h"
#include "dem.h"
#include "state.h"

namespace suff {

struct RelaxParams {                  // section "relax"
  double pressure = 0;                // Pa; 0 = the lineage's p0 (observable pressure_goal)
  int64_t max_cycles = 2000000;       // cycle limit; not reaching equilibrium is an error (exit 1)
  int64_t check_every = 200;          // cycles between equilibrium checks
  bool remove_drift = true;           // subtract the mass-weighted mean velocity before relaxing
  double timestep_safety = 0;         // the DEM time-step factor in relax; 0 = dem.timestep_safety
  // Rattlers at rest in the tail of the search: at every check whose unbalanced force ratio is below
  // this, the particles without a contact get zero velocity (DemEngine::rest_rattlers). Their flight
  // is the elastic energy that detach's fluid forces left in their contacts, undamped in free flight;
  // without it the search waits for their hits on the skeleton to die out. Above it (a collapse, the
  // start of a search) nothing is touched. 0 = never, the code default; data/default and data/paper
  // set 3e-4 since session 20, with their scale refitted for it (lib/MODEL.md 4.4).
  double rattler_rest_below = 0;
  void declare(ConfigSchema& s);
  void validate() const;  // the declared ranges and choices (validate_declared); throws ConfigError
};

// Subtract the mass-weighted mean velocity from every particle; returns its magnitude (m/s).
double remove_mean_velocity(Particles& p);

// The contact law and integration of relax: `dem` with relax.timestep_safety in place of
// dem.timestep_safety when it is set (> 0).
DemParams relax_dem_params(const DemParams& dem, const RelaxParams& p);

// Returns the cycles used (also stored as the scalar relax_cycles).
int64_t run_relax(State& s, const DemParams& dem, const ServoParams& servo, const RelaxParams& p, int threads);

// The isotropic stress goal for stages that hold p0: `pressure` if > 0, else the lineage's
// pressure_goal; throws InputError if neither is known.
double lineage_pressure(const State& s, double pressure, const char* stage);

}  // namespace suff
