// flow: PFV seepage through the periodic packing for a hydraulic gradient; fluid forces.
#include "stage_flow.h"
#include "tool.h"

int main(int argc, char** argv) {
  suff::FlowParams p;
  suff::FlowStageParams sp;
  suff::ToolSpec spec;
  spec.name = "flow";
  spec.summary = "Pore-scale finite-volume Stokes flow through the regular triangulation for hydraulic gradient flow.gradient; writes the fluid force of every particle, the permeability and a pore-network summary.";
  spec.inherit = {};
  spec.declare = [&](suff::ConfigSchema& s) { p.declare(s); sp.declare(s); };
  spec.run = [&](suff::ToolContext& ctx) { suff::run_flow(ctx.state, p, sp); };
  return suff::run_tool(argc, argv, spec);
}
