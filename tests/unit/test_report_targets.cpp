// The seed quantities and the Targets table of the report (lib/report_seeds.h, report_targets.h) on
// hand-made CSV inputs: a passing row, a failing row, a row whose sample was not run, and the
// summary-table rules (onset, M_e at i <= 1, strain before the onset).
#include <gtest/gtest.h>

#include <cmath>

#include "csv_table.h"
#include "report_seeds.h"
#include "report_targets.h"

using namespace suff;

namespace {
const TargetRow& row(const std::vector<TargetRow>& v, const std::string& start) {
  for (const auto& r : v)
    if (r.quantity.rfind(start, 0) == 0) return r;
  throw std::runtime_error("no target row " + start);
}

// Two seeds: NE peaks 37.2 and 38.0 (mean 37.6: pass), group 1 porosity 0.44 and 0.45 (fail),
// no group-2 sample (not run).
CsvTable hand_made_seeds() {
  std::string header;
  for (const auto& c : seed_columns()) header += (header.empty() ? "" : ",") + c;
  std::string text = header + "\n";
  for (const char* v : {"37.2", "38.0"}) {
    std::string line;
    for (const auto& c : seed_columns()) {
      std::string cell;
      if (c == "seed_folder") cell = std::string(v) == "37.2" ? "." : "seed2";
      if (c == "NE_peak_friction_angle_deg") cell = v;
      if (c == "group1_initial_porosity") cell = std::string(v) == "37.2" ? "0.44" : "0.45";
      if (c == "onset_gradient") cell = std::string(v) == "37.2" ? "1" : "1.2";
      line += (line.empty() && c == "seed_folder" ? "" : ",") + cell;
    }
    text += line + "\n";
  }
  return CsvTable::parse(text, "seeds.csv");
}
}  // namespace

// Seeds at 0.4, 2.0 and 0.4: the mean 0.93 is inside 0.8-1.4 but mean ± se (0.53) is not: unsure.
// Seeds at 0.9, 1.1, 1.3: 1.1 ± 0.115, inside: pass. Seeds at 0.4, 0.6, 0.5: 0.5, outside: fail.
TEST(ReportTargets, MeanInsideButSeedsScatterIsUnsure) {
  for (const auto& [cells, verdict] : std::vector<std::pair<std::vector<const char*>, const char*>>{
           {{"0.4", "2.0", "0.4"}, "unsure"}, {{"0.9", "1.1", "1.3"}, "pass"}, {{"0.4", "0.6", "0.5"}, "fail"}}) {
    std::string header;
    for (const auto& c : seed_columns()) header += (header.empty() ? "" : ",") + c;
    std::string text = header + "\n";
    int k = 0;
    for (const char* v : cells) {
      std::string line;
      for (const auto& c : seed_columns()) {
        std::string cell;
        if (c == "seed_folder") cell = k == 0 ? "." : "seed" + std::to_string(k + 1);
        if (c == "onset_gradient") cell = v;
        line += (c == "seed_folder" ? "" : ",") + cell;
      }
      text += line + "\n";
      ++k;
    }
    TargetInputs in;
    in.seeds = CsvTable::parse(text, "seeds.csv");
    EXPECT_EQ(row(evaluate_targets(in), "gradient where M_ea/M0 passes").verdict, verdict) << cells[0];
  }
}

TEST(ReportTargets, PassFailAndNotRun) {
  TargetInputs in;
  in.seeds = hand_made_seeds();
  const auto rows = evaluate_targets(in);
  const auto& ne = row(rows, "NE peak friction angle");
  EXPECT_EQ(ne.verdict, "pass");
  EXPECT_EQ(ne.ours, "37.6° ± 0.5657° (2 seeds)");
  const auto& g1 = row(rows, "group 1 (i ≤ 1): porosity");
  EXPECT_EQ(g1.verdict, "fail");  // mean 0.445, outside 0.46 ± 0.01
  EXPECT_EQ(row(rows, "gradient where M_ea/M0 passes").verdict, "pass");  // 1.1 ± 0.1 (se): inside 0.8-1.4
  for (const char* q : {"group 2 (i > 1): porosity", "group 2 (i > 1): peak", "group 1 shape", "group 2 shape",
                        "LS (n", "large-strain q/p", "n at critical state"}) {
    EXPECT_EQ(row(rows, q).verdict, "not run") << q;
    EXPECT_EQ(row(rows, q).ours, "not run") << q;
  }
  // onsets present but no seed has an extraction below 0.2 %: said so, not "not run" in ours
  EXPECT_EQ(row(rows, "ε_v while M_ea/M0 < 0.2 %").ours, "no extraction below 0.2 %: the first one passed it in every seed");
  EXPECT_EQ(row(rows, "ε_v while M_ea/M0 < 0.2 %").verdict, "not run");
  // a target CSV row per target, verdict last
  const auto t = CsvTable::parse(targets_csv(rows), "targets.csv");
  EXPECT_EQ(t.rows(), rows.size());
  EXPECT_EQ(t.text(0, "verdict"), "pass");
}

