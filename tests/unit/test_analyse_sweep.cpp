// The scale sweep's table (analyse.what=sweep, lib/analyse_sweep.h) on hand-made inputs: the two
// onset rules on summary tables, the grouping by Pi with mean / sd / n, the module end to end on run
// folders made of pack states (config, p0, a flow state's unit weight or its default), and the error
// bars of lib/plot.h.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "analyse_registry.h"
#include "analyse_sweep.h"
#include "csv_table.h"
#include "errors.h"
#include "plot.h"
#include "report_seeds.h"
#include "stage_analyse.h"
#include "stage_pack.h"
#include "state_io.h"

using namespace suff;
namespace fs = std::filesystem;

namespace {

const char* kSummaryHeader = "gradient,Mea_cum_over_M0,Me_cum_over_M0,volumetric_strain,porosity\n";

// Fines eroded at the first gradient (0.003 > 0.2 %: onset 0.2), then +0.001 at 0.4 (below the
// increment), +0.0021 at 0.6 over the first gradient's value: increment onset 0.6. The first
// gradient's first row (0.0005) is below 0.2 %: a gradient's value is that of its last row.
CsvTable active_run() {
  return CsvTable::parse(std::string(kSummaryHeader) +
                             "0.2,0.0005,0.2,0,0.40\n"
                             "0.2,0.003,0.25,0.0001,0.41\n"
                             "0.4,0.004,0.26,0.0002,0.41\n"
                             "0.6,0.0051,0.27,0.001,0.41\n"
                             "0.6,0.0051,0.27,0.001,0.41\n"
                             "1.0,0.009,0.28,0.002,0.42\n"
                             "2.0,0.05,0.33,0.02,0.43\n",
                         "active/summary.csv");
}

// Nothing active ever passes 0.2 %, nor its increment.
CsvTable inactive_run() {
  return CsvTable::parse(std::string(kSummaryHeader) +
                             "0.4,0.001,0.21,0,0.40\n"
                             "1.0,0.0015,0.22,0,0.40\n"
                             "5.0,0.0019,0.23,0.00001,0.40\n",
                         "inactive/summary.csv");
}

std::string header_of(const std::vector<std::string>& cols) {
  std::string h;
  for (const auto& c : cols) h += (h.empty() ? "" : ",") + c;
  return h + "\n";
}

std::string read_text(const std::string& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace

TEST(AnalyseSweep, OnsetRules) {
  const CsvTable a = active_run();
  EXPECT_DOUBLE_EQ(onset_gradient(a), 0.2);
  EXPECT_DOUBLE_EQ(mea_first_gradient(a), 0.003);
  EXPECT_DOUBLE_EQ(onset_increment_gradient(a), 0.6);
  const CsvTable b = inactive_run();
  EXPECT_TRUE(std::isnan(onset_gradient(b)));
  EXPECT_TRUE(std::isnan(onset_increment_gradient(b)));  // 0.0019 - 0.001 < 0.002
  EXPECT_DOUBLE_EQ(mea_first_gradient(b), 0.001);
  // no onset at the first gradient, increment onset where the absolute one is
  const CsvTable c = CsvTable::parse(std::string(kSummaryHeader) +
                                         "0.5,0,0.1,0,0.4\n1.0,0.001,0.1,0,0.4\n1.5,0.0025,0.1,0,0.4\n",
                                     "c/summary.csv");
  EXPECT_DOUBLE_EQ(onset_gradient(c), 1.5);
  EXPECT_DOUBLE_EQ(onset_increment_gradient(c), 1.5);
  // one gradient only: no increment onset
  const CsvTable d = CsvTable::parse(std::string(kSummaryHeader) + "1.0,0.01,0.1,0,0.4\n", "d/summary.csv");
  EXPECT_DOUBLE_EQ(onset_gradient(d), 1.0);
  EXPECT_TRUE(std::isnan(onset_increment_gradient(d)));
  // the summary cells of a run's row, blank where no onset
  const auto cells = sweep_summary_cells(a);
  EXPECT_EQ(cells, (std::vector<std::string>{"0.2", "0.6", "0.003", "0.28", "0.05", "0.33", "0.02", "0.43"}));
  const auto none = sweep_summary_cells(b);
  EXPECT_EQ(none[0], "");
  EXPECT_EQ(none[1], "");
  EXPECT_THROW(sweep_summary_cells(CsvTable::parse(kSummaryHeader, "empty/summary.csv")), InputError);
}

TEST(AnalyseSweep, GroupsByPi) {
  // Rows unsorted; Pi 0.01 three times (one of them 1e-12 off), 0.1 twice (one without any onset),
  // 1 once.
  std::string t = header_of(sweep_columns());
  auto row = [&](const char* folder, const char* pi, const char* onset, const char* inc, const char* mea, const char* ev) {
    t += std::string(folder) + ",1,1,0.0004,100," + "9810," + pi + "," + onset + "," + inc + ",0.003,0.25," + mea +
         ",0.3," + ev + ",0.4\n";
  };
  row("f10_s1", "0.1", "0.2", "1.2", "0.02", "0.01");
  row("f1_s1", "0.01", "0.2", "3", "0.004", "0");
  row("f1_s2", "0.01000000000001", "0.4", "", "0.003", "0");
  row("f100_s1", "1", "0.2", "0.6", "0.1", "0.1");
  row("f10_s2", "0.1", "", "", "0.03", "0.03");
  row("f1_s3", "0.01", "0.2", "5", "0.005", "0.003");
  const CsvTable runs = CsvTable::parse(t, "sweep.csv");
  const CsvTable g = CsvTable::parse(header_of(sweep_by_pi_columns()) + sweep_by_pi_rows(runs), "sweep_by_Pi.csv");
  ASSERT_EQ(g.rows(), 3u);
  EXPECT_DOUBLE_EQ(g.number(0, "Pi"), 0.01);
  EXPECT_DOUBLE_EQ(g.number(1, "Pi"), 0.1);
  EXPECT_DOUBLE_EQ(g.number(2, "Pi"), 1);
  EXPECT_EQ(g.text(0, "runs"), "3");
  EXPECT_EQ(g.text(1, "runs"), "2");
  EXPECT_EQ(g.text(2, "runs"), "1");
  // Pi 0.01: onsets 0.2, 0.4, 0.2; increments 3, blank, 5
  EXPECT_NEAR(g.number(0, "onset_mean"), 0.8 / 3, 1e-9);
  EXPECT_NEAR(g.number(0, "onset_sd"), std::sqrt((2 * std::pow(0.2 / 3, 2) + std::pow(0.4 / 3, 2)) / 2), 1e-9);
  EXPECT_EQ(g.text(0, "onset_n"), "3");
  EXPECT_NEAR(g.number(0, "onset_increment_mean"), 4, 1e-9);
  EXPECT_NEAR(g.number(0, "onset_increment_sd"), std::sqrt(2.0), 1e-9);
  EXPECT_EQ(g.text(0, "onset_increment_n"), "2");
  EXPECT_NEAR(g.number(0, "Mea_final_mean"), 0.004, 1e-12);
  EXPECT_NEAR(g.number(0, "Mea_final_sd"), 0.001, 1e-12);
  EXPECT_NEAR(g.number(0, "volumetric_strain_final_mean"), 0.001, 1e-12);
  EXPECT_NEAR(g.number(0, "volumetric_strain_final_sd"), std::sqrt(3e-6), 1e-12);  // 0, 0, 0.003
  // Pi 0.1: one onset (sd blank), no increment onset at all (mean blank, n 0)
  EXPECT_DOUBLE_EQ(g.number(1, "onset_mean"), 0.2);
  EXPECT_TRUE(g.blank(1, "onset_sd"));
  EXPECT_EQ(g.text(1, "onset_n"), "1");
  EXPECT_DOUBLE_EQ(g.number(1, "onset_increment_mean"), 1.2);
  EXPECT_EQ(g.text(1, "onset_increment_n"), "1");
  EXPECT_NEAR(g.number(1, "Mea_final_mean"), 0.025, 1e-12);
  // Pi 1: a single run
  EXPECT_TRUE(g.blank(2, "Mea_final_sd"));
  EXPECT_DOUBLE_EQ(g.number(2, "onset_increment_mean"), 0.6);
}

TEST(AnalyseSweep, GroupWithoutAnyOnsetHasBlankMeans) {
  std::string t = header_of(sweep_columns());
  t += "a,1,1,0.0004,100,9810,0.03924,,,0.001,0.2,0.001,0.2,0,0.4\n";
  const CsvTable g = CsvTable::parse(header_of(sweep_by_pi_columns()) +
                                         sweep_by_pi_rows(CsvTable::parse(t, "sweep.csv")),
                                     "by_Pi.csv");
  ASSERT_EQ(g.rows(), 1u);
  EXPECT_TRUE(g.blank(0, "onset_mean"));
  EXPECT_EQ(g.text(0, "onset_n"), "0");
  EXPECT_TRUE(g.blank(0, "onset_increment_mean"));
  EXPECT_EQ(g.text(0, "onset_increment_n"), "0");
}

// Two run folders of pack states: f30_s1 with a flow state (unit weight 10000), f100_s2 without
// (9810); p0 = 100 Pa.
TEST(AnalyseSweep, ModuleOnRunFolders) {
  const fs::path dir = fs::path(::testing::TempDir()) / "analyse_sweep_module";
  fs::remove_all(dir);
  std::vector<std::string> inputs;
  struct Case { const char* name; double scale; int64_t seed; bool flow; CsvTable (*summary)(); };
  const Case cases[] = {{"f30_s1", 30, 1, true, active_run}, {"f100_s2", 100, 2, false, inactive_run}};
  std::vector<double> d50;
  for (const auto& c : cases) {
    const fs::path f = dir / c.name;
    fs::create_directories(f / "g0.20");
    PackParams pk;
    pk.count = 30;
    pk.seed = c.seed;
    pk.psd = "data/psd_default.csv";
    pk.diameter_scale = c.scale;
    State s = run_pack(pk, 2650);
    s.scalars["pressure_goal"] = 100;
    s.config = {{"pack", {{"seed", c.seed}, {"diameter_scale", c.scale}}}};
    d50.push_back(s.scalars.at("d50_initial"));
    write_state_atomic(s, (f / "compress.h5").string());
    if (c.flow) {
      s.config["flow"] = {{"fluid_unit_weight", 10000.0}};
      write_state_atomic(s, (f / "g0.20" / "x01_flow.h5").string());
    }
    std::string text = std::string(kSummaryHeader);
    const CsvTable t = c.summary();
    for (size_t r = 0; r < t.rows(); ++r) {
      std::string line;
      for (const auto& col : t.columns()) line += (line.empty() ? "" : ",") + t.text(r, col);
      text += line + "\n";
    }
    std::ofstream((f / "summary.csv").string()) << text;
    inputs.push_back((f / "compress.h5").string());
  }
  const std::string out = (dir / "pi_sweep.csv").string();
  AnalyseParams p;
  p.what = "sweep";
  run_analyse(inputs, out, p);
  const CsvTable runs = CsvTable::read(out);
  EXPECT_EQ(runs.columns(), sweep_columns());
  ASSERT_EQ(runs.rows(), 2u);
  EXPECT_EQ(runs.text(0, "folder"), (dir / "f30_s1").string());
  EXPECT_EQ(runs.text(0, "seed"), "1");
  EXPECT_EQ(runs.text(1, "seed"), "2");
  EXPECT_DOUBLE_EQ(runs.number(0, "diameter_scale"), 30);
  EXPECT_NEAR(runs.number(0, "d50_m"), d50[0], 1e-9 * d50[0]);
  EXPECT_DOUBLE_EQ(runs.number(0, "p0_Pa"), 100);
  EXPECT_DOUBLE_EQ(runs.number(0, "gamma_w"), 10000);
  EXPECT_DOUBLE_EQ(runs.number(1, "gamma_w"), 9810);
  EXPECT_NEAR(runs.number(0, "Pi"), 10000 * d50[0] / 100, 1e-8 * runs.number(0, "Pi"));
  EXPECT_NEAR(runs.number(1, "Pi"), 9810 * d50[1] / 100, 1e-8 * runs.number(1, "Pi"));
  EXPECT_DOUBLE_EQ(runs.number(0, "onset_increment_gradient"), 0.6);
  EXPECT_TRUE(runs.blank(1, "onset_gradient"));
  EXPECT_DOUBLE_EQ(runs.number(1, "porosity_final"), 0.40);
  const CsvTable g = CsvTable::read((dir / "pi_sweep_by_Pi.csv").string());
  EXPECT_EQ(g.columns(), sweep_by_pi_columns());
  ASSERT_EQ(g.rows(), 2u);
  EXPECT_LT(g.number(0, "Pi"), g.number(1, "Pi"));
  const std::string png = (dir / "pi_sweep.png").string();
  ASSERT_TRUE(fs::is_regular_file(png));
  EXPECT_GT(fs::file_size(png), 5000u);
  EXPECT_EQ(read_text(png).substr(1, 3), "PNG");
  const CsvTable band = CsvTable::read((dir / "pi_sweep_target_band.csv").string());
  EXPECT_EQ(band.rows(), 2u);
  EXPECT_DOUBLE_EQ(band.number(0, "compaction_target"), 0.1);
  const std::string compaction_png = (dir / "pi_sweep_compaction.png").string();
  ASSERT_TRUE(fs::is_regular_file(compaction_png));
  EXPECT_GT(fs::file_size(compaction_png), 5000u);
  // a run folder without summary.csv: the error names the file
  fs::remove(dir / "f100_s2" / "summary.csv");
  try {
    run_analyse(inputs, (dir / "again.csv").string(), p);
    FAIL() << "no error for a missing summary.csv";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("f100_s2/summary.csv"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(Plot, ErrorBarsAndLogAxis) {
  const fs::path dir = fs::path(::testing::TempDir()) / "plot_errorbars";
  fs::create_directories(dir);
  const std::string csv = (dir / "m.csv").string();
  // a blank sd (n < 2) and a blank mean are skipped by gnuplot, not errors
  std::ofstream(csv) << "Pi,mean,sd\n0.01,1.2,0.1\n0.1,1.0,\n1,,\n3,0.5,0.2\n";
  const std::string png = (dir / "m.png").string();
  PlotSpec ps{"t", "Pi", "i", true, false, {}};
  ps.pad = true;
  PlotSeries bars{csv, "Pi", "mean", "", "yerrorbars lc rgb 'red'"};
  bars.yerr = "sd";
  ps.series = {{csv, "Pi", "mean", "mean", "linespoints"}, bars};
  plot_png(png, ps);
  ASSERT_TRUE(fs::is_regular_file(png));
  EXPECT_GT(fs::file_size(png), 5000u);
  // an unknown error column names the file and the column, writes nothing
  ps.series[1].yerr = "stdev";
  const std::string png2 = (dir / "m2.png").string();
  try {
    plot_png(png2, ps);
    FAIL() << "no error for a missing error column";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no column stdev"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(png2));
  fs::remove_all(dir);
}
