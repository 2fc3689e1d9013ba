// `compress` stage: isotropic compression of a loose cloud to p0 under the stress servo, with a
// reduced contact friction (and optional temporary cohesion, for the loose "moist tamping" sample
// LS of the paper) during compression; then the real friction is restored (cohesion removed) and the
// sample brought back to equilibrium at p0 (unbalanced < servo.unbalanced_tolerance, every stress
// axis within servo.stress_tolerance of p0). Failing to get there is an error, never a silent success.
#pragma once
#include <cstdint>

#include "config.h"
#include "dem.h"
#include "state.h"

namespace suff {

struct CompressParams {               // section "compress"
  double pressure = 1e5;              // Pa, isotropic confining pressure p0
  double compaction_friction = 0;     // degrees, contact friction during compression (0 = densest)
  double compaction_cohesion = 0;     // Pa, temporary cohesion during compression (0 = none)
  // Rolling and twisting resistance during compression; false = none (the moments start from
  // zero when the real law is restored).
  bool compaction_moments = true;
  int64_t max_cycles = 2000000;       // cycle limit of each phase
  int64_t check_every = 200;          // cycles between equilibrium checks
  void declare(ConfigSchema& s);
  void validate() const;  // the declared ranges and choices (validate_declared); throws ConfigError
};

struct CompressReport {
  int64_t compaction_cycles = 0, equilibrium_cycles = 0;
};

// The contact law during the compaction phase: dem with compaction_friction, compaction_cohesion
// and, when compaction_moments is false, rolling and twisting moments capped at zero.
DemParams compaction_params(const DemParams& dem, const CompressParams& p);

// In place on `s`. Records scalars compress_cycles, pressure_goal.
CompressReport run_compress(State& s, const DemParams& dem, const ServoParams& servo,
                            const CompressParams& p, int threads);

// Shared by compress, relax, detach: run until the servo's goal (p0 isotropic) is reached or fail
// with a message naming the stage, the cycle count, the unbalanced force and the stresses.
// rattler_rest_below > 0: after every check whose unbalanced force is below it, the particles without
// a contact are set at rest (DemEngine::rest_rattlers); *rattler_rests (if given) counts them, summed.
int64_t equilibrate_or_fail(DemEngine& e, int64_t max_cycles, int64_t check_every, const char* stage,
                            double rattler_rest_below = 0, int64_t* rattler_rests = nullptr);

}  // namespace suff
