#include "report_diagnosis.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "errors.h"
#include "report_markdown.h"
#include "report_seeds.h"
#include "report_targets.h"
#include "stage_triaxial.h"

namespace suff {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kCollapseStrain = 0.01;  // ε_v that marks the collapse in the onset reading

bool same_role(const DiagnosisRow& d, const std::string& role) {
  if (std::isnan(d.gradient)) return d.role == role;
  const double g = label_gradient(role);
  return !std::isnan(g) && std::fabs(g - d.gradient) < 1e-6;
}

std::string cell(double v) { return std::isnan(v) ? "" : fmt_g(v, 10); }

const DiagnosisRow* find(const std::vector<DiagnosisRow>& rows, bool (*pick)(const DiagnosisRow&)) {
  const DiagnosisRow* best = nullptr;
  for (const auto& r : rows)
    if (pick(r)) best = &r;  // the last: the largest gradient of the group
  return best;
}

bool is_ne(const DiagnosisRow& r) { return r.role == "NE"; }
bool is_ls(const DiagnosisRow& r) { return r.role == "LS"; }
bool is_group1(const DiagnosisRow& r) { return !std::isnan(r.gradient) && r.gradient <= kGroupBoundary + 1e-9; }
bool is_group2(const DiagnosisRow& r) { return !std::isnan(r.gradient) && r.gradient > kGroupBoundary + 1e-9; }

}  // namespace

std::vector<DiagnosisRow> diagnose(const DiagnosisInputs& in) {
  const CsvTable& st = in.strength;
  const int ne = strength_row_ne(st), ls = strength_row_ls(st);
  if (ne < 0) throw InputError(st.origin() + ": no row of NE (label \"not eroded (compress)\" or \"NE\")");
  auto base = [&](int r, const std::string& role, double g) {
    DiagnosisRow d;
    d.role = role;
    d.gradient = g;
    d.porosity = st.number(r, "initial_porosity");
    d.peak = st.number(r, "peak_friction_angle_deg");
    d.large = st.number(r, "large_strain_friction_angle_deg");
    return d;
  };
  std::vector<DiagnosisRow> rows;
  const double n_ne = st.number(ne, "initial_porosity");
  rows.push_back(base(ne, "NE", kNaN));
  rows.back().porosity_balance = n_ne;
  rows.back().ne_porosity_needed = kNaN;
  std::vector<DiagnosisRow> eroded;
  for (size_t r = 0; r < st.rows(); ++r) {
    const double g = label_gradient(st.text(r, "label"));
    if (std::isnan(g)) continue;
    DiagnosisRow d = base(static_cast<int>(r), st.text(r, "label"), g);
    d.me = st.number(r, "Me_over_M0");
    d.solid_share = in.fines_share * d.me;
    d.volumetric_strain = last_at_or_below(in.summary, "volumetric_strain", g);  // its gradient's final state
    d.porosity_balance = 1 - (1 - n_ne) * (1 - d.solid_share) / (1 - d.volumetric_strain);
    const double np = g <= kGroupBoundary + 1e-9 ? kPaperGroup1Porosity : kPaperGroup2Porosity;
    d.ne_porosity_needed = 1 - (1 - np) * (1 - d.volumetric_strain) / (1 - d.solid_share);
    eroded.push_back(d);
  }
  std::sort(eroded.begin(), eroded.end(), [](const DiagnosisRow& a, const DiagnosisRow& b) { return a.gradient < b.gradient; });
  rows.insert(rows.end(), eroded.begin(), eroded.end());
  if (ls >= 0) {
    rows.push_back(base(ls, "LS", kNaN));
    rows.back().porosity_balance = rows.back().ne_porosity_needed = kNaN;
  }
  for (auto& d : rows) {
    d.zm = d.stiffness = kNaN;
    if (in.coordination)
      for (size_t r = 0; r < in.coordination->rows(); ++r)
        if (same_role(d, in.coordination->text(r, "label"))) d.zm = in.coordination->number(r, "Zm");
    for (const auto& [role, k] : in.stiffness)
      if (same_role(d, role)) d.stiffness = k;
  }
  return rows;
}

const std::vector<std::string>& diagnosis_columns() {
  static const std::vector<std::string> c = {
      "role", "gradient", "initial_porosity", "Me_over_M0", "eroded_solid_share", "volumetric_strain",
      "porosity_from_balance", "NE_porosity_for_paper_group", "Zm", "secant_stiffness_at_0.5pct_MPa",
      "peak_friction_angle_deg", "large_strain_friction_angle_deg", "peak_minus_large_strain_deg"};
  return c;
}