TEST(ReportTargets, ShapeRowsFromCurves) {
  TargetInputs in;
  // group 1: ev 0.01 at ea = 5 %, 0.03 at the end: contraction from 5 % (pass)
  in.group1 = CsvTable::parse("axial_strain,volumetric_strain,q_Pa\n0,0,0\n0.05,0.01,1\n0.2,0.03,1\n", "g1.csv");
  // group 2: ev rises to 0.02 and stays: no dilation (fail)
  in.group2 = CsvTable::parse("axial_strain,volumetric_strain,q_Pa\n0,0,0\n0.05,0.02,1\n0.2,0.02,1\n", "g2.csv");
  const auto rows = evaluate_targets(in);
  EXPECT_EQ(row(rows, "group 1 shape").verdict, "pass");
  EXPECT_EQ(row(rows, "group 2 shape").verdict, "fail");
  // LS stiffness: 2 MPa against NE's 10 MPa at ea = 0.5 % (pass), then 8 MPa (fail)
  in.ne = CsvTable::parse("axial_strain,volumetric_strain,q_Pa\n0.005,0,50000\n", "ne.csv");
  in.ls = CsvTable::parse("axial_strain,volumetric_strain,q_Pa\n0.005,0,10000\n", "ls.csv");
  EXPECT_EQ(row(evaluate_targets(in), "LS (n").verdict, "pass");
  in.ls = CsvTable::parse("axial_strain,volumetric_strain,q_Pa\n0.005,0,40000\n", "ls.csv");
  EXPECT_EQ(row(evaluate_targets(in), "LS (n").verdict, "fail");
}

TEST(ReportSeeds, SummaryRulesAndStats) {
  // gradient 0.5 (two repetitions), 1.0, 1.5: M_ea/M0 passes 0.2 % at the extraction of i = 1.0,
  // the last (and only) row of that gradient, so the onset is 1.0.
  const auto s = CsvTable::parse(
      "gradient,Me_cum_over_M0,Mea_cum_over_M0,volumetric_strain\n"
      "0.5,0.2,0,0.001\n0.5,0.21,0.001,0.002\n1,0.25,0.003,0.004\n1.5,0.3,0.01,0.05\n",
      "summary.csv");
  EXPECT_DOUBLE_EQ(onset_gradient(s), 1.0);
  EXPECT_DOUBLE_EQ(eroded_at_most_gradient_one(s), 0.25);
  EXPECT_DOUBLE_EQ(strain_before_onset(s), 0.002);
  const auto never = CsvTable::parse("gradient,Me_cum_over_M0,Mea_cum_over_M0,volumetric_strain\n2,0.1,0.001,0\n", "n.csv");
  EXPECT_TRUE(std::isnan(onset_gradient(never)));
  EXPECT_TRUE(std::isnan(eroded_at_most_gradient_one(never)));
  // strength rows: NE, groups by the largest gradient on each side of 1
  const auto st = CsvTable::parse("label,x\nnot eroded (compress),1\ni = 0.4,2\ni = 1,3\ni = 1.6,4\ni = 3,5\nLS,6\n", "st.csv");
  EXPECT_EQ(strength_row_ne(st), 0);
  EXPECT_EQ(strength_row_group(st, 1), 2);
  EXPECT_EQ(strength_row_group(st, 2), 4);
  EXPECT_EQ(strength_row_ls(st), 5);
  EXPECT_EQ(strength_row_ls(CsvTable::parse("label\nnot eroded (compress)\nnot eroded (ls_compress)\n", "u")), 1);
  // mean, sd (n - 1) and n per column, blanks left out
  const auto stats = CsvTable::parse(seed_stats_csv(CsvTable::parse("seed_folder,a,b\n.,1,\nseed2,3,5\n", "s.csv")), "st");
  EXPECT_EQ(stats.text(0, "quantity"), "a");
  EXPECT_DOUBLE_EQ(stats.number(0, "mean"), 2);
  EXPECT_NEAR(stats.number(0, "sd"), std::sqrt(2.0), 1e-9);  // written to 10 digits
  EXPECT_EQ(stats.text(0, "n"), "2");
  // three equal values whose floating mean is not exactly 0.4: sd 0 exactly, mean the value
  const MeanSd eq = mean_sd({0.4, 0.4, 0.4});
  EXPECT_EQ(eq.mean, 0.4);
  EXPECT_EQ(eq.sd, 0.0);
  EXPECT_EQ(eq.n, 3);
  EXPECT_DOUBLE_EQ(stats.number(1, "mean"), 5);
  EXPECT_TRUE(stats.blank(1, "sd"));
  EXPECT_EQ(stats.text(1, "n"), "1");
}
