// Several seeds of one experiment (analysis layer; issue 9, seed variability). Layout: the run
// folder runs/<exp>/ holds seed run A (summary.csv, triaxial/strength.csv, compress.h5, g<i>/...);
// further seeds of the same experiment are complete runs of the same layout in runs/<exp>/seed<k>/
// (k = the pack seed, or any number), each with its own summary.csv and triaxial/strength.csv.
// One row per seed goes to runs/<exp>/seeds.csv, and mean, sd (n - 1) and n of every numeric column
// to runs/<exp>/seed_stats.csv (one row per quantity).
#pragma once
#include <string>
#include <vector>

#include "csv_table.h"

namespace suff {

// Thresholds of the seed quantities (issue 9's Targets): active erosion has begun once M_ea/M0 > 0.2 %;
// group 1 is the eroded samples with i <= 1, group 2 those with i > 1.
constexpr double kActiveOnset = 0.002;
constexpr double kGroupBoundary = 1.0;

struct SeedRun {
  std::string name;    // "." for run A, else the sub-folder name (seed2)
  std::string folder;  // path of the run folder
};
// Run A (if it has summary.csv), then every <run>/seed<k>/ with a summary.csv, by k ascending.
std::vector<SeedRun> discover_seeds(const std::string& run);

// The columns of seeds.csv, in order.
const std::vector<std::string>& seed_columns();
// One row of seeds.csv (cells as text, "" where a value is not available: no onset, no triaxial
// test of a group). Reads <folder>/compress.h5, summary.csv and triaxial/strength.csv (if present).
std::vector<std::string> seed_row(const SeedRun& s);
std::string seeds_csv(const std::vector<SeedRun>& seeds);
// quantity,mean,sd,n for every column of seeds.csv but seed_folder (blank cells left out; sd empty
// for n < 2).
std::string seed_stats_csv(const CsvTable& seeds);

// --- the quantities, from the named columns of summary.csv / strength.csv --------------------------
// First gradient whose last extraction row has Mea_cum_over_M0 > kActiveOnset; NaN if none.
double onset_gradient(const CsvTable& summary);
// First gradient whose last extraction row has volumetric_strain > `strain`; NaN if none.
double first_gradient_strained(const CsvTable& summary, double strain);
// `column` of the last row with gradient <= `gradient`; NaN if none.
double last_at_or_below(const CsvTable& summary, const std::string& column, double gradient);
// Me_cum_over_M0 of the last row with gradient <= 1; NaN if none.
double eroded_at_most_gradient_one(const CsvTable& summary);
// Largest volumetric_strain over the rows with Mea_cum_over_M0 < kActiveOnset; NaN if none.
double strain_before_onset(const CsvTable& summary);
// Row of strength.csv of NE ("not eroded (compress)" or "NE"), of LS ("LS", or "not eroded (ls..."
// as pipelines/triaxial.mk names runs/<exp>/ls/compress.h5 without labels), or of the eroded
// sample ("i = <gradient>") of group 1 (largest gradient <= 1) or 2 (largest > 1); -1 if none.
int strength_row_ne(const CsvTable& strength);
int strength_row_ls(const CsvTable& strength);
int strength_row_group(const CsvTable& strength, int group);
// Gradient of an eroded sample's label "i = <g>"; NaN for other labels.
double label_gradient(const std::string& label);

struct MeanSd {
  double mean = 0, sd = 0;
  size_t n = 0;
};
MeanSd mean_sd(const std::vector<double>& v);
// A number as a CSV cell: 10 significant digits, "" for NaN (a value not available).
std::string csv_cell(double v);  // NaNs are left out; sd = NaN for n < 2

}  // namespace suff
