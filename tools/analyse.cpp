// analyse: reports (CSV + PNG) from one state or a lineage of states; see lib/stage_analyse.h.
#include "stage_analyse.h"
#include "tool.h"

int main(int argc, char** argv) {
  suff::AnalyseParams p;
  suff::ToolSpec spec;
  spec.name = "analyse";
  spec.summary = "Reports from states: --in may repeat; --out is a CSV (or - for stdout), PNG plots are written beside it.";
  spec.writes_state = false;
  spec.many_inputs = true;
  spec.inherit = {};
  spec.declare = [&](suff::ConfigSchema& s) { p.declare(s); };
  spec.run = [&](suff::ToolContext& ctx) { suff::run_analyse(ctx.inputs, ctx.out_path, p); };
  return suff::run_tool(argc, argv, spec);
}
