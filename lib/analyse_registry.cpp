#include "analyse_registry.h"

#include <algorithm>
#include <sstream>

#include "analysis.h"
#include "errors.h"
#include "state_io.h"
#include "tool.h"

namespace suff {

std::string TableSpec::header() const {
  std::string h;
  for (const auto& c : columns) h += (h.empty() ? "" : ",") + c;
  return h + "\n";
}

bool TableSpec::has(const std::string& column) const {
  return std::find(columns.begin(), columns.end(), column) != columns.end();
}

const TableSpec& AnalyseJob::table(const std::string& file) const {
  for (const auto& t : module.tables)
    if (t.file == file) return t;
  throw RuntimeFailure("analyse." + module.name + " declares no table " + file);
}

PlotSeries AnalyseJob::series(const std::string& file, const std::string& csv, const std::string& x,
                              const std::string& y, const std::string& title, const std::string& style) const {
  const TableSpec& t = table(file);
  for (const auto& c : {x, y})
    if (!t.has(c)) throw RuntimeFailure("analyse." + module.name + ": plot of " + file + " names no declared column " + c);
  return {csv, x, y, title, style};
}

void AnalyseJob::write(const std::string& file, const std::string& path, const std::string& rows) const {
  write_text_atomic(path, table(file).header() + rows);
}

const std::vector<AnalyseModule>& analyse_modules() {
  static const std::vector<AnalyseModule> modules = {
      module_value(),        module_extraction_table(), module_detached_vs_threshold(), module_detached_vs_cycles(),
      module_psd(),          module_csd(),              module_slabs(),                 module_force_pdf(),
      module_coordination(), module_triaxial_curves(),  module_strength_vs_erosion(),   module_detach_margin(),
      module_export(),       module_xdmf(),           module_report(),         module_markdown(),              module_sweep(),
      module_fidelity(),     module_fidelity_rev(),   module_fidelity_map(),          module_fidelity_report(),
      module_ablation(),     module_grid(),             module_fragility(),             module_scaling(),
  };
  return modules;
}

std::vector<std::string> analyse_module_names() {
  std::vector<std::string> v;
  for (const auto& m : analyse_modules()) v.push_back(m.name);
  return v;
}

const AnalyseModule& analyse_module(const std::string& name) {
  for (const auto& m : analyse_modules())
    if (m.name == name) return m;
  std::string all;
  for (const auto& n : analyse_module_names()) all += (all.empty() ? "" : ", ") + n;
  throw ConfigError("analyse.what = " + name + " is not a report module (one of: " + all + ")");
}

std::string analyse_modules_help() {
  std::ostringstream o;
  o << "the report to make; each writes the tables listed (columns by name):";
  for (const auto& m : analyse_modules()) {
    o << "\n          " << m.name << ": " << m.help;
    for (const auto& t : m.tables) {
      o << "\n            " << t.file << " (" << t.rows << "): ";
      for (size_t c = 0; c < t.columns.size(); ++c) o << (c ? "," : "") << t.columns[c];
    }
  }
  return o.str();
}

// --- helpers ------------------------------------------------------------------------------------

double fines_mass(const State& s) {
  double m0 = scalar_or(s, "fines_mass_initial", 0);
  if (!(m0 > 0)) throw InputError("state has no /observables/fines_mass_initial (not made by pack)");
  return m0;
}

std::string csv_safe(std::string t) {
  for (char& c : t)
    if (c == ',' || c == '"' || c == '\n') c = ';';
  return t;
}

std::string basename_no_ext(const std::string& path) {
  auto slash = path.rfind('/');
  std::string b = slash == std::string::npos ? path : path.substr(slash + 1);
  auto dot = b.rfind('.');
  b = dot == std::string::npos ? b : b.substr(0, dot);
  // pipeline outputs are named by their folder (g1.20/final.h5, compress/triaxial.h5)
  if ((b == "final" || b == "triaxial") && slash != std::string::npos && slash > 0) {
    auto up = path.rfind('/', slash - 1);
    return path.substr(up == std::string::npos ? 0 : up + 1, slash - (up == std::string::npos ? 0 : up + 1));
  }
  return b;
}

std::vector<std::string> curve_labels(const AnalyseParams& p, const std::vector<std::string>& inputs,
                                      const std::vector<State>& states) {
  std::vector<std::string> given;
  std::istringstream ls(p.labels);
  for (std::string w; ls >> w;) {
    std::replace(w.begin(), w.end(), '_', ' ');
    given.push_back(w);
  }
  if (!given.empty() && given.size() != inputs.size())
    throw ConfigError("analyse.labels: " + std::to_string(given.size()) + " labels for " +
                      std::to_string(inputs.size()) + " inputs");
  std::vector<std::string> out;
  for (size_t k = 0; k < inputs.size(); ++k) {
    if (!given.empty()) { out.push_back(csv_safe(given[k])); continue; }
    const State& s = states[k];
    auto g = s.scalars.find("gradient");
    std::ostringstream o;
    if (g != s.scalars.end()) o << "i = " << g->second;
    else if (s.erosion.empty()) o << "not eroded (" << basename_no_ext(inputs[k]) << ")";
    else o << basename_no_ext(inputs[k]);
    out.push_back(csv_safe(o.str()));
  }
  return out;
}

State read_sample(const std::string& path) {
  State s = read_state(path);
  if (s.particles.size() == 0) throw InputError(path + ": the state has no particles; there is nothing to analyse");
  return s;
}

std::vector<State> read_all(const std::vector<std::string>& inputs) {
  std::vector<State> v;
  v.reserve(inputs.size());
  for (const auto& in : inputs) v.push_back(read_sample(in));
  return v;
}

std::string curve_file(const std::string& stem, size_t k) { return stem + "_curve" + std::to_string(k + 1) + ".csv"; }

void require_one_input(const AnalyseJob& j, const std::string& what_input) {
  if (j.inputs.size() != 1)
    throw UsageError("analyse.what = " + j.module.name + " takes one --in" +
                     (what_input.empty() ? "" : " (" + what_input + ")"));
}

void require_plotting(const AnalyseJob& j) {
  if (j.p.plots && j.out == "-")
    throw UsageError("analyse.what = " + j.module.name +
                     " writes curve files beside --out: give a file, not - (or set analyse.plots=false)");
}

const Table& triaxial_table(const State& s, const std::string& path) {
  auto it = s.tables.find("triaxial");
  if (it == s.tables.end()) throw InputError(path + ": no /tables/triaxial (not a triaxial output)");
  return it->second;
}

}  // namespace suff
