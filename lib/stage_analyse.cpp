#include "stage_analyse.h"

#include <cmath>
#include <sstream>

#include "analysis.h"
#include "errors.h"
#include "plot.h"
#include "state_io.h"
#include "tool.h"

namespace suff {

void AnalyseParams::declare(ConfigSchema& s) {
  s.add("analyse", "what", &what, "the report to make",
        {"value", "extraction_table", "detached_vs_threshold", "detached_vs_cycles"});
  s.add("analyse", "key", &key, "scalar observable printed by what = value (e.g. eroded_count_step, porosity)");
  s.add("analyse", "thresholds", &thresholds, "space-separated lambdas for what = detached_vs_threshold");
  s.add("analyse", "plots", &plots, "write PNG plots beside the CSV");
}

namespace {

std::string stem_of(const std::string& out) {
  auto dot = out.rfind('.');
  auto slash = out.rfind('/');
  if (dot != std::string::npos && (slash == std::string::npos || dot > slash)) return out.substr(0, dot);
  return out;
}

double fines_mass(const State& s) {
  double m0 = scalar_or(s, "fines_mass_initial", 0);
  if (!(m0 > 0)) throw InputError("state has no /observables/fines_mass_initial (not made by pack)");
  return m0;
}

std::string value_of(const State& s, const std::string& key, const std::string& path) {
  std::ostringstream o;
  o.precision(17);
  if (key == "porosity") o << s.compute_porosity();
  else if (key == "unbalanced_force") o << s.unbalanced_force;
  else if (key == "particles") o << s.particles.size();
  else if (key == "contacts") o << s.contacts.size();
  else if (key == "eroded_total") o << s.erosion.size();
  else {
    auto it = s.scalars.find(key);
    if (it == s.scalars.end()) throw InputError(path + ": no observable /observables/" + key);
    o << it->second;
  }
  return o.str() + "\n";
}

}  // namespace

void run_analyse(const std::vector<std::string>& inputs, const std::string& out, const AnalyseParams& p) {
  if (inputs.empty()) throw UsageError("analyse needs at least one --in");
  const std::string stem = stem_of(out);
  if (p.what == "value") {
    if (inputs.size() != 1) throw UsageError("analyse.what = value takes one --in");
    write_text_atomic(out, value_of(read_state(inputs[0]), p.key, inputs[0]));
    return;
  }
  if (p.what == "extraction_table") {
    std::vector<ExtractionRow> rows;
    for (const auto& in : inputs) rows.push_back(extraction_row(read_state(in)));
    write_text_atomic(out, extraction_table_csv(rows));
    if (p.plots && out != "-") {
      plot_png(stem + "_eroded_mass.png",
               {"Cumulative eroded mass against hydraulic gradient (paper Fig. 6)", "hydraulic gradient i (-)",
                "eroded mass / initial fines mass (-)", false, false,
                {{out, 2, 8, "M_e/M0 (all eroded)", "linespoints"}, {out, 2, 9, "M_ea/M0 (active eroded)", "linespoints"}}});
      plot_png(stem + "_strain_porosity.png",
               {"Volumetric strain and porosity against eroded active mass (paper Fig. 8)",
                "eroded active mass / initial fines mass (-)", "(-)", false, false,
                {{out, 9, 12, "volumetric strain (compression +)", "linespoints"}, {out, 9, 11, "porosity", "linespoints"}}});
    }
    return;
  }
  if (p.what == "detached_vs_threshold") {
    if (inputs.size() != 1) throw UsageError("analyse.what = detached_vs_threshold takes one --in (a detach output)");
    State s = read_state(inputs[0]);
    const double m0 = fines_mass(s);
    std::vector<double> ratio = detachment_ratio(s);
    auto z = contacts_per_particle(s);
    std::istringstream ls(p.thresholds);
    std::vector<double> lambdas;
    for (double l; ls >> l;) lambdas.push_back(l);
    if (lambdas.empty()) throw ConfigError("analyse.thresholds: no value in \"" + p.thresholds + "\"");
    std::ostringstream o;
    o.precision(10);
    o << "lambda,Md_over_M0,detached_count,detached_active_count,detached_inactive_count\n";
    for (double l : lambdas) {
      double md = 0;
      int64_t n = 0, na = 0;
      for (size_t i = 0; i < ratio.size(); ++i)
        if (ratio[i] > l) {
          md += s.particles.mass[i];
          ++n;
          if (z[i] >= 2) ++na;
        }
      o << l << "," << md / m0 << "," << n << "," << na << "," << n - na << "\n";
    }
    write_text_atomic(out, o.str());
    if (p.plots && out != "-")
      plot_png(stem + ".png", {"Detached mass at zero gradient against the threshold lambda (paper Fig. 2)",
                               "threshold lambda (-)", "detached mass / initial fines mass (-)", true, false,
                               {{out, 1, 2, "M_d/M0", "linespoints"}}});
    return;
  }
  if (p.what == "detached_vs_cycles") {
    std::ostringstream o;
    o.precision(10);
    o << "cycles,detached_count,detached_active_count,detached_inactive_count,Md_over_M0\n";
    for (const auto& in : inputs) {
      State s = read_state(in);
      const auto& P = s.particles;
      if (P.detached.size() != P.size()) throw InputError(in + ": no /particles/soil/detached (not a detach output)");
      int64_t n = 0, na = 0;
      double md = 0;
      for (size_t i = 0; i < P.size(); ++i)
        if (P.detached[i]) {
          ++n;
          md += P.mass[i];
          if (P.active[i]) ++na;
        }
      o << static_cast<int64_t>(scalar_or(s, "detach_cycles", 0)) << "," << n << "," << na << "," << n - na << ","
        << md / fines_mass(s) << "\n";
    }
    write_text_atomic(out, o.str());
    if (p.plots && out != "-")
      plot_png(stem + ".png", {"Detached particles against the number of DEM cycles (paper Fig. 3)",
                               "DEM cycles with fluid forces (-)", "detached particles (-)", true, false,
                               {{out, 1, 2, "all", "linespoints"}, {out, 1, 3, "active (>= 2 contacts)", "linespoints"},
                                {out, 1, 4, "inactive", "linespoints"}}});
    return;
  }
  throw ConfigError("analyse.what = " + p.what + " is not implemented");
}

}  // namespace suff
