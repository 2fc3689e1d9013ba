// transport: CSD, controlling constriction size, erosion of the detached particles finer than it.
#include "stage_transport.h"
#include "tool.h"

int main(int argc, char** argv) {
  suff::TransportParams p;
  suff::ToolSpec spec;
  spec.name = "transport";
  spec.summary = "Constriction size distribution of the coarse fraction (or of the non-detached particles), its Dc35, and removal of every detached particle finer than it (recorded in /erosion).";
  spec.inherit = {};
  spec.declare = [&](suff::ConfigSchema& s) { p.declare(s); };
  spec.run = [&](suff::ToolContext& ctx) { suff::run_transport(ctx.state, p); };
  return suff::run_tool(argc, argv, spec);
}
