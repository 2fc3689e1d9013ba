#include "report_targets.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>

#include "report_seeds.h"

namespace suff {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const char* const kNotRun = "not run";

std::string fmt(double v, const char* f = "%.4g") {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// "mean ± sd (n seeds)" of a seeds.csv column, scaled; "" if no seed has it.
std::string ours_of(const MeanSd& m, double scale, const char* unit) {
  if (m.n == 0) return "";
  std::string s = fmt(scale * m.mean) + unit;
  if (m.n > 1) s += " ± " + fmt(scale * m.sd) + unit;
  return s + " (" + std::to_string(m.n) + (m.n == 1 ? " seed)" : " seeds)");
}

MeanSd seed_column(const TargetInputs& in, const std::string& col) {
  std::vector<double> v;
  if (in.seeds && in.seeds->has(col))
    for (size_t r = 0; r < in.seeds->rows(); ++r) v.push_back(in.seeds->blank(r, col) ? kNaN : in.seeds->number(r, col));
  return mean_sd(v);
}

// The verdict on a mean over seeds: "pass" when the mean and both ends of mean ± its standard error
// (sd / sqrt(n)) meet the tolerance, "fail" when the mean does not, "unsure" in between (the mean
// meets it, but the seeds scatter too much to say so).
std::string verdict_of(const MeanSd& m, const std::function<bool(double)>& ok) {
  if (!ok(m.mean)) return "fail";
  if (m.n < 2 || !std::isfinite(m.sd)) return "pass";
  const double se = m.sd / std::sqrt(static_cast<double>(m.n));
  return ok(m.mean - se) && ok(m.mean + se) ? "pass" : "unsure";
}

// A row judged on the mean of a seeds.csv column.
TargetRow seed_row(const TargetInputs& in, const std::string& quantity, const std::string& paper,
                   const std::string& tolerance, const std::string& col, double scale, const char* unit,
                   const std::function<bool(double)>& ok) {
  const MeanSd m = seed_column(in, col);
  if (m.n == 0) return {quantity, paper, tolerance, kNotRun, kNotRun};
  return {quantity, paper, tolerance, ours_of(m, scale, unit), verdict_of(m, ok)};
}

// ε_v while M_ea/M0 < 0.2 %: a seed has no such extraction when its first extraction already passed
// 0.2 % (then its column is blank); if no seed has one, the row says so rather than "not run".
TargetRow strain_before_onset_row(const TargetInputs& in) {
  const std::string q = "ε_v while M_ea/M0 < 0.2 %", paper = "negligible", tol = "< 0.5 %";
  TargetRow r = seed_row(in, q, paper, tol, "max_volumetric_strain_before_onset", 100, " %",
                         [](double x) { return x < 0.005; });
  if (seed_column(in, "max_volumetric_strain_before_onset").n == 0 && seed_column(in, "onset_gradient").n > 0)
    r.ours = "no extraction below 0.2 %: the first one passed it in every seed";
  return r;
}

TargetRow large_strain_row(const TargetInputs& in) {
  std::vector<double> v;
  for (const auto& t : in.strength)
    for (size_t r = 0; r < t.rows(); ++r) v.push_back(t.number(r, "large_strain_q_over_p"));
  const std::string q = "large-strain q/p of every sample", paper = "1.2", tol = "± 0.05 (every sample)";
  if (v.empty()) return {q, paper, tol, kNotRun, kNotRun};
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  const bool ok = *lo >= kPaperLargeStrainRatio - 0.05 - 1e-12 && *hi <= kPaperLargeStrainRatio + 0.05 + 1e-12;
  return {q, paper, tol, fmt(*lo) + " – " + fmt(*hi) + " (" + std::to_string(v.size()) + " samples)", ok ? "pass" : "fail"};
}

TargetRow onset_row(const TargetInputs& in) {
  const std::string q = "gradient where M_ea/M0 passes 0.2 %", paper = "about 1", tol = "0.8 – 1.4";
  if (!in.seeds || in.seeds->rows() == 0) return {q, paper, tol, kNotRun, kNotRun};
  const MeanSd m = seed_column(in, "onset_gradient");
  const size_t n = in.seeds->rows();
  if (m.n == 0) return {q, paper, tol, "never passed (" + std::to_string(n) + (n == 1 ? " seed)" : " seeds)"), "fail"};
  std::string ours = ours_of(m, 1, "");
  if (m.n < n) ours += "; never passed in " + std::to_string(n - m.n) + " of " + std::to_string(n) + " seeds";
  if (m.n < n) return {q, paper, tol, ours, "fail"};
  return {q, paper, tol, ours, verdict_of(m, [](double g) { return g >= 0.8 - 1e-12 && g <= 1.4 + 1e-12; })};
}

TargetRow group2_peak_row(const TargetInputs& in) {
  const std::string q = "group 2 (i > 1): peak φ", paper = "between group 1's and NE's", tol = "group 1 < group 2 < NE (means)";
  const MeanSd g1 = seed_column(in, "group1_peak_friction_angle_deg"), g2 = seed_column(in, "group2_peak_friction_angle_deg"),
               ne = seed_column(in, "NE_peak_friction_angle_deg");
  if (g1.n == 0 || g2.n == 0 || ne.n == 0) return {q, paper, tol, kNotRun, kNotRun};
  const std::string ours = ours_of(g2, 1, "°") + "; group 1 " + fmt(g1.mean) + "°, NE " + fmt(ne.mean) + "°";
  return {q, paper, tol, ours, g1.mean < g2.mean && g2.mean < ne.mean ? "pass" : "fail"};
}

TargetRow group1_shape_row(const TargetInputs& in) {
  const std::string q = "group 1 shape", paper = "early peak, softening, then contraction from ε_a ≈ 5 %",
                    tol = "ε_v(end) > 0 and > ε_v(ε_a = 5 %)";
  if (!in.group1) return {q, paper, tol, kNotRun, kNotRun};
  const double e5 = strain_at(*in.group1, 0.05), end = strain_at(*in.group1, INFINITY);
  if (std::isnan(e5)) return {q, paper, tol, "test shorter than ε_a = 5 %", kNotRun};
  return {q, paper, tol, "ε_v " + fmt(e5) + " at ε_a = 5 %, " + fmt(end) + " at the end", end > 0 && end > e5 ? "pass" : "fail"};
}

TargetRow group2_shape_row(const TargetInputs& in) {
  const std::string q = "group 2 shape", paper = "contraction, then slight dilation",
                    tol = "max ε_v > 0, ε_v(end) < max − 1e-4, ε_v(end) > 0";
  if (!in.group2) return {q, paper, tol, kNotRun, kNotRun};
  const auto ev = in.group2->numbers("volumetric_strain");
  if (ev.empty()) return {q, paper, tol, kNotRun, kNotRun};
  const double mx = *std::max_element(ev.begin(), ev.end()), end = ev.back();
  return {q, paper, tol, "max ε_v " + fmt(mx) + ", at the end " + fmt(end),
          mx > 0 && end < mx - 1e-4 && end > 0 ? "pass" : "fail"};
}

TargetRow critical_porosity_row(const TargetInputs& in) {
  const std::string q = "n at critical state", paper = "rising with the eroded mass (Fig. 13)",
                    tol = "every eroded n_cs > NE's; cov(M_e/M0, n_cs) > 0";
  std::vector<std::pair<double, double>> pts;  // (Me, n_cs) of NE and the eroded samples, every seed
  bool all_above = true, any_eroded = false;
  for (const auto& t : in.strength) {
    const int ne = strength_row_ne(t);
    if (ne < 0) continue;
    const double ncs_ne = t.number(ne, "critical_porosity");
    pts.emplace_back(0.0, ncs_ne);
    for (size_t r = 0; r < t.rows(); ++r) {
      if (std::isnan(label_gradient(t.text(r, "label")))) continue;
      any_eroded = true;
      const double n = t.number(r, "critical_porosity");
      all_above = all_above && n > ncs_ne;
      pts.emplace_back(t.number(r, "Me_over_M0"), n);
    }
  }
  if (!any_eroded) return {q, paper, tol, kNotRun, kNotRun};
  double mx = 0, my = 0, c = 0;
  for (auto [x, y] : pts) { mx += x; my += y; }
  mx /= pts.size(); my /= pts.size();
  for (auto [x, y] : pts) c += (x - mx) * (y - my);
  return {q, paper, tol, std::string(all_above ? "every eroded sample above NE" : "an eroded sample at or below NE") +
                             ", covariance " + fmt(c / pts.size()),
          all_above && c > 0 ? "pass" : "fail"};
}

TargetRow ls_row(const TargetInputs& in) {
  const std::string q = "LS (n ≈ 0.444): initial stiffness", paper = "clearly below NE's and the eroded samples'",
                    tol = "secant q/ε_a at ε_a = 0.5 % < 0.7 × the smallest of the others";
  if (!in.ls || !in.ne) return {q, paper, tol, kNotRun, kNotRun};
  double others = secant_stiffness(*in.ne, 0.005);
  for (const auto& e : in.eroded) others = std::min(others, secant_stiffness(e, 0.005));
  const double k = secant_stiffness(*in.ls, 0.005);
  if (std::isnan(k) || std::isnan(others)) return {q, paper, tol, "a test shorter than ε_a = 0.5 %", kNotRun};
  return {q, paper, tol, "LS " + fmt(k / 1e6) + " MPa, the others ≥ " + fmt(others / 1e6) + " MPa",
          k < 0.7 * others ? "pass" : "fail"};
}

}  // namespace

double secant_stiffness(const CsvTable& c, double ea) {
  for (size_t r = 0; r < c.rows(); ++r) {
    const double a = c.number(r, "axial_strain");
    if (a >= ea) return c.number(r, "q_Pa") / a;
  }
  return kNaN;
}

double strain_at(const CsvTable& c, double ea) {
  if (c.rows() == 0) return kNaN;
  if (std::isinf(ea)) return c.number(c.rows() - 1, "volumetric_strain");
  for (size_t r = 0; r < c.rows(); ++r)
    if (c.number(r, "axial_strain") >= ea) return c.number(r, "volumetric_strain");
  return kNaN;
}

std::vector<TargetRow> evaluate_targets(const TargetInputs& in) {
  auto within = [](double target, double tol) { return [=](double x) { return std::fabs(x - target) <= tol + 1e-12; }; };
  std::vector<TargetRow> v;
  v.push_back(seed_row(in, "NE peak friction angle", "37.5°", "± 1°", "NE_peak_friction_angle_deg", 1, "°", within(37.5, 1)));
  v.push_back(large_strain_row(in));
  v.push_back(seed_row(in, "rattlers, share of the fines' mass at the isotropic state", "38 %", "± 5 %",
                       "rattler_fines_mass_share", 100, " %", within(0.38, 0.05)));
  v.push_back(seed_row(in, "M_e/M0 at i ≤ 1 (mostly rattlers)", "≥ 25 %", "≥ 25 %", "Me_cum_over_M0_at_i_le_1", 100, " %",
                       [](double x) { return x >= kPaperErodedAtOne; }));
  v.push_back(onset_row(in));
  v.push_back(strain_before_onset_row(in));
  const MeanSd last = seed_column(in, "final_gradient");
  v.push_back(seed_row(in, "ε_v at the end of the schedule (i = 5; this run's last i = " + fmt(last.mean) + ")",
                       "14-15 %", "≥ 10 %", "final_volumetric_strain", 100, " %", [](double x) { return x >= 0.10; }));
  v.push_back(seed_row(in, "group 1 (i ≤ 1): porosity", "0.46", "± 0.01", "group1_initial_porosity", 1, "", within(kPaperGroup1Porosity, 0.01)));
  v.push_back(seed_row(in, "group 1 (i ≤ 1): peak φ", "30.2°", "± 2°", "group1_peak_friction_angle_deg", 1, "°", within(30.2, 2)));
  v.push_back(seed_row(in, "group 2 (i > 1): porosity", "0.43", "± 0.01", "group2_initial_porosity", 1, "", within(kPaperGroup2Porosity, 0.01)));
  v.push_back(group2_peak_row(in));
  v.push_back(group1_shape_row(in));
  v.push_back(group2_shape_row(in));
  v.push_back(critical_porosity_row(in));
  v.push_back(ls_row(in));
  return v;
}

std::string targets_csv(const std::vector<TargetRow>& rows) {
  auto safe = [](std::string s) {
    std::replace(s.begin(), s.end(), ',', ';');
    return s;
  };
  std::string o = "quantity,paper,tolerance,ours,verdict\n";
  for (const auto& r : rows)
    o += safe(r.quantity) + "," + safe(r.paper) + "," + safe(r.tolerance) + "," + safe(r.ours) + "," + r.verdict + "\n";
  return o;
}

}  // namespace suff
