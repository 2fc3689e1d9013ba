// analyse module of the scale sweep (pipelines/pi_sweep.mk, issue 9 item 1): the onset of active
// erosion against Pi = gamma_w d50 / p0, one row per run folder, then per Pi (lib/analyse_sweep.h).
// Inputs: one --in <run folder>/compress.h5 per run (the folder of the input is the run folder).
#include "analyse_sweep.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

#include "analyse_registry.h"
#include "analysis.h"
#include "errors.h"
#include "report_seeds.h"
#include "state_io.h"

namespace suff {

namespace fs = std::filesystem;
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDefaultUnitWeight = 9810;  // flow.fluid_unit_weight's default, N/m^3

std::string cell(double v) { return csv_cell(v); }

// Last row of each gradient (each run of equal gradients) of summary.csv.
std::vector<size_t> gradient_ends(const CsvTable& t) {
  std::vector<size_t> ends;
  for (size_t r = 0; r < t.rows(); ++r)
    if (r + 1 == t.rows() || t.number(r + 1, "gradient") != t.number(r, "gradient")) ends.push_back(r);
  return ends;
}

double config_number_or(const State& s, const char* section, const char* key, double fallback) {
  const nlohmann::json* v = config_value(s, section, key);
  return v && v->is_number() ? v->get<double>() : fallback;
}

// The run folder of an input: the folder of <folder>/compress.h5, or the input itself if a folder.
std::string run_folder(const std::string& in) {
  if (fs::is_directory(in)) return in;
  const std::string p = fs::path(in).parent_path().string();
  return p.empty() ? "." : p;
}

// The first g<i>/x01_flow.h5 of the run folder (by folder name), "" if none.
std::string first_flow_state(const std::string& folder) {
  std::vector<std::string> found;
  if (fs::is_directory(folder))
    for (const auto& e : fs::directory_iterator(folder)) {
      const std::string name = e.path().filename().string();
      if (e.is_directory() && name.size() > 1 && name[0] == 'g' && fs::is_regular_file(e.path() / "x01_flow.h5"))
        found.push_back((e.path() / "x01_flow.h5").string());
    }
  std::sort(found.begin(), found.end());
  return found.empty() ? "" : found.front();
}

std::string sweep_row(const std::string& in) {
  const std::string folder = run_folder(in);
  const std::string cp = fs::is_directory(in) ? folder + "/compress.h5" : in;
  const State s = read_sample(cp);
  std::string seed;
  if (const nlohmann::json* v = config_value(s, "pack", "seed")) seed = v->dump();
  const double scale = config_number_or(s, "pack", "diameter_scale", 1.0);
  const double d50 = scalar_or(s, "d50_initial", kNaN);
  if (std::isnan(d50)) throw InputError(cp + ": no /observables/d50_initial (not made by pack)");
  const double p0 = scalar_or(s, "pressure_goal", kNaN);
  if (!(p0 > 0)) throw InputError(cp + ": no /observables/pressure_goal (not made by compress)");
  double gamma_w = kDefaultUnitWeight;
  const std::string fp = first_flow_state(folder);
  if (!fp.empty()) gamma_w = config_number_or(read_sample(fp), "flow", "fluid_unit_weight", kDefaultUnitWeight);
  const std::string sp = folder + "/summary.csv";
  std::vector<std::string> cells;
  try {
    cells = sweep_summary_cells(CsvTable::read(sp));
  } catch (const InputError& e) {
    const std::string m = e.what();
    throw InputError(m.find(sp) == std::string::npos ? sp + ": " + m : m);
  }
  std::ostringstream o;
  o << csv_safe(folder) << "," << seed << "," << cell(scale) << "," << cell(d50) << "," << cell(p0) << ","
    << cell(gamma_w) << "," << cell(gamma_w * d50 / p0);
  for (const auto& c : cells) o << "," << c;
  return o.str() + "\n";
}

// Marker lines of the paper's onset band (issue 9's target 0.8 - 1.4) and of its compaction at the
// end of the schedule (at least 10 %) across the runs' Pi range.
std::string target_band_rows(const CsvTable& runs) {
  const auto pi = runs.numbers("Pi");
  const auto [lo, hi] = std::minmax_element(pi.begin(), pi.end());
  std::ostringstream o;
  o.precision(10);
  o << *lo << ",0.8,1.4,0.1\n" << *hi << ",0.8,1.4,0.1\n";
  return o.str();
}

void run_sweep(const AnalyseJob& j) {
  std::string rows;
  for (const auto& in : j.inputs) rows += sweep_row(in);
  j.write("--out", j.out, rows);
  if (j.out == "-") return;  // the per-run rows only, on stdout
  const CsvTable runs = CsvTable::read(j.out);
  const std::string by_pi = j.stem + "_by_Pi.csv";
  j.write("<stem>_by_Pi.csv", by_pi, sweep_by_pi_rows(runs));
  if (!j.p.plots) return;
  const std::string band = j.stem + "_target_band.csv";
  j.write("<stem>_target_band.csv", band, target_band_rows(runs));
  // Means as linespoints, their ±sd as error bars of the same colour (no key entry; none where
  // n < 2), every run's value as small points, the paper's onset band as dashed lines.
  const char* c1 = "'#e51e10'";
  const char* c2 = "'#0072b2'";
  // One quantity: its mean per Pi (mean_col, linespoints, titled), the mean's ±sd (sd_col, error bars
  // without a key entry) and every run's value (run_col of the per-run table, small points).
  auto curve = [&](const std::string& mean_col, const std::string& sd_col, const std::string& run_col,
                   const std::string& title, const char* colour, int mean_pt, std::vector<PlotSeries>& out) {
    const std::string pt = std::to_string(mean_pt);
    out.push_back(j.series("<stem>_by_Pi.csv", by_pi, "Pi", mean_col, title,
                           "linespoints pt " + pt + " ps 1.5 lc rgb " + colour));
    if (!j.table("<stem>_by_Pi.csv").has(sd_col)) throw RuntimeFailure("analyse.sweep: no declared column " + sd_col);
    PlotSeries bars = j.series("<stem>_by_Pi.csv", by_pi, "Pi", mean_col, "", "yerrorbars pt " + pt + " lc rgb " + colour);
    bars.yerr = sd_col;
    out.push_back(bars);
    out.push_back(j.series("--out", j.out, "Pi", run_col, "each run",
                           "points pt " + std::to_string(mean_pt - 1) + " lc rgb " + colour));
  };
  // One chart against Pi: two quantities (the first red, the second blue) and the paper's target
  // columns of the band table as dashed grey lines ({column, key title}).
  struct Quantity {
    std::string mean_col, sd_col, run_col, title;
  };
  auto chart = [&](const std::string& title, const std::string& ylabel, const Quantity& q1, const Quantity& q2,
                   const std::vector<std::pair<std::string, std::string>>& targets, const std::string& file) {
    PlotSpec ps{title, "Pi = gamma_w d50 / p0 (-)", ylabel, true, false, {}};
    ps.pad = true;
    curve(q1.mean_col, q1.sd_col, q1.run_col, q1.title, c1, 7, ps.series);
    curve(q2.mean_col, q2.sd_col, q2.run_col, q2.title, c2, 5, ps.series);
    for (const auto& t : targets)
      ps.series.push_back(j.series("<stem>_target_band.csv", band, "Pi", t.first, t.second, "lines dt 2 lc rgb 'gray40'"));
    plot_png(j.stem + file, ps);
  };
  chart("Onset of active erosion against Pi = gamma_w d50 / p0 (mean +- sd over the seeds)",
        "hydraulic gradient i (-)",
        {"onset_increment_mean", "onset_increment_sd", "onset_increment_gradient",
         "onset of Pi-driven erosion: M_ea/M0 > first gradient's + 0.2 % (mean)"},
        {"onset_mean", "onset_sd", "onset_gradient", "onset: M_ea/M0 > 0.2 % (mean)"},
        {{"target_low", "paper's onset band, i = 0.8 - 1.4"}, {"target_high", ""}}, ".png");
  // The other half of the choice of scale: what the end of the schedule leaves (the compaction and
  // the active fines eroded), against the same Pi axis; the paper's compaction target as a line.
  chart("End of the schedule against Pi: compaction and active erosion (mean +- sd over the seeds)", "fraction (-)",
        {"volumetric_strain_final_mean", "volumetric_strain_final_sd", "volumetric_strain_final",
         "volumetric strain since the start of erosion (mean)"},
        {"Mea_final_mean", "Mea_final_sd", "Mea_final", "M_ea/M0, active fines eroded (mean)"},
        {{"compaction_target", "paper's compaction at i = 5, at least 0.10"}}, "_compaction.png");
}

}  // namespace

