// analyse.what = report: <run>/report.md, the experiment figure by figure (paper Figures 2-3 and
// 5-15), the paper's value beside ours, the seeds (mean ± sd), the Targets table with pass/fail and
// where we differ. Every number is read from the run's states (through the library) and tables (by
// column name); the tables and plots it needs are made by the other modules into <run>/report/.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <limits>
#include <sstream>
#include <unistd.h>

#include "analyse_registry.h"
#include "analysis.h"
#include "errors.h"
#include "report_diagnosis.h"
#include "report_markdown.h"
#include "report_seeds.h"
#include "report_targets.h"
#include "state_io.h"
#include "tool.h"

namespace suff {

namespace fs = std::filesystem;
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool is_file(const std::string& p) { return fs::is_regular_file(fs::path(p)); }

struct GFolder {
  double gradient;
  std::string name;  // g0.50
};

// The run's files: g<i> folders with final.h5 by gradient, the ones the report's figures use.
struct RunFiles {
  std::string run, exp, R, TX;     // R = <run>/report, TX = <run>/triaxial
  std::vector<GFolder> g;
  std::string glast, g5, g9;       // last gradient; nearest to 1.2 (Fig. 5) and to 3 (Figs. 9-10)
  bool have_tx = false, have_method = false, have_fig3 = false;
};

std::string nearest(const std::vector<GFolder>& g, double target) {
  const GFolder* best = nullptr;
  for (const auto& f : g)
    if (!best || std::fabs(f.gradient - target) < std::fabs(best->gradient - target)) best = &f;
  return best->name;
}

RunFiles scan_run(const std::string& run, const std::string& exp) {
  RunFiles f;
  f.run = run;
  f.exp = exp;
  f.R = run + "/report";
  f.TX = run + "/triaxial";
  if (!is_file(run + "/summary.csv")) throw InputError(run + "/summary.csv missing (run pipelines/suffusion.mk first)");
  for (const auto& e : fs::directory_iterator(run)) {
    const std::string n = e.path().filename().string();
    double g = 0;
    if (e.is_directory() && n.size() > 1 && n[0] == 'g' && parse_number(n.substr(1), g) && is_file(e.path().string() + "/final.h5"))
      f.g.push_back({g, n});
  }
  if (f.g.empty()) throw InputError(run + ": no g<i>/final.h5 (run pipelines/suffusion.mk first)");
  std::sort(f.g.begin(), f.g.end(), [](const GFolder& a, const GFolder& b) { return a.gradient < b.gradient; });
  f.glast = f.g.back().name;
  f.g5 = nearest(f.g, 1.2);
  f.g9 = nearest(f.g, 3.0);
  f.have_tx = is_file(f.TX + "/strength.csv") && fs::file_size(f.TX + "/strength.csv") > 0;
  f.have_method = is_file(run + "/method/fig2_detached_vs_threshold.csv");
  f.have_fig3 = is_file(run + "/method/fig3_detached_vs_cycles.csv");
  return f;
}

// Files of `folder` matching <prefix>NN<suffix>, sorted by name.
std::vector<std::string> numbered(const std::string& folder, const std::string& prefix, const std::string& suffix) {
  std::vector<std::string> v;
  for (const auto& e : fs::directory_iterator(folder)) {
    const std::string n = e.path().filename().string();
    if (n.size() > prefix.size() + suffix.size() && n.rfind(prefix, 0) == 0 &&
        n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0)
      v.push_back(e.path().string());
  }
  std::sort(v.begin(), v.end());
  return v;
}

// Triaxial test folders under <run>/triaxial with a triaxial.csv, by name.
std::vector<std::string> triaxial_tests(const RunFiles& f) {
  std::vector<std::string> v;
  if (!fs::is_directory(f.TX)) return v;
  for (const auto& e : fs::directory_iterator(f.TX))
    if (e.is_directory() && is_file(e.path().string() + "/triaxial.csv")) v.push_back(e.path().filename().string());
  std::sort(v.begin(), v.end());
  return v;
}

void sub(const std::string& what, const std::vector<std::string>& in, const std::string& out,
         const std::string& labels = "") {
  AnalyseParams p;
  p.what = what;
  p.labels = labels;
  const AnalyseModule& m = analyse_module(what);
  m.run(AnalyseJob{in, out, stem_of(out), p, m});
}

// The states of Fig. 14: NE, every gradient with a triaxial test (else the last), LS.
std::pair<std::vector<std::string>, std::string> micro_states(const RunFiles& f) {
  std::vector<std::string> states = {f.run + "/compress.h5"};
  std::string labels = "NE";
  const auto tests = triaxial_tests(f);
  for (const auto& g : f.g)
    if (std::find(tests.begin(), tests.end(), g.name) != tests.end()) {
      states.push_back(f.run + "/" + g.name + "/final.h5");
      labels += " i_=_" + g.name.substr(1);
    }
  if (states.size() == 1) {
    states.push_back(f.run + "/" + f.glast + "/final.h5");
    labels += " i_=_" + f.glast.substr(1);
  }
  if (is_file(f.run + "/ls/compress.h5")) {
    states.push_back(f.run + "/ls/compress.h5");
    labels += " LS";
  }
  return {states, labels};
}

// Initial secant stiffness q / ea at ea = 0.5 % of every triaxial test (by folder name; NaN when the
// curve is shorter): Fig. 15's table and the diagnosis read it.
using TestStiffness = std::vector<std::pair<std::string, double>>;
TestStiffness test_stiffness(const RunFiles& f) {
  TestStiffness v;
  for (const auto& t : triaxial_tests(f))
    v.emplace_back(t, secant_stiffness(CsvTable::read(f.TX + "/" + t + "/triaxial.csv"), 0.005));
  return v;
}

// The diagnosis of the failing rows (lib/report_diagnosis.h) from run A's tables (strength.csv,
// summary.csv, Fig. 14's coordination table), its tests' stiffness and NE's fines share of the solid.
DiagnosisInputs diagnosis_inputs(const RunFiles& f, const TestStiffness& stiffness, double fines_share) {
  DiagnosisInputs in{CsvTable::read(f.TX + "/strength.csv"), CsvTable::read(f.run + "/summary.csv"), std::nullopt, {},
                     fines_share};
  if (is_file(f.R + "/micro_coordination.csv")) in.coordination = CsvTable::read(f.R + "/micro_coordination.csv");
  for (const auto& [t, k] : stiffness) {
    double g = 0;
    if (t == "compress") in.stiffness.emplace_back("NE", k);
    else if (t.rfind("ls", 0) == 0) in.stiffness.emplace_back("LS", k);
    else if (t.size() > 1 && t[0] == 'g' && parse_number(t.substr(1), g)) in.stiffness.emplace_back("i = " + t.substr(1), k);
  }
  return in;
}

// The tables the report reads, made by the other modules (and fig5, fig15 from the run's tables).
void make_tables(const AnalyseJob& j, const RunFiles& f, const TestStiffness& stiffness) {
  fs::create_directories(f.R);
  const std::string last = f.run + "/" + f.glast + "/final.h5";
  sub("coordination", {f.run + "/compress.h5"}, f.R + "/sample_coordination.csv");
  sub("psd", {f.run + "/compress.h5"}, f.R + "/psd_virgin.csv");
  sub("psd", {last}, f.R + "/psd_eroded.csv");
  std::string first_t;
  for (const auto& g : f.g)
    if (first_t.empty() && is_file(f.run + "/" + g.name + "/x01_transport.h5")) first_t = f.run + "/" + g.name + "/x01_transport.h5";
  const auto last_ts = numbered(f.run + "/" + f.glast, "x", "_transport.h5");
  if (first_t.empty() || last_ts.empty()) throw InputError(f.run + ": no x01_transport.h5 in the gradient folders");
  const std::string first_g = fs::path(first_t).parent_path().filename().string();
  sub("csd", {first_t, last_ts.back()}, f.R + "/csd.csv",
      "first_extraction_(" + first_g + ") last_extraction_(" + f.glast + ")");
  sub("slabs", {f.run + "/" + f.g9 + "/final.h5"}, f.R + "/slabs.csv");
  const auto [states, labels] = micro_states(f);
  sub("coordination", states, f.R + "/micro_coordination.csv", labels);
  sub("force_pdf", states, f.R + "/micro_force_pdf.csv", labels);
  sub("detach_margin", {f.run + "/" + f.glast + "/x01_flow.h5"}, f.R + "/detach_margin.csv");
  // Fig. 5: the rows of the gradient nearest to 1.2
  const CsvTable sum = CsvTable::read(f.run + "/summary.csv");
  const double g5 = std::stod(f.g5.substr(1));
  std::ostringstream o;
  for (size_t r = 0; r < sum.rows(); ++r)
    if (sum.number(r, "gradient") == g5) {
      const auto& T = j.table("<run>/report/fig5.csv");
      for (size_t c = 0; c < T.columns.size(); ++c) o << (c ? "," : "") << sum.text(r, T.columns[c]);
      o << "\n";
    }
  j.write("<run>/report/fig5.csv", f.R + "/fig5.csv", o.str());
  if (!f.have_tx) return;
  std::ostringstream k;  // Fig. 15: initial secant stiffness q / ea at ea = 0.5 % of every test
  for (const auto& [t, s] : stiffness)
    if (!std::isnan(s)) k << t << "," << fmt_g(s / 1e6) << "\n";
  j.write("<run>/report/fig15_stiffness.csv", f.R + "/fig15_stiffness.csv", k.str());
}

// The numbers the text uses, read by column name from the tables and from the states.
struct Numbers {
  double rattlers, n_virgin, zm_virgin, me_low, mea_low, me_end, mea_end, ev_max, n_end, i_end, onset;
  size_t reps_max = 0;
  double d10_v, d10_e, dc35_1, dc35_2, n_slab_min, n_slab_max, d50_slab_min, d50_slab_max, dm_median, dm_le5;
  double d50, p0, gamma_w, young, tw_k, tw_f, pi;
  double fines_share;  // M0 / M_solid of NE
};

// First x (column `xcol`) of a cumulative curve where fraction_finer >= f.
double first_at(const CsvTable& c, const char* xcol, double f) {
  for (size_t r = 0; r < c.rows(); ++r)
    if (c.number(r, "fraction_finer") >= f) return c.number(r, xcol);
  return kNaN;
}

double last_at_most(const CsvTable& t, const char* col, double gradient) {
  const double v = last_at_or_below(t, col, gradient);
  return std::isnan(v) ? 0 : v;  // 0 when no row is at or below the gradient
}

double config_number(const State& s, const std::string& path, const char* section, const char* key) {
  const nlohmann::json* v = config_value(s, section, key);
  if (!v || !v->is_number())
    throw InputError(path + ": /parameters/config has no number " + std::string(section) + "." + key);
  return v->get<double>();
}

void summary_numbers(const RunFiles& f, Numbers& n) {
  const CsvTable S = CsvTable::read(f.run + "/summary.csv");
  const size_t last = S.rows() - 1;
  n.me_low = last_at_most(S, "Me_cum_over_M0", 1.0);
  n.mea_low = last_at_most(S, "Mea_cum_over_M0", 1.0);
  n.me_end = S.number(last, "Me_cum_over_M0");
  n.mea_end = S.number(last, "Mea_cum_over_M0");
  n.n_end = S.number(last, "porosity");
  n.i_end = S.number(last, "gradient");
  n.onset = onset_gradient(S);
  const auto ev = S.numbers("volumetric_strain");
  n.ev_max = *std::max_element(ev.begin(), ev.end());
  const auto g = S.numbers("gradient");
  for (double x : g) n.reps_max = std::max(n.reps_max, static_cast<size_t>(std::count(g.begin(), g.end(), x)));
}

Numbers read_numbers(const RunFiles& f) {
  Numbers n{};
  const CsvTable sc = CsvTable::read(f.R + "/sample_coordination.csv");
  n.rattlers = sc.number(0, "rattler_fines_mass_share");
  n.n_virgin = sc.number(0, "porosity");
  n.zm_virgin = sc.number(0, "Zm");
  summary_numbers(f, n);
  const CsvTable pv = CsvTable::read(f.R + "/psd_virgin.csv"), pe = CsvTable::read(f.R + "/psd_eroded.csv");
  n.d10_v = first_at(pv, "diameter_mm", 0.1);
  n.d10_e = first_at(pe, "diameter_mm", 0.1);
  n.d50 = first_at(pv, "diameter_m", 0.5);
  const CsvTable csd = CsvTable::read(f.R + "/csd.csv");
  n.dc35_1 = csd.number(0, "Dc35_m");
  n.dc35_2 = csd.number(1, "Dc35_m");
  const CsvTable sl = CsvTable::read(f.R + "/slabs.csv");
  const auto sp = sl.numbers("porosity"), sd = sl.numbers("d50_m");
  n.n_slab_min = *std::min_element(sp.begin(), sp.end());
  n.n_slab_max = *std::max_element(sp.begin(), sp.end());
  n.d50_slab_min = *std::min_element(sd.begin(), sd.end());
  n.d50_slab_max = *std::max_element(sd.begin(), sd.end());
  const CsvTable dm = CsvTable::read(f.R + "/detach_margin_summary.csv");
  n.dm_median = dm.number(0, "median_ic_by_mass");
  n.dm_le5 = dm.number(0, "share_ic_le_5");
  // labels from the states: p0 held since compression, the material, the flow's unit weight
  const std::string cp = f.run + "/compress.h5", fp = f.run + "/" + f.glast + "/x01_flow.h5";
  const State ne = read_sample(cp);
  double solid = 0;
  for (double m : ne.particles.mass) solid += m;
  n.fines_share = fines_mass(ne) / solid;
  n.p0 = scalar_or(ne, "pressure_goal", kNaN);
  if (std::isnan(n.p0)) throw InputError(cp + ": no /observables/pressure_goal");
  n.young = config_number(ne, cp, "dem", "young_modulus");
  n.tw_k = config_number(ne, cp, "dem", "twisting_stiffness");
  n.tw_f = config_number(ne, cp, "dem", "twisting_friction");
  n.gamma_w = config_number(read_sample(fp), fp, "flow", "fluid_unit_weight");
  n.pi = n.gamma_w * n.d50 / n.p0;
  return n;
}

std::string pressure_text(double p) {
  if (p >= 1e9) return fmt_g(p / 1e9) + " GPa";
  if (p >= 1e6) return fmt_g(p / 1e6) + " MPa";
  return p >= 1000 ? fmt_g(p / 1e3) + " kPa" : fmt_g(p) + " Pa";
}

std::string today_and_commit() {
  char day[32] = "unknown";
  const std::time_t t = std::time(nullptr);
  std::strftime(day, sizeof day, "%Y-%m-%d", std::gmtime(&t));
  std::string commit = "unknown";
  char exe[4096];
  const ssize_t len = ::readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (len > 0) {
    exe[len] = 0;
    const std::string root = fs::path(exe).parent_path().parent_path().string();
    if (FILE* p = ::popen(("git -C '" + root + "' rev-parse --short HEAD 2>/dev/null").c_str(), "r")) {
      char b[64] = {0};
      if (std::fgets(b, sizeof b, p)) commit = std::string(b).substr(0, std::string(b).find('\n'));
      ::pclose(p);
    }
  }
  return std::string(day) + " from commit " + commit;
}

void sec_sample(std::ostream& o, const RunFiles& f, const Numbers& n) {
  o << "# Suffusion experiment `" << fs::path(f.exp).filename().string() << "`: the paper's figures, point by point\n\n"
    << "Made by `bin/analyse` (analyse.what=report) on " << today_and_commit() << ";\n"
    << "config: `" << f.exp << "/config.json`; every number below is read from the states and tables in `" << f.run
    << "/`.\nThe paper is Aboul Hosn, Sibille, Benahmed & Chareyre, \"A discrete numerical model involving a\n"
    << "partially fluid-solid coupling to describe suffusion effects in soils\"; the model is `lib/MODEL.md`.\n"
    << "Figures 2 and 3 (the method) come first, then 5 to 15, the seeds, the targets and where we differ.\n\n"
    << "## The sample at the isotropic state (p0 = " << pressure_text(n.p0) << ")\n\n"
    << "Scale of this run (from its states): p0 = " << pressure_text(n.p0) << " (compress), d50 = " << fmt_g(1e3 * n.d50, 3)
    << " mm (by mass, NE), E = " << pressure_text(n.young) << " (dem.young_modulus), γw = " << fmt_g(n.gamma_w)
    << " N/m³ (flow.fluid_unit_weight),\nso Π = γw d50 / p0 = " << fmt_g(n.pi, 3) << " and E/p0 = " << fmt_g(n.young / n.p0, 3)
    << ".\n\n"
    << md_table(CsvTable::read(f.R + "/sample_coordination.csv")) << "\n"
    << "| quantity | paper | ours |\n|---|---|---|\n"
    << "| rattlers (< 2 contacts), share of the fines' mass | 38 % | " << pct(n.rattlers) << " |\n"
    << "| porosity of the virgin dense sample NE | not given (group 1 reaches 0.46 after removing about 25-38 % of "
       "the fines) | " << fmt_g(n.n_virgin) << " |\n"
    << "| mechanical coordination Zm of NE | Fig. 14 | " << fmt_g(n.zm_virgin) << " |\n\n";
}

void sec_method(std::ostream& o, const RunFiles& f) {
  o << "## Method: Figures 2 and 3\n\n"
    << "Paper: at zero gradient the detached mass is negligible for λ ≥ 0.1 (Fig. 2); inactive detached\n"
    << "particles are constant up to 1,000 cycles, active ones deviate from 10,000 cycles (Fig. 3).\n\n";
  if (!f.have_method) {
    o << "Not in this run (make -f pipelines/suffusion.mk ... method-figures makes them).\n\n";
    return;
  }
  o << "![Fig. 2](method/fig2_detached_vs_threshold.png)\n![Fig. 3](method/fig3_detached_vs_cycles.png)\n\n"
    << md_table(CsvTable::read(f.run + "/method/fig2_detached_vs_threshold.csv")) << "\n";
  if (f.have_fig3) o << md_table(CsvTable::read(f.run + "/method/fig3_detached_vs_cycles.csv")) << "\n";
}

void sec_erosion(std::ostream& o, const RunFiles& f, const Numbers& n) {
  const std::string onset = std::isnan(n.onset) ? "not reached up to i = " + fmt_g(n.i_end, 10) : fmt_g(n.onset, 10);
  o << "## Figure 5: repetitions at one gradient (" << f.g5 << "; the paper's is i = 1.2)\n\n"
    << "Paper: M_d and M_e fall with each repetition until nothing more is eroded.\n"
    << "Ours: at most " << n.reps_max << " repetitions at any gradient of this run; the rows of " << f.g5 << ":\n\n"
    << md_table(CsvTable::read(f.R + "/fig5.csv")) << "\n"
    << "## Figure 6: eroded mass against the gradient\n\n![eroded mass](summary_eroded_mass.png)\n\n"
    << "| quantity | paper | ours |\n|---|---|---|\n"
    << "| M_e/M0 for i ≤ 1 | ≥ 25 % (the rattlers) | " << pct(n.me_low) << " |\n"
    << "| M_ea/M0 for i ≤ 1 | < 0.2 % | " << pct(n.mea_low) << " |\n"
    << "| gradient where M_ea/M0 passes 0.2 % (first gradient whose last extraction is past it) | about 1 | " << onset
    << " |\n"
    << "| M_e/M0, M_ea/M0 at the end (i = " << fmt_g(n.i_end, 10) << ") | rising with i | " << pct(n.me_end) << ", "
    << pct(n.mea_end) << " |\n\n"
    << "Why active fines stay or go: for every active fine (≥ 2 contacts) of " << f.glast << "/x01_flow.h5, the\n"
    << "critical gradient i_c = i λ ⟨|Fc|⟩ / |Ff| at which its fluid force alone would pass the detachment\n"
    << "threshold, its contact forces frozen (`analyse.what=detach_margin`). Median by mass: " << fmt_g(n.dm_median)
    << ";\nshare of the active fines' mass with i_c ≤ 5: " << pct(n.dm_le5) << ".\n\n"
    << md_table(CsvTable::read(f.R + "/detach_margin_summary.csv")) << "\n"
    << "![critical gradients](report/detach_margin.png)\n\n"
    << md_table(CsvTable::read(f.run + "/summary.csv")) << "\n";
}

void sec_structure(std::ostream& o, const RunFiles& f, const Numbers& n) {
  o << "## Figure 7: PSD and CSD after erosion\n\n"
    << "Paper: the finest particles are gone from the post-erosion PSD; the CSD moves to larger sizes.\n"
    << "Ours: d10 by mass " << fmt_g(n.d10_v) << " mm before, " << fmt_g(n.d10_e) << " mm after (" << f.glast
    << "); Dc35\n" << fmt_g(1e3 * n.dc35_1) << " mm at the first extraction, " << fmt_g(1e3 * n.dc35_2)
    << " mm at the last.\n\n![PSD](report/psd_eroded.png)\n![CSD](report/csd.png)\n\n"
    << "## Figure 8: volumetric strain and porosity against M_ea\n\n![strain and porosity](summary_strain_porosity.png)\n\n"
    << "| quantity | paper | ours |\n|---|---|---|\n"
    << "| volumetric strain for M_ea/M0 < 0.2 % | negligible | see table (max over the run " << fmt_g(n.ev_max) << ") |\n"
    << "| largest volumetric strain | 14-15 % (M_ea/M0 > 1 %) | " << pct(n.ev_max) << " |\n"
    << "| porosity after erosion against NE | always larger | " << fmt_g(n.n_end) << " against " << fmt_g(n.n_virgin)
    << " |\n\n";
  char slab[96];
  std::snprintf(slab, sizeof slab, "%.4f-%.4f, slab d50 %.3f-%.3f mm", n.n_slab_min, n.n_slab_max, 1e3 * n.d50_slab_min,
                1e3 * n.d50_slab_max);
  o << "## Figures 9 and 10: homogeneity across the flow axis (" << f.g9 << "; the paper's is i = 3)\n\n"
    << "Paper: porosity and grading are almost identical in the bottom, middle and top slabs.\n"
    << "Ours: slab porosity " << slab << ".\n\n" << md_table(CsvTable::read(f.R + "/slabs.csv")) << "\n"
    << "![slab porosity](report/slabs_porosity.png)\n![slab PSD](report/slabs_psd.png)\n\n";
}

// Mean of `col` over the eroded samples of group 1 (i <= 1) or 2 (i > 1) of strength.csv.
std::string group_mean(const CsvTable& st, int group, const char* col, const char* unit = "") {
  double sum = 0;
  int k = 0;
  for (size_t r = 0; r < st.rows(); ++r) {
    const double g = label_gradient(st.text(r, "label"));
    if (std::isnan(g) || (group == 1) != (g <= kGroupBoundary + 1e-9)) continue;
    sum += st.number(r, col);
    ++k;
  }
  if (!k) return "none in this run";
  return fmt_g(sum / k) + unit + " (mean of " + std::to_string(k) + ")";
}

std::string row_value(const CsvTable& st, int row, const char* col, const char* unit, const char* none) {
  return row < 0 ? std::string(none) : fmt_g(st.number(row, col)) + unit;
}

void sec_triaxial(std::ostream& o, const RunFiles& f) {
  const CsvTable st = CsvTable::read(f.TX + "/strength.csv");
  const int ne = strength_row_ne(st), ls = strength_row_ls(st);
  o << "## Figure 11: drained triaxial compression\n\n"
    << "Paper: NE dilates; group 1 (i ≤ 1, n ≈ 0.46) loses most strength, with a peak near 2-3 %,\n"
    << "softening then hardening and a strong contraction from ε_a ≈ 5 %; group 2 (i > 1, n ≈ 0.43)\n"
    << "contracts then dilates slightly and recovers part of the strength; q/p ≈ 1.2 at large strain for all.\n\n"
    << "![q/p](triaxial/curves_stress_ratio.png)\n![ev](triaxial/curves_volumetric_strain.png)\n\n" << md_table(st)
    << "\n## Figures 12 and 13: peak friction angle and critical-state porosity against M_ea\n\n"
    << "Groups by gradient, as the paper's: group 1 the eroded samples with i ≤ 1, group 2 those with i > 1.\n\n"
    << "| quantity | paper | ours |\n|---|---|---|\n"
    << "| peak φ of NE | 37.5° | " << row_value(st, ne, "peak_friction_angle_deg", "°", "no NE in this run") << " |\n"
    << "| large-strain q/p of NE | ≈ 1.2 | " << row_value(st, ne, "large_strain_q_over_p", "", "no NE in this run") << " |\n"
    << "| peak φ, group 1 (i ≤ 1) | about 30.2° | " << group_mean(st, 1, "peak_friction_angle_deg", "°") << " |\n"
    << "| peak φ, group 2 (i > 1) | part of NE's strength recovered | " << group_mean(st, 2, "peak_friction_angle_deg", "°")
    << " |\n"
    << "| peak φ of LS | lower than NE (Fig. 15) | " << row_value(st, ls, "peak_friction_angle_deg", "°", "no LS in this run")
    << " |\n"
    << "| n_cs of NE, group 1, group 2 | increases with erosion (Fig. 13) | "
    << row_value(st, ne, "critical_porosity", "", "no NE") << ", " << group_mean(st, 1, "critical_porosity") << ", "
    << group_mean(st, 2, "critical_porosity") << " |\n\n"
    << "![Fig. 12](triaxial/strength_friction_angle.png)\n![Fig. 13](triaxial/strength_porosity.png)\n\n";
}

void sec_micro(std::ostream& o, const RunFiles& f) {
  o << "## Figure 14: contact force PDF and Zm at the isotropic state\n\n"
    << "Paper: group 1 keeps the PDF and Zm of NE although far looser; LS (n = 0.444) and group 2\n"
    << "differ from NE, Zm falling as porosity rises.\n\n"
    << md_table(CsvTable::read(f.R + "/micro_coordination.csv")) << "\n"
    << md_table(CsvTable::read(f.R + "/micro_force_pdf.csv")) << "\n![force PDF](report/micro_force_pdf.png)\n\n";
  if (!f.have_tx) return;
  o << "## Figure 15: the loose sample LS against the eroded ones\n\n"
    << "Paper: LS has a lower initial stiffness than NE; eroded samples keep NE's initial stiffness.\n"
    << "Ours, secant q/ε_a at ε_a = 0.5 % (the LS row is present when pipelines/loose.mk ran):\n\n"
    << md_table(CsvTable::read(f.R + "/fig15_stiffness.csv")) << "\n";
}

// The seed quantities: one column per seed and mean ± sd (n seeds), from seeds.csv and seed_stats.csv.
void sec_seeds(std::ostream& o, const RunFiles& f, const CsvTable& seeds, const CsvTable& stats) {
  o << "## Seeds: mean ± sd over the runs of this experiment\n\n"
    << "Run A is `" << f.run << "/`; further seeds are complete runs in `" << f.run << "/seed<k>/` (" << seeds.rows()
    << (seeds.rows() == 1 ? " seed" : " seeds") << " here).\nOne row per seed in `seeds.csv`; mean, sd (n − 1) and n "
    << "per column in `seed_stats.csv`. Onset: the first gradient\nwhose last extraction has M_ea/M0 > 0.2 %; "
    << "group 1 / group 2: the eroded sample with the largest i ≤ 1 / i > 1.\n\n| quantity |";
  for (size_t s = 0; s < seeds.rows(); ++s)
    o << " " << (seeds.text(s, "seed_folder") == "." ? std::string("A") : seeds.text(s, "seed_folder")) << " |";
  o << " mean ± sd (n) |\n|---|";
  for (size_t s = 0; s < seeds.rows(); ++s) o << "---|";
  o << "---|\n";
  for (size_t r = 0; r < stats.rows(); ++r) {
    const std::string q = stats.text(r, "quantity");
    o << "| " << q << " |";
    for (size_t s = 0; s < seeds.rows(); ++s)
      o << " " << (seeds.blank(s, q) ? std::string("-") : fmt_g(seeds.number(s, q))) << " |";
    const std::string n = stats.text(r, "n");
    std::string v = n == "0" ? "-" : fmt_g(stats.number(r, "mean"));
    if (!stats.blank(r, "sd")) v += " ± " + fmt_g(stats.number(r, "sd"));
    o << " " << v << " (" << n << ") |\n";
  }
  o << "\n";
}

void sec_targets(std::ostream& o, const std::vector<TargetRow>& rows) {
  o << "## Targets: the paper's values with our tolerances, pass or fail\n\n"
    << "Ours is the mean ± sd over the seeds where seeds exist; shape rows are numeric proxies computed\n"
    << "from run A's curves (volumetric strain compression positive: contraction is ε_v > 0). A row whose\n"
    << "sample was not run says so. A row judged on a mean over seeds passes when the mean and both\n"
    << "ends of mean ± its standard error (sd/√n) meet the tolerance, fails when the mean does not, and is\n"
    << "`unsure` in between: the mean meets it but the seeds scatter too much to say so. The same rows are\n"
    << "in `targets.csv`.\n\n"
    << "| quantity | paper | tolerance | ours | verdict |\n|---|---|---|---|---|\n";
  for (const auto& r : rows)
    o << "| " << r.quantity << " | " << r.paper << " | " << r.tolerance << " | " << r.ours << " | " << r.verdict << " |\n";
  o << "\n";
}

void sec_differ(std::ostream& o, const RunFiles& f, const Numbers& n) {
  o << "## Where we differ from the paper, and why\n\n"
    << "1. **Active erosion.** The ratio of a fine's fluid force to its contact forces scales as\n"
    << "   Π = γw d50 / p0 (the stiffness number E/p0 fixed): here d50 = " << fmt_g(1e3 * n.d50, 3) << " mm, p0 = "
    << pressure_text(n.p0) << ", γw = ρw g = " << fmt_g(n.gamma_w) << " N/m³ (flow.fluid_unit_weight),\n"
    << "   E = " << pressure_text(n.young) << " (dem.young_modulus, E/p0 = " << fmt_g(n.young / n.p0, 3)
    << "), Π = " << fmt_g(n.pi, 3) << ".\n";
  if (n.mea_end < kActiveOnset)
    o << "   The active fines would need gradients of order " << fmt_g(n.dm_median) << " (median) to detach, so up to\n"
      << "   i = " << fmt_g(n.i_end, 10) << " only rattlers and a few nearly unloaded fines go (M_ea/M0 = " << pct(n.mea_end)
      << ") and the\n   sample does not compact (largest ε_v " << pct(n.ev_max)
      << "), where the paper erodes active fines from\n   i ≈ 1 and compacts by 14-15 %.\n";
  else
    o << "   Median critical gradient of the active fines left at the end: " << fmt_g(n.dm_median) << "; M_ea/M0 reached\n"
      << "   " << pct(n.mea_end) << " by i = " << fmt_g(n.i_end, 10) << " (0.2 % passed at i = " << fmt_g(n.onset, 10)
      << "), largest ε_v " << pct(n.ev_max) << ";\n   the paper: active erosion from i ≈ 1, compaction 14-15 %.\n";
  o << "   The paper does not give its grain sizes (Fig. 4 has no scale in the text), nor E; its stress\n"
    << "   level is 100 kPa.";
  if (n.mea_end < kActiveOnset)
    o << " A larger Π (coarser grains or lower stress) is the lever that lets eq. 8 detach\n"
      << "   loaded fines at i ≈ 1.";
  o << "\n";
  if (n.tw_k > 0 && n.tw_f < 0)
    o << "   Compaction: this run's law has an elastic, uncapped twisting moment (α_tw = " << fmt_g(n.tw_k) << "); its moments\n"
      << "   build up over the erosion history and prop up the eroded skeleton.\n";
  if (std::fabs(n.rattlers - 0.38) <= 0.05)
    o << "2. **Rattlers.** " << pct(n.rattlers) << " of the fines' mass, within the paper's 38 ± 5 %; M_e/M0 at\n"
      << "   i ≤ 1 is " << pct(n.me_low) << " (paper: ≥ 25 %).\n";
  else
    o << "2. **Rattlers.** " << pct(n.rattlers) << " of the fines' mass against 38 %: " << (n.rattlers < 0.38 ? "fewer" : "more")
      << " fines are unloaded than in the\n   paper's sample (the PSD and the density that gives the peak strength set "
      << "it). The rattlers are what\n   erodes in group 1 (M_e/M0 at i ≤ 1: " << pct(n.me_low)
      << " against ≥ 25 %), so the porosity rise and the loss of peak\n   strength of group 1 (paper: 37.5° → 30.2°) "
      << "scale with them.\n";
  const CsvTable mc = CsvTable::read(f.R + "/micro_coordination.csv");
  std::string zm;
  for (size_t r = 0; r < mc.rows(); ++r) {
    char b[160];
    std::snprintf(b, sizeof b, "%s%s %.3g (n = %.3f)", r ? ", " : "", mc.text(r, "label").c_str(), mc.number(r, "Zm"),
                  mc.number(r, "porosity"));
    zm += b;
  }
  char slab[64];
  std::snprintf(slab, sizeof slab, "%.4f-%.4f", n.n_slab_min, n.n_slab_max);
  o << "3. **What to compare beyond the numbers above.** Zm at the isotropic state: " << zm << "\n"
    << "   (paper: group 1 keeps NE's Zm although looser, Fig. 14). Slab porosity at " << f.g9 << ": " << slab
    << " (paper:\n   almost identical slabs).\n";
  if (!f.have_tx) return;
  const CsvTable k = CsvTable::read(f.R + "/fig15_stiffness.csv");
  std::string list;
  for (size_t r = 0; r < k.rows(); ++r)
    list += (r ? ", " : "") + k.text(r, "label") + " " + k.text(r, "secant_stiffness_at_0.5pct_MPa");
  o << "   Secant stiffness at ε_a = 0.5 % (MPa): " << list << "\n"
    << "   (paper: eroded samples keep NE's initial stiffness, LS is softer).\n";
}

// Target inputs: seeds.csv, every seed's strength.csv, run A's curves by role.
TargetInputs target_inputs(const RunFiles& f, const std::vector<SeedRun>& seeds, const CsvTable& seeds_table) {
  TargetInputs in;
  in.seeds = seeds_table;
  for (const auto& s : seeds)
    if (is_file(s.folder + "/triaxial/strength.csv")) in.strength.push_back(CsvTable::read(s.folder + "/triaxial/strength.csv"));
  double g1 = -1, g2 = -1;
  for (const auto& t : triaxial_tests(f)) {
    const CsvTable c = CsvTable::read(f.TX + "/" + t + "/triaxial.csv");
    double g = 0;
    if (t == "compress") in.ne = c;
    else if (t.rfind("ls", 0) == 0) in.ls = c;
    else if (t.size() > 1 && t[0] == 'g' && parse_number(t.substr(1), g)) {
      in.eroded.push_back(c);
      if (g <= kGroupBoundary + 1e-9 && g > g1) { g1 = g; in.group1 = c; }
      if (g > kGroupBoundary + 1e-9 && g > g2) { g2 = g; in.group2 = c; }
    }
  }
  return in;
}

void run_report(const AnalyseJob& j) {
  require_one_input(j, "the run's compress.h5");
  const std::string run = !j.p.run.empty() ? j.p.run : fs::path(j.inputs[0]).parent_path().string();
  const RunFiles f = scan_run(run.empty() ? "." : run, j.p.experiment.empty() ? run : j.p.experiment);
  const TestStiffness stiffness = test_stiffness(f);
  make_tables(j, f, stiffness);
  const Numbers n = read_numbers(f);
  const auto seeds = discover_seeds(f.run);
  write_text_atomic(f.run + "/seeds.csv", seeds_csv(seeds));
  const CsvTable seeds_table = CsvTable::read(f.run + "/seeds.csv");
  write_text_atomic(f.run + "/seed_stats.csv", seed_stats_csv(seeds_table));
  const CsvTable stats = CsvTable::read(f.run + "/seed_stats.csv");
  const auto targets = evaluate_targets(target_inputs(f, seeds, seeds_table));
  write_text_atomic(f.run + "/targets.csv", targets_csv(targets));
  std::ostringstream o;
  sec_sample(o, f, n);
  sec_method(o, f);
  sec_erosion(o, f, n);
  sec_structure(o, f, n);
  if (f.have_tx) sec_triaxial(o, f);
  sec_micro(o, f);
  sec_seeds(o, f, seeds_table, stats);
  sec_targets(o, targets);
  if (f.have_tx) {
    // the diagnosis needs NE's test (its porosity is every balance's start): without it, no rows
    const DiagnosisInputs in = diagnosis_inputs(f, stiffness, n.fines_share);
    const bool with_ne = strength_row_ne(in.strength) >= 0;
    const auto rows = with_ne ? diagnose(in) : std::vector<DiagnosisRow>{};
    const std::string d = diagnosis_csv(rows);
    j.write("<run>/report/diagnosis.csv", f.R + "/diagnosis.csv", d.substr(d.find('\n') + 1));
    if (with_ne) o << diagnosis_markdown(rows, in);
    else
      o << "## The rows that fail, in this run's numbers\n\nNot made: run A has no triaxial test of NE "
        << "(`" << f.run << "/compress.h5`), from whose porosity every balance starts.\n\n";
  }
  sec_differ(o, f, n);
  write_text_atomic(j.out, o.str());
}

void run_markdown(const AnalyseJob& j) {
  require_one_input(j, "a CSV file with a header line");
  write_text_atomic(j.out, md_table(CsvTable::read(j.inputs[0])));
}

}  // namespace

