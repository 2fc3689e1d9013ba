// detach: see lib/stage_detach.h.
#include "stage_detach.h"
#include "tool.h"

int main(int argc, char** argv) {
  suff::DemParams dem;
  suff::ServoParams servo;
  suff::DetachParams p;
  suff::ToolSpec spec;
  spec.name = "detach";
  spec.summary = "DEM cycles with the stored fluid forces under the servo, then flag detached particles by the unbalanced-force criterion (threshold lambda) and record contact counts (active = >= 2).";
  spec.inherit = {"dem", "servo"};
  spec.declare = [&](suff::ConfigSchema& s) { dem.declare(s); servo.declare(s); p.declare(s); };
  spec.run = [&](suff::ToolContext& ctx) { suff::run_detach(ctx.state, dem, servo, p, ctx.threads); };
  return suff::run_tool(argc, argv, spec);
}
