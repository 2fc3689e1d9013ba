// analyse modules of the extraction procedure: one scalar, the suffusion summary table, the method
// figures (paper Figs. 2 and 3) and the critical gradients of eq. 8.
#include <fstream>
#include <limits>
#include <cmath>
#include <sstream>

#include "analyse_registry.h"
#include "analysis.h"
#include "detachment.h"
#include "csv_table.h"
#include "errors.h"
#include "state_io.h"
#include "tool.h"

namespace suff {

namespace {

// The values computed from the whole state (its particles, contacts or erosion record). Every other
// key is a stored observable, for which only the observables are read (the pipelines look up three
// per extraction).
using ComputedValue = double (*)(const State&);
const std::pair<const char*, ComputedValue> kComputedValues[] = {
    {"porosity", [](const State& s) { return s.compute_porosity(); }},
    {"particles", [](const State& s) { return static_cast<double>(s.particles.size()); }},
    {"contacts", [](const State& s) { return static_cast<double>(s.contacts.size()); }},
    {"eroded_total", [](const State& s) { return static_cast<double>(s.erosion.size()); }},
};

std::string value_of(const std::string& path, const std::string& key) {
  std::ostringstream o;
  o.precision(17);
  bool computed = false;
  for (const auto& [name, value] : kComputedValues)
    if (key == name) {
      o << value(read_state(path));
      computed = true;
    }
  if (!computed) {
    const State s = read_state_observables(path);
    if (key == "unbalanced_force") {
      o << s.unbalanced_force;
    } else if (key == "eroded_mass_step_over_M0") {  // the last extraction's eroded mass over M0
      auto m = s.scalars.find("eroded_mass_step"), m0 = s.scalars.find("fines_mass_initial");
      if (m == s.scalars.end() || m0 == s.scalars.end() || !(m0->second > 0))
        throw InputError(path + ": eroded_mass_step_over_M0 needs /observables/eroded_mass_step and a positive "
                         "/observables/fines_mass_initial (a transport output)");
      o << m->second / m0->second;
    } else {
      auto it = s.scalars.find(key);
      if (it == s.scalars.end()) throw InputError(path + ": no observable /observables/" + key);
      o << it->second;
    }
  }
  return o.str() + "\n";
}

void run_value(const AnalyseJob& j) {
  require_one_input(j);
  write_text_atomic(j.out, value_of(j.inputs[0], j.p.key));
}

// The detach state of the extraction that `relaxed` (.../xNN_relax.h5) ends: .../xNN_detach.h5.
std::string detach_state_of(const std::string& relaxed) {
  const std::string tail = "_relax.h5";
  if (relaxed.size() < tail.size() || relaxed.compare(relaxed.size() - tail.size(), tail.size(), tail) != 0)
    throw InputError(relaxed + ": extraction_table takes relax states named <prefix>_relax.h5 (their detach "
                     "state <prefix>_detach.h5 gives the detached ids)");
  const std::string d = relaxed.substr(0, relaxed.size() - tail.size()) + "_detach.h5";
  if (!std::ifstream(d)) throw InputError(relaxed + ": no detach state " + d + " beside it (Md_cum_over_M0 needs its ids)");
  return d;
}

void run_extraction_table(const AnalyseJob& j) {
  std::vector<ExtractionRow> rows;
  for (const auto& in : j.inputs) {
    const std::string d = detach_state_of(in);
    const State detached = read_sample(d);
    try {
      rows.push_back(extraction_row(read_sample(in), &detached));
    } catch (const InputError& e) {
      throw InputError(in + " / " + d + ": " + e.what());
    }
  }
  const std::string table = extraction_table_csv(rows);
  write_text_atomic(j.out, table);
  if (!j.plotting()) return;
  const std::string& out = j.out;
  // The eroded-mass curve starts at (i = 0, 0, 0), before any extraction: that point goes to the
  // plot's own data file only (--out keeps one row per extraction).
  const CsvTable t = CsvTable::parse(table, out);
  std::ostringstream em;
  em << "0,0,0\n";
  for (size_t r = 0; r < t.rows(); ++r)
    em << t.text(r, "gradient") << "," << t.text(r, "Me_cum_over_M0") << "," << t.text(r, "Mea_cum_over_M0") << "\n";
  const std::string em_csv = j.stem + "_eroded_mass.csv";
  j.write("<stem>_eroded_mass.csv", em_csv, em.str());
  plot_png(j.stem + "_eroded_mass.png",
           {"Cumulative eroded mass against hydraulic gradient (paper Fig. 6)", "hydraulic gradient i (-)",
            "eroded mass / initial fines mass (-)", false, false,
            {j.series("<stem>_eroded_mass.csv", em_csv, "gradient", "Me_cum_over_M0", "M_e/M0 (all eroded)",
                      "linespoints"),
             j.series("<stem>_eroded_mass.csv", em_csv, "gradient", "Mea_cum_over_M0", "M_ea/M0 (active eroded)",
                      "linespoints")}});
  plot_png(j.stem + "_strain_porosity.png",
           {"Volumetric strain and porosity against eroded active mass (paper Fig. 8)",
            "eroded active mass / initial fines mass (-)", "(-)", false, false,
            {j.series("--out", out, "Mea_cum_over_M0", "volumetric_strain", "volumetric strain (compression +)",
                      "linespoints"),
             j.series("--out", out, "Mea_cum_over_M0", "porosity", "porosity", "linespoints")}});
}

void run_detached_vs_threshold(const AnalyseJob& j) {
  require_one_input(j, "a detach output");
  State s = read_sample(j.inputs[0]);
  const double m0 = fines_mass(s);
  std::vector<double> ratio = detachment_ratio(s);
  auto z = contacts_per_particle(s);
  const int64_t active_min = active_min_contacts_of(s);
  const std::vector<double> lambdas = j.p.lambdas();
  std::ostringstream o;
  o.precision(10);
  for (double l : lambdas) {
    double md = 0;
    int64_t n = 0, na = 0;
    for (size_t i = 0; i < ratio.size(); ++i)
      if (ratio[i] > l) {
        md += s.particles.mass[i];
        ++n;
        if (is_active(z[i], active_min)) ++na;
      }
    o << l << "," << md / m0 << "," << n << "," << na << "," << n - na << "\n";
  }
  j.write("--out", j.out, o.str());
  if (j.plotting())
    plot_png(j.stem + ".png", {"Detached mass at zero gradient against the threshold lambda (paper Fig. 2)",
                               "threshold lambda (-)", "detached mass / initial fines mass (-)", true, false,
                               {j.series("--out", j.out, "lambda", "Md_over_M0", "M_d/M0", "linespoints")}});
}

void run_detached_vs_cycles(const AnalyseJob& j) {
  std::ostringstream o;
  o.precision(10);
  for (const auto& in : j.inputs) {
    State s = read_sample(in);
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
  j.write("--out", j.out, o.str());
  if (j.plotting())
    plot_png(j.stem + ".png", {"Detached particles against the number of DEM cycles (paper Fig. 3)",
                               "DEM cycles with fluid forces (-)", "detached particles (-)", true, false,
                               {j.series("--out", j.out, "cycles", "detached_count", "all", "linespoints"),
                                j.series("--out", j.out, "cycles", "detached_active_count", "active (>= 2 contacts)",
                                         "linespoints"),
                                j.series("--out", j.out, "cycles", "detached_inactive_count", "inactive",
                                         "linespoints")}});
}

std::string margin_rows(const DetachMargin& m) {
  std::ostringstream o;
  o.precision(10);
  for (const auto& r : m.rows)
    o << r.critical_gradient << "," << r.cumulative_mass_share << "," << 100 * r.cumulative_mass_share << "," << r.id
      << "," << r.diameter << "," << r.mass << "," << r.contact_count << "," << r.mean_contact_force << ","
      << r.fluid_force << "\n";
  return o.str();
}

// One-row summary. Shares are of the active mass (the curve's 100 %) unless named otherwise; M0 is
// the initial fines mass of the lineage (also with analyse.fines_only = false).
std::string margin_summary_row(const DetachMargin& m, double m0) {
  std::ostringstream sm;
  sm.precision(10);
  sm << m.gradient << "," << m.threshold << "," << (m.fines_only ? 1 : 0) << "," << m.considered_count << ","
     << m.active_count << "," << m.zero_force_count << "," << m.active_mass / m0 << ","
     << (m.considered_mass > 0 ? m.active_mass / m.considered_mass : 0.0) << "," << m.mass_share_at_or_below(1) << ","
     << m.mass_share_at_or_below(5) << "," << m.mass_share_at_or_below(m.gradient) << "," << m.median_by_mass() << ","
     << m.median_by_number() << ","
     << (m.rows.empty() ? std::numeric_limits<double>::infinity() : m.rows.front().critical_gradient) << "\n";
  return sm.str();
}

void run_detach_margin(const AnalyseJob& j) {
  require_one_input(j, "a flow output");
  State s = read_sample(j.inputs[0]);
  DetachMargin m;
  double m0 = 0;
  try {
    m = detach_margin(s, j.p.threshold, j.p.fines_only);
    m0 = fines_mass(s);
  } catch (const InputError& e) {
    throw InputError(j.inputs[0] + ": " + e.what());
  }
  const char* kind = j.p.fines_only ? "fines" : "particles";
  j.write("--out", j.out, margin_rows(m));
  if (j.out == "-") return;  // the rows only, on stdout
  j.write("<stem>_summary.csv", j.stem + "_summary.csv", margin_summary_row(m, m0));
  if (!j.p.plots) return;
  // Vertical marker lines as two-point series: i = 1 (the paper's onset of active erosion) and the
  // gradient of the state (where the curve reads the share past the threshold, contacts frozen).
  std::ostringstream mk;
  mk.precision(10);
  mk << "1,0," << m.gradient << "\n1,100," << m.gradient << "\n";
  const std::string markers = j.stem + "_markers.csv";
  j.write("<stem>_markers.csv", markers, mk.str());
  std::ostringstream title, state_line;
  title << "Critical gradient of eq. 8 for the active " << kind << ", contacts frozen (lambda = " << m.threshold
        << ", " << basename_no_ext(j.inputs[0]) << ")";
  state_line << "gradient of the state, i = " << m.gradient;
  PlotSpec ps{title.str(), "critical hydraulic gradient i_c = i lambda <|Fc|> / |Ff| (-)",
              std::string("cumulative share of the active ") + kind + " mass (%)", true, false, {}};
  if (!m.rows.empty())
    ps.series.push_back(j.series("--out", j.out, "critical_gradient", "cumulative_mass_percent",
                                 std::to_string(m.rows.size()) + " active " + kind + " with a fluid force (" +
                                     std::to_string(m.zero_force_count) + " without: i_c = inf)",
                                 "steps"));
  ps.series.push_back(j.series("<stem>_markers.csv", markers, "onset_gradient", "percent",
                               "i = 1 (paper: onset of active erosion)", "lines dt 2 lc rgb 'black'"));
  ps.series.push_back(
      j.series("<stem>_markers.csv", markers, "state_gradient", "percent", state_line.str(), "lines dt 3 lc rgb 'gray40'"));
  plot_png(j.stem + ".png", ps);
}

}  // namespace

AnalyseModule module_value() {
  return {"value", "print one scalar observable (analyse.key) of one state, or porosity, unbalanced_force, "
                   "particles, contacts, eroded_total, eroded_mass_step_over_M0 (of a transport output)",
          {}, run_value};
}

AnalyseModule module_extraction_table() {
  return {"extraction_table",
          "the suffusion summary, one row per extraction (inputs: the relaxed states in order); plots "
          "<stem>_eroded_mass.png (Fig. 6, from i = 0), <stem>_strain_porosity.png (Fig. 8)",
          {{"--out", extraction_table_columns(), "one row per extraction"},
           {"<stem>_eroded_mass.csv", {"gradient", "Me_cum_over_M0", "Mea_cum_over_M0"},
            "the point i = 0 (nothing eroded), then one row per extraction: the data of <stem>_eroded_mass.png"}},
          run_extraction_table};
}

AnalyseModule module_detached_vs_threshold() {
  return {"detached_vs_threshold",
          "the paper's Figure 2: M_d/M0 against lambda (analyse.thresholds), from one detach state",
          {{"--out", {"lambda", "Md_over_M0", "detached_count", "detached_active_count", "detached_inactive_count"},
            "one row per lambda"}},
          run_detached_vs_threshold};
}

AnalyseModule module_detached_vs_cycles() {
  return {"detached_vs_cycles",
          "the paper's Figure 3: detached particles (active, inactive) against the DEM cycles, from "
          "detach states that differ in detach.cycles",
          {{"--out", {"cycles", "detached_count", "detached_active_count", "detached_inactive_count", "Md_over_M0"},
            "one row per input"}},
          run_detached_vs_cycles};
}

AnalyseModule module_detach_margin() {
  return {"detach_margin",
          "critical gradients of eq. 8 from one flow output: for each active particle (>= 2 contacts; "
          "fines only if analyse.fines_only) the gradient at which its fluid force alone reaches "
          "analyse.threshold <|Fc|>, contacts frozen (i_c = i lambda <|Fc|> / |Ff|), with the cumulative "
          "share of the active mass; the curve in <stem>.png",
          {{"--out",
            {"critical_gradient", "cumulative_mass_share", "cumulative_mass_percent", "id", "diameter_m", "mass_kg",
             "contact_count", "mean_contact_force_N", "fluid_force_N"},
            "one row per active particle with a fluid force, by i_c"},
           {"<stem>_summary.csv",
            {"gradient", "threshold", "fines_only", "considered_count", "active_count", "zero_fluid_force_count",
             "active_mass_over_M0", "active_mass_over_considered_mass", "share_ic_le_1", "share_ic_le_5",
             "share_ic_le_gradient", "median_ic_by_mass", "median_ic_by_number", "min_ic"},
            "one row"},
           {"<stem>_markers.csv", {"onset_gradient", "percent", "state_gradient"}, "two points per marker line"}},
          run_detach_margin};
}

}  // namespace suff
