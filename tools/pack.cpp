// pack: draw N radii from a PSD table and place them at random in a periodic cell.
#include "dem.h"
#include "stage_pack.h"
#include "tool.h"

int main(int argc, char** argv) {
  suff::PackParams p;
  suff::DemParams dem;  // the sample's material starts its lineage here (dem.density)
  suff::ToolSpec spec;
  spec.name = "pack";
  spec.extra_help = "pack.psd: a relative path is looked up in the working directory, then in the project root.";
  spec.summary = "Draw pack.count radii from a PSD table (seeded) and place them without overlap in a periodic cell at a low solid fraction.";
  spec.needs_input = false;
  spec.declare = [&](suff::ConfigSchema& s) { dem.declare(s); p.declare(s); };
  spec.run = [&](suff::ToolContext& ctx) {
    p.psd = suff::resolve_data_path(p.psd);
    ctx.state = suff::run_pack(p, dem.density);
  };
  return suff::run_tool(argc, argv, spec);
}
