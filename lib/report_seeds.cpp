#include "report_seeds.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

#include "analysis.h"
#include "errors.h"
#include "state_io.h"

namespace suff {

namespace fs = std::filesystem;
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kEps = 1e-9;

std::string cell(double v) { return csv_cell(v); }

bool is_file(const std::string& p) { return fs::is_regular_file(fs::path(p)); }

// Rows of summary.csv that end a gradient (the last row of each run of equal gradients).
std::vector<size_t> gradient_ends(const CsvTable& t) {
  std::vector<size_t> ends;
  for (size_t r = 0; r < t.rows(); ++r)
    if (r + 1 == t.rows() || t.number(r + 1, "gradient") != t.number(r, "gradient")) ends.push_back(r);
  return ends;
}

}  // namespace

std::vector<SeedRun> discover_seeds(const std::string& run) {
  std::vector<SeedRun> v;
  if (is_file(run + "/summary.csv")) v.push_back({".", run});
  std::vector<std::pair<long, std::string>> more;
  if (fs::is_directory(run))
    for (const auto& e : fs::directory_iterator(run)) {
      const std::string name = e.path().filename().string();
      if (!e.is_directory() || name.rfind("seed", 0) != 0 || name.size() == 4) continue;
      if (name.find_first_not_of("0123456789", 4) != std::string::npos) continue;
      if (is_file(e.path().string() + "/summary.csv")) more.emplace_back(std::stol(name.substr(4)), name);
    }
  std::sort(more.begin(), more.end());
  for (const auto& [k, name] : more) v.push_back({name, run + "/" + name});
  return v;
}

const std::vector<std::string>& seed_columns() {
  static const std::vector<std::string> c = {
      "seed_folder", "pack_seed", "rattler_fines_mass_share", "NE_porosity", "onset_gradient",
      "Me_cum_over_M0_at_i_le_1", "final_gradient", "final_Me_cum_over_M0", "final_Mea_cum_over_M0",
      "final_volumetric_strain", "max_volumetric_strain_before_onset", "NE_peak_friction_angle_deg",
      "group1_gradient", "group1_peak_friction_angle_deg", "group2_gradient", "group2_peak_friction_angle_deg",
      "NE_initial_porosity", "group1_initial_porosity", "group2_initial_porosity", "NE_large_strain_q_over_p",
      "group1_large_strain_q_over_p", "group2_large_strain_q_over_p"};
  return c;
}

double onset_gradient(const CsvTable& t) {
  for (size_t r : gradient_ends(t))
    if (t.number(r, "Mea_cum_over_M0") > kActiveOnset) return t.number(r, "gradient");
  return kNaN;
}

double first_gradient_strained(const CsvTable& t, double strain) {
  for (size_t r : gradient_ends(t))
    if (t.number(r, "volumetric_strain") > strain) return t.number(r, "gradient");
  return kNaN;
}

double last_at_or_below(const CsvTable& t, const std::string& column, double gradient) {
  double v = kNaN;
  for (size_t r = 0; r < t.rows(); ++r)
    if (t.number(r, "gradient") <= gradient + kEps) v = t.number(r, column);
  return v;
}

double eroded_at_most_gradient_one(const CsvTable& t) { return last_at_or_below(t, "Me_cum_over_M0", kGroupBoundary); }

double strain_before_onset(const CsvTable& t) {
  double v = kNaN;
  for (size_t r = 0; r < t.rows(); ++r)
    if (t.number(r, "Mea_cum_over_M0") < kActiveOnset) {
      const double e = t.number(r, "volumetric_strain");
      if (std::isnan(v) || e > v) v = e;
    }
  return v;
}

double label_gradient(const std::string& label) {
  double g = 0;
  if (label.rfind("i = ", 0) != 0 || !parse_number(label.substr(4), g)) return kNaN;
  return g;
}

int strength_row_ne(const CsvTable& t) {
  for (size_t r = 0; r < t.rows(); ++r)
    if (t.text(r, "label") == "not eroded (compress)" || t.text(r, "label") == "NE") return static_cast<int>(r);
  return -1;
}

int strength_row_ls(const CsvTable& t) {
  for (size_t r = 0; r < t.rows(); ++r)
    if (t.text(r, "label") == "LS" || t.text(r, "label").rfind("not eroded (ls", 0) == 0) return static_cast<int>(r);
  return -1;
}