std::string diagnosis_csv(const std::vector<DiagnosisRow>& rows) {
  std::string o;
  for (const auto& c : diagnosis_columns()) o += (o.empty() ? "" : ",") + c;
  o += "\n";
  for (const auto& d : rows)
    o += d.role + "," + cell(d.gradient) + "," + cell(d.porosity) + "," + cell(d.me) + "," + cell(d.solid_share) + "," +
         cell(d.volumetric_strain) + "," + cell(d.porosity_balance) + "," + cell(d.ne_porosity_needed) + "," + cell(d.zm) +
         "," + cell(d.stiffness / 1e6) + "," + cell(d.peak) + "," + cell(d.large) + "," + cell(d.peak - d.large) + "\n";
  return o;
}

std::string diagnosis_markdown(const std::vector<DiagnosisRow>& rows, const DiagnosisInputs& in) {
  std::ostringstream o;
  const DiagnosisRow* ne = find(rows, is_ne);
  const DiagnosisRow *g1 = find(rows, is_group1), *g2 = find(rows, is_group2), *ls = find(rows, is_ls);
  o << "## The rows that fail, in this run's numbers\n\n"
    << "Run A's triaxial samples (`report/diagnosis.csv`): the porosity before shearing and from the mass\n"
    << "balance, the eroded share of the solid m, ε_v of the erosion, Zm, the secant stiffness at ε_a = 0.5 %,\n"
    << "the peak and large-strain friction angles.\n\n"
    << md_table(CsvTable::parse(diagnosis_csv(rows), "diagnosis.csv")) << "\n";

  // Porosity.
  double worst = 0;
  for (const auto& d : rows)
    if (!std::isnan(d.porosity_balance)) worst = std::max(worst, std::fabs(d.porosity_balance - d.porosity));
  const double paper_ne = 1 - (1 - kPaperGroup1Porosity) / (1 - kPaperErodedAtOne * in.fines_share);
  o << "**Porosity (the group porosity rows).** A sample's porosity is NE's (" << fmt_g(ne->porosity)
    << "), less the eroded share of the solid\nm = (M0/M_solid) M_e/M0 (M0/M_solid = " << fmt_g(in.fines_share)
    << " here), over the compaction: n = 1 − (1 − n_NE)(1 − m)/(1 − ε_v).\nThe balance reproduces every sample's porosity to "
    << fmt_g(worst, 2) << ".";
  for (const DiagnosisRow* g : {g1, g2})
    if (g)
      o << " At " << g->role << " (m = " << fmt_g(g->solid_share, 3) << ", ε_v = " << pct(g->volumetric_strain)
        << ") the paper's " << (g == g1 ? fmt_g(kPaperGroup1Porosity) : fmt_g(kPaperGroup2Porosity))
        << " needs an NE at n = " << fmt_g(g->ne_porosity_needed, 3) << ".";
  o << "\nThe paper's own figures, at least " << pct(kPaperErodedAtOne) << " of M0 eroded by i = 1 without a change of volume "
    << "and group 1\nat n = " << fmt_g(kPaperGroup1Porosity) << ", put its NE at n ≤ " << fmt_g(paper_ne, 3)
    << " for this fines share; ours is " << fmt_g(ne->porosity, 3) << ".";
  if (ne->porosity > paper_ne + 0.01)
    o << " The groups are loose because\nNE is. The calibration record found no skeleton that dense that "
      << "compacts when its fines go: taking\n10 % of M0 of load-bearing fines out of the narrow PSD at n 0.395 "
      << "compacts it by 0.55 %, at n 0.436 by\n5.2 % (`data/paper/calibration.md`, \"Why the eroded skeleton "
      << "holds\"), so a preparation that meets\nthese rows fails the compaction rows.";
  o << "\n\n";

  // Stiffness against Zm.
  std::vector<const DiagnosisRow*> k;
  for (const auto& d : rows)
    if (!std::isnan(d.stiffness) && !std::isnan(d.zm)) k.push_back(&d);
  if (k.size() >= 2) {
    int agree = 0, pairs = 0;
    for (size_t a = 0; a < k.size(); ++a)
      for (size_t b = a + 1; b < k.size(); ++b) {
        ++pairs;
        agree += (k[a]->stiffness - k[b]->stiffness) * (k[a]->zm - k[b]->zm) > 0;
      }
    o << "**Initial stiffness (the LS row).** Secant q/ε_a at 0.5 % against Zm:";
    for (size_t a = 0; a < k.size(); ++a)
      o << (a ? "," : "") << " " << k[a]->role << " " << fmt_g(k[a]->stiffness / 1e6, 3) << " MPa (Zm " << fmt_g(k[a]->zm, 3)
        << ", n " << fmt_g(k[a]->porosity, 3) << ")";
    o << ".\nThe stiffness ranks with Zm in " << agree << " of " << pairs << " pairs of samples.";
    if (ls && !std::isnan(ls->zm)) {
      std::string below;
      for (const auto* d : k)
        if (d != ls && d->zm <= ls->zm) below += (below.empty() ? "" : ", ") + d->role;
      if (!below.empty())
        o << " LS (Zm " << fmt_g(ls->zm, 3) << ", n " << fmt_g(ls->porosity, 3) << ") cannot be clearly softer than "
          << below << ",\nwhose Zm is at most LS's: the paper's group 2 (n 0.435-0.439) is denser than its LS (0.444), so "
          << "this row\nfollows the porosity rows.";
    }
    o << "\n\n";
  }

  // Peak against the large-strain angle.
  o << "**Peak against the large-strain strength (the NE peak, large-strain q/p and group-2 rows).** Peak −\n"
    << "large-strain angle:";
  bool first = true;
  for (const auto& d : rows) {
    o << (first ? "" : ",") << " " << d.role << " " << fmt_g(d.peak, 3) << "° − " << fmt_g(d.large, 3) << "° = "
      << fmt_g(d.peak - d.large, 2) << "°";
    first = false;
  }
  o << ". The paper's large-strain q/p of " << fmt_g(kPaperLargeStrainRatio) << " is "
    << fmt_g(friction_angle_from_stress_ratio(kPaperLargeStrainRatio), 3) << "° for every sample.";
  if (g2 && g2->peak >= ne->peak - 1e-9 && g2->peak - g2->large < ne->peak - ne->large)
    o << " Group 2 reaches NE's peak with less of it\ncarried by dilatancy (" << fmt_g(g2->peak - g2->large, 2) << "° against "
      << fmt_g(ne->peak - ne->large, 2) << "°): its large-strain angle is " << fmt_g(g2->large - ne->large, 2)
      << "° above NE's, and that,\nnot density, lifts it.";
  o << " The calibration record found the large-strain ratio set by the rolling friction η_r\nalone (1.38 at "
    << "η_r 0.3 and 1.48 at 0.4, at two densities): 1.2 needs η_r near 0.2, where NE peaks near 33°, and\nη_r 0.4 "
    << "lifts NE to 38° but group 1 as much, and stops one seed in three collapsing\n(`data/paper/calibration.md`, "
    << "session 16).\n\n";

  // Onset against compaction.
  const double onset = onset_gradient(in.summary), collapse = first_gradient_strained(in.summary, kCollapseStrain);
  o << "**Onset against compaction (the onset row).** ";
  if (std::isnan(onset))
    o << "M_ea/M0 never passed " << pct(kActiveOnset) << ".";
  else {
    o << "M_ea/M0 passed " << pct(kActiveOnset) << " at i = " << fmt_g(onset) << "; ";
    if (std::isnan(collapse))
      o << "ε_v never passed " << pct(kCollapseStrain) << ".";
    else
      o << "ε_v passed " << pct(kCollapseStrain) << " at i = " << fmt_g(collapse) << ", " << fmt_g(collapse / onset, 2)
        << " times later (the paper:\nboth from about i = 1).";
  }
  o << " The calibration record found that in this model the skeleton holds until about a\ntenth of M0 of active "
    << "fines has gone, then collapses. At 2,000 particles the scales whose onset is near\ni = 1 (× 100-200 on session 8's "
    << "preparation) compact by less than 0.2 % by i = 5; at 10,000 a smaller\nscale does not move the onset (× 150: "
    << "i = 0.4 and 0.2), because the first active fines to leave are\nheld by a few weak contacts "
    << "(`data/paper/calibration.md`, sessions 8, 12 and 15).\n\n";
  return o.str();
}

}  // namespace suff