const std::vector<std::string>& sweep_columns() {
  static const std::vector<std::string> c = {
      "folder",         "seed",          "diameter_scale",  "d50_m",     "p0_Pa", "gamma_w", "Pi", "onset_gradient",
      "onset_increment_gradient", "Mea_first_gradient", "Me_at_i_le_1", "Mea_final", "Me_final",
      "volumetric_strain_final",  "porosity_final"};
  return c;
}

const std::vector<std::string>& sweep_by_pi_columns() {
  static const std::vector<std::string> c = {
      "Pi",           "runs",         "onset_mean",     "onset_sd", "onset_n", "onset_increment_mean", "onset_increment_sd",
      "onset_increment_n", "Mea_final_mean", "Mea_final_sd", "volumetric_strain_final_mean",
      "volumetric_strain_final_sd"};
  return c;
}

double mea_first_gradient(const CsvTable& t) {
  if (t.rows() == 0) throw InputError(t.origin() + ": no extraction row");
  return t.number(gradient_ends(t).front(), "Mea_cum_over_M0");
}

double onset_increment_gradient(const CsvTable& t) {
  const auto ends = gradient_ends(t);
  if (ends.empty()) return kNaN;
  const double first = t.number(ends.front(), "Mea_cum_over_M0");
  for (size_t k = 1; k < ends.size(); ++k)
    if (t.number(ends[k], "Mea_cum_over_M0") - first > kActiveOnset) return t.number(ends[k], "gradient");
  return kNaN;
}