AnalyseModule module_markdown() {
  return {"markdown",
          "a CSV table (--in: any CSV with a header line, not a state) as a markdown table (--out); decimal "
          "numbers to 4 significant digits",
          {}, run_markdown};
}

AnalyseModule module_report() {
  return {"report",
          "the experiment's report (--out, markdown: paper Figs. 2-3 and 5-15 with the paper's values beside "
          "ours, the seeds, the Targets with pass/fail, where we differ) from the run folder analyse.run "
          "(default: the folder of --in, the run's compress.h5); its tables and plots go to <run>/report/",
          {{"<run>/seeds.csv", seed_columns(), "one row per seed run (<run>, then <run>/seed<k>)"},
           {"<run>/seed_stats.csv", {"quantity", "mean", "sd", "n"}, "one row per numeric column of seeds.csv"},
           {"<run>/targets.csv", {"quantity", "paper", "tolerance", "ours", "verdict"}, "one row per target"},
           {"<run>/report/fig5.csv",
            {"gradient", "repetition", "Md_over_M0", "Me_step_over_M0", "Mea_step_over_M0", "eroded_count"},
            "the extractions at the gradient nearest to 1.2"},
           {"<run>/report/fig15_stiffness.csv", {"label", "secant_stiffness_at_0.5pct_MPa"}, "one row per triaxial test"},
           {"<run>/report/diagnosis.csv", diagnosis_columns(),
            "run A's triaxial samples: NE, the eroded ones by gradient, LS (lib/report_diagnosis.h)"}},
          run_report};
}

}  // namespace suff