int strength_row_group(const CsvTable& t, int group) {
  int best = -1;
  double gbest = 0;
  for (size_t r = 0; r < t.rows(); ++r) {
    const double g = label_gradient(t.text(r, "label"));
    if (std::isnan(g) || (group == 1) != (g <= kGroupBoundary + kEps)) continue;
    if (best < 0 || g > gbest) { best = static_cast<int>(r); gbest = g; }
  }
  return best;
}

std::vector<std::string> seed_row(const SeedRun& s) {
  const std::string compress = s.folder + "/compress.h5";
  const State ne = read_state(compress);
  const auto& cfg = ne.config;
  std::string pack_seed;
  if (cfg.contains("pack") && cfg["pack"].contains("seed")) pack_seed = cfg["pack"]["seed"].dump();
  const CsvTable sum = CsvTable::read(s.folder + "/summary.csv");
  if (sum.rows() == 0) throw InputError(s.folder + "/summary.csv: no extraction row");
  const size_t last = sum.rows() - 1;
  std::vector<std::string> row = {
      s.name, pack_seed, cell(coordination_report(ne).rattler_fines_mass_share), cell(ne.compute_porosity()),
      cell(onset_gradient(sum)), cell(eroded_at_most_gradient_one(sum)), cell(sum.number(last, "gradient")),
      cell(sum.number(last, "Me_cum_over_M0")), cell(sum.number(last, "Mea_cum_over_M0")),
      cell(sum.number(last, "volumetric_strain")), cell(strain_before_onset(sum))};
  std::vector<std::string> tx(11, "");  // the strength columns, in seed_columns() order
  const std::string sp = s.folder + "/triaxial/strength.csv";
  if (is_file(sp)) {
    const CsvTable st = CsvTable::read(sp);
    const int rn = strength_row_ne(st), r1 = strength_row_group(st, 1), r2 = strength_row_group(st, 2);
    auto get = [&](int r, const char* col) { return r < 0 ? std::string() : cell(st.number(r, col)); };
    auto grad = [&](int r) { return r < 0 ? std::string() : cell(label_gradient(st.text(r, "label"))); };
    tx = {get(rn, "peak_friction_angle_deg"), grad(r1), get(r1, "peak_friction_angle_deg"), grad(r2),
          get(r2, "peak_friction_angle_deg"), get(rn, "initial_porosity"), get(r1, "initial_porosity"),
          get(r2, "initial_porosity"), get(rn, "large_strain_q_over_p"), get(r1, "large_strain_q_over_p"),
          get(r2, "large_strain_q_over_p")};
  }
  row.insert(row.end(), tx.begin(), tx.end());
  return row;
}

std::string seeds_csv(const std::vector<SeedRun>& seeds) {
  std::ostringstream o;
  const auto& cols = seed_columns();
  for (size_t k = 0; k < cols.size(); ++k) o << (k ? "," : "") << cols[k];
  o << "\n";
  for (const auto& s : seeds) {
    auto r = seed_row(s);
    for (size_t k = 0; k < r.size(); ++k) o << (k ? "," : "") << r[k];
    o << "\n";
  }
  return o.str();
}

MeanSd mean_sd(const std::vector<double>& v) {
  MeanSd m;
  double s = 0, first = kNaN;
  bool equal = true;
  for (double x : v)
    if (!std::isnan(x)) {
      if (m.n == 0) first = x;
      else equal = equal && x == first;
      s += x;
      ++m.n;
    }
  m.mean = m.n ? s / m.n : kNaN;
  if (m.n < 2) { m.sd = kNaN; return m; }
  // equal values: sd 0 exactly (their rounded mean can differ from them in the last bit)
  if (equal) { m.mean = first; m.sd = 0; return m; }
  double q = 0;
  for (double x : v)
    if (!std::isnan(x)) q += (x - m.mean) * (x - m.mean);
  m.sd = std::sqrt(q / (m.n - 1));
  return m;
}

std::string seed_stats_csv(const CsvTable& seeds) {
  std::ostringstream o;
  o << "quantity,mean,sd,n\n";
  for (const auto& c : seeds.columns()) {
    if (c == "seed_folder") continue;
    std::vector<double> v;
    for (size_t r = 0; r < seeds.rows(); ++r) v.push_back(seeds.blank(r, c) ? kNaN : seeds.number(r, c));
    const MeanSd m = mean_sd(v);
    o << c << "," << cell(m.mean) << "," << cell(m.sd) << "," << m.n << "\n";
  }
  return o.str();
}

std::string csv_cell(double v) {
  if (std::isnan(v)) return "";
  std::ostringstream o;
  o.precision(10);
  o << v;
  return o.str();
}

}  // namespace suff
