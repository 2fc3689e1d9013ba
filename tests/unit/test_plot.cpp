// Plots name their columns (lib/plot.h), resolved against the CSV's header before anything is
// written; the analyse registry (lib/analyse_registry.h) declares every module's tables and refuses
// a plot of a column it does not declare.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <set>

#include "analyse_registry.h"
#include "errors.h"
#include "plot.h"

using namespace suff;

TEST(Plot, UnknownColumnNamesFileAndColumn) {
  const std::string csv = ::testing::TempDir() + "plot_columns.csv";
  std::ofstream(csv) << "gradient,Me_cum_over_M0\n0.5,0.1\n1,0.2\n";
  const std::string png = ::testing::TempDir() + "plot_columns.png";
  try {
    plot_png(png, {"t", "x", "y", false, false, {{csv, "gradient", "Mea_cum_over_M0", "M_ea", "lines"}}});
    FAIL() << "no error for a missing column";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(csv), std::string::npos) << m;
    EXPECT_NE(m.find("no column Mea_cum_over_M0"), std::string::npos) << m;
  }
  EXPECT_FALSE(std::ifstream(png).good());  // nothing written
  std::remove(csv.c_str());
}

TEST(AnalyseRegistry, ModulesDeclareTheirTables) {
  std::set<std::string> names;
  for (const auto& m : analyse_modules()) {
    EXPECT_TRUE(names.insert(m.name).second) << "duplicate module " << m.name;
    EXPECT_NE(m.run, nullptr) << m.name;
    EXPECT_FALSE(m.help.empty()) << m.name;
    for (const auto& t : m.tables) {
      std::set<std::string> cols(t.columns.begin(), t.columns.end());
      EXPECT_EQ(cols.size(), t.columns.size()) << m.name << " " << t.file << ": duplicate column";
      EXPECT_FALSE(t.columns.empty()) << m.name << " " << t.file;
    }
  }
  EXPECT_EQ(analyse_module_names().size(), analyse_modules().size());
  for (const char* n : {"extraction_table", "strength_vs_erosion", "report", "markdown"}) EXPECT_TRUE(names.count(n)) << n;
  const std::string help = analyse_modules_help();
  for (const auto& n : names) EXPECT_NE(help.find(n + ": "), std::string::npos) << n;
  EXPECT_NE(help.find("Mea_cum_over_M0"), std::string::npos);
  EXPECT_THROW(analyse_module("no_such_report"), ConfigError);
}

TEST(AnalyseRegistry, SeriesMustNameDeclaredColumns) {
  const AnalyseModule& m = analyse_module("extraction_table");
  const std::vector<std::string> in = {"x.h5"};
  const std::string out = "summary.csv";
  AnalyseParams p;
  AnalyseJob j{in, out, "summary", p, m};
  const PlotSeries s = j.series("--out", out, "gradient", "Me_cum_over_M0", "M_e", "lines");
  EXPECT_EQ(s.x, "gradient");
  EXPECT_EQ(s.y, "Me_cum_over_M0");
  EXPECT_THROW(j.series("--out", out, "gradient", "Me_cumulative", "M_e", "lines"), RuntimeFailure);
  EXPECT_THROW(j.table("<stem>_nothing.csv"), RuntimeFailure);
}
