// relax: see lib/stage_relax.h.
#include "stage_relax.h"
#include "tool.h"

int main(int argc, char** argv) {
  suff::DemParams dem;
  suff::ServoParams servo;
  suff::RelaxParams p;
  suff::ToolSpec spec;
  spec.name = "relax";
  spec.summary = "DEM cycles without fluid forces under the servo until equilibrium at p0 (unbalanced < servo.unbalanced_tolerance); failing is an error.";
  spec.inherit = {"dem", "servo"};
  spec.declare = [&](suff::ConfigSchema& s) { dem.declare(s); servo.declare(s); p.declare(s); };
  spec.run = [&](suff::ToolContext& ctx) { suff::run_relax(ctx.state, dem, servo, p, ctx.threads); };
  return suff::run_tool(argc, argv, spec);
}