std::vector<std::string> sweep_summary_cells(const CsvTable& t) {
  if (t.rows() == 0) throw InputError(t.origin() + ": no extraction row");
  const size_t last = t.rows() - 1;
  return {cell(onset_gradient(t)),
          cell(onset_increment_gradient(t)),
          cell(mea_first_gradient(t)),
          cell(eroded_at_most_gradient_one(t)),
          cell(t.number(last, "Mea_cum_over_M0")),
          cell(t.number(last, "Me_cum_over_M0")),
          cell(t.number(last, "volumetric_strain")),
          cell(t.number(last, "porosity"))};
}

std::string sweep_by_pi_rows(const CsvTable& runs) {
  std::vector<size_t> order(runs.rows());
  for (size_t r = 0; r < order.size(); ++r) order[r] = r;
  const auto pi = runs.numbers("Pi");
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return pi[a] < pi[b]; });
  auto value = [&](size_t r, const char* c) { return runs.blank(r, c) ? kNaN : runs.number(r, c); };
  std::ostringstream o;
  for (size_t k = 0; k < order.size();) {
    const double p = pi[order[k]];
    std::vector<double> onset, inc, mea, ev;
    size_t n = 0;
    for (; k < order.size() && std::abs(pi[order[k]] - p) <= 1e-9 * std::max(std::abs(p), std::abs(pi[order[k]]));
         ++k, ++n) {
      const size_t r = order[k];
      onset.push_back(value(r, "onset_gradient"));
      inc.push_back(value(r, "onset_increment_gradient"));
      mea.push_back(value(r, "Mea_final"));
      ev.push_back(value(r, "volumetric_strain_final"));
    }
    const MeanSd a = mean_sd(onset), b = mean_sd(inc), c = mean_sd(mea), d = mean_sd(ev);
    o << cell(p) << "," << n << "," << cell(a.mean) << "," << cell(a.sd) << "," << a.n << "," << cell(b.mean) << ","
      << cell(b.sd) << "," << b.n << "," << cell(c.mean) << "," << cell(c.sd) << "," << cell(d.mean) << ","
      << cell(d.sd) << "\n";
  }
  return o.str();
}

AnalyseModule module_sweep() {
  return {"sweep",
          "the scale sweep of pipelines/pi_sweep.mk (target table): one row per run, inputs one "
          "<run folder>/compress.h5 each (the folder holds summary.csv and g<i>/x01_flow.h5; gamma_w "
          "9810 if it has no flow state); Pi = gamma_w d50 / p0; onset_gradient: first gradient whose "
          "last row has M_ea/M0 > 0.2 %; onset_increment_gradient: first gradient whose last row exceeds "
          "the first gradient's by > 0.2 %; then mean, sd and n per Pi in <stem>_by_Pi.csv and both "
          "onsets against Pi (log x, +- sd) in <stem>.png, the final volumetric strain and M_ea/M0 against Pi "
          "in <stem>_compaction.png",
          {{"--out", sweep_columns(), "one row per run folder, in input order"},
           {"<stem>_by_Pi.csv", sweep_by_pi_columns(), "one row per distinct Pi, Pi ascending"},
           {"<stem>_target_band.csv", {"Pi", "target_low", "target_high", "compaction_target"},
            "two points (smallest, largest Pi) of the paper's onset band 0.8 - 1.4 and of its compaction "
            "target 0.1, for the plots"}},
          run_sweep};
}

}  // namespace suff
