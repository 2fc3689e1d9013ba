// compress: isotropic compression to p0 with reduced friction, then equilibrium with the real one.
#include "stage_compress.h"
#include "tool.h"

int main(int argc, char** argv) {
  suff::DemParams dem;
  suff::ServoParams servo;
  suff::CompressParams p;
  suff::ToolSpec spec;
  spec.name = "compress";
  spec.summary = "Isotropic compression to compress.pressure with a reduced friction (and optional cohesion), then equilibrium with the real friction.";
  spec.inherit = {"dem", "servo"};
  spec.declare = [&](suff::ConfigSchema& s) { dem.declare(s); servo.declare(s); p.declare(s); };
  spec.run = [&](suff::ToolContext& ctx) {
    suff::run_compress(ctx.state, dem, servo, p, ctx.threads);
  };
  return suff::run_tool(argc, argv, spec);
}
