#include "stage_compress.h"

#include <cmath>
#include <cstdio>
#include <limits>

#include "errors.h"
#include "progress.h"

namespace suff {

void CompressParams::declare(ConfigSchema& s) {
  s.add("compress", "pressure", &pressure, "Pa", "isotropic confining pressure p0 (compression positive)", 1.0, 1e9);
  s.add("compress", "compaction_friction", &compaction_friction, "deg",
        "contact friction angle during compression (0 = densest sample); restored to dem.friction_angle after", 0.0, 89.0);
  s.add("compress", "compaction_cohesion", &compaction_cohesion, "Pa",
        "temporary cohesion during compression (loose sample LS, 'moist tamping'); removed after", 0.0, 1e12);
  s.add("compress", "compaction_moments", &compaction_moments,
        "rolling (and twisting) resistance during compression; false = none until the real law is restored");
  s.add("compress", "max_cycles", &max_cycles, "", "cycle limit of each phase", 1, std::numeric_limits<int64_t>::max());
  s.add("compress", "check_every", &check_every, "", "cycles between equilibrium checks", 1, 1000000);
}

void CompressParams::validate() const { validate_declared(*this); }

int64_t equilibrate_or_fail(DemEngine& e, int64_t max_cycles, int64_t check_every, const char* stage,
                            double rattler_rest_below, int64_t* rattler_rests) {
  Progress prog(stage, max_cycles, false);
  if (rattler_rests) *rattler_rests = 0;
  int64_t done = 0;
  bool reached = false;
  // Stall watch: the mark is the unbalanced force when it last halved (or went below its goal).
  const ServoParams& sp = e.servo_params();
  double mark = std::numeric_limits<double>::infinity();
  int64_t mark_at = 0;
  while (done < max_cycles) {
    // with rattlers set at rest, every check is a chance to do it: chunks of one check
    const int64_t per = rattler_rest_below > 0 ? check_every : std::max<int64_t>(check_every, 2000);
    int64_t chunk = std::min<int64_t>(max_cycles - done, per);
    bool r = false;
    done += e.run_until_goal(chunk, check_every, &r);
    char extra[160];
    const double unb = e.unbalanced_force();
    std::snprintf(extra, sizeof extra, "unbalanced=%.2e p=%.4g Pa", unb, e.mean_stress());
    // the bar and its ETA follow the distance to the goal that ends this loop, not max_cycles
    prog.update_convergence(done, e.servo_goal_distance(), extra);
    if (r) { reached = true; break; }
    if (unb < rattler_rest_below) {
      const size_t k = e.rest_rattlers();
      if (rattler_rests) *rattler_rests += static_cast<int64_t>(k);
    }
    if (!(unb > sp.unbalanced_tolerance) || unb <= 0.5 * mark) {
      mark = unb;
      mark_at = done;
    } else if (sp.stall_cycles > 0 && done - mark_at >= sp.stall_cycles && std::isfinite(mark)) {
      char msg[480];
      std::snprintf(msg, sizeof msg,
                    "%s: no equilibrium: the unbalanced force stalled at %.3e (goal %.1e; not halved since "
                    "%.3e, %lld cycles ago, servo.stall_cycles) after %lld cycles; the time step may be too "
                    "large for the goal (reduce dem.timestep_safety) or the sample keeps flowing",
                    stage, unb, sp.unbalanced_tolerance, mark, (long long)(done - mark_at), (long long)done);
      throw RuntimeFailure(msg);
    }
  }
  if (!reached) {
    const Mat3& s = e.stress();
    char msg[400];
    std::snprintf(msg, sizeof msg,
                  "%s: no equilibrium within %lld cycles (unbalanced force %.3e, goal %.1e; stresses "
                  "%.6g %.6g %.6g Pa); raise %s.max_cycles or check the parameters",
                  stage, (long long)max_cycles, e.unbalanced_force(), e.servo_params().unbalanced_tolerance,
                  s(0, 0), s(1, 1), s(2, 2), stage);
    throw RuntimeFailure(msg);
  }
  char extra[160];
  std::snprintf(extra, sizeof extra, "(%lld cycles, unbalanced=%.2e, p=%.6g Pa)", (long long)done,
                e.unbalanced_force(), e.mean_stress());
  prog.finish(extra);
  return done;
}

DemParams compaction_params(const DemParams& dem, const CompressParams& p) {
  DemParams soft = dem;
  soft.friction_angle = p.compaction_friction;
  soft.cohesion = p.compaction_cohesion;
  if (!p.compaction_moments) {
    soft.rolling_friction = 0;   // caps the rolling moment at zero
    soft.twisting_friction = 0;  // caps the twisting moment at zero
  }
  return soft;
}

CompressReport run_compress(State& s, const DemParams& dem, const ServoParams& servo,
                            const CompressParams& p, int threads) {
  p.validate();
  CompressReport rep;
  require_sample(s, dem, "compress");
  DemEngine e(s, compaction_params(dem, p), servo, threads);
  e.set_isotropic_stress_goal(p.pressure);
  rep.compaction_cycles = equilibrate_or_fail(e, p.max_cycles, p.check_every, "compress");
  e.set_params(dem);  // real friction and no cohesion from here on
  rep.equilibrium_cycles = equilibrate_or_fail(e, p.max_cycles, p.check_every, "compress");
  e.sync_to_state();
  s.scalars["pressure_goal"] = p.pressure;
  s.scalars["compress_cycles"] = static_cast<double>(rep.compaction_cycles + rep.equilibrium_cycles);
  return rep;
}

}  // namespace suff
