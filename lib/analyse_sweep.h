// The scale sweep's table (analysis layer; issue 9 item 1, module analyse.what=sweep in
// lib/analyse_sweep.cpp): one row per run folder of pipelines/pi_sweep.mk (<OUT>/f<F>_s<seed>/, each
// with compress.h5, summary.csv and g<i>/x01_flow.h5), then one row per distinct
// Pi = gamma_w d50 / p0 with mean, sd (n - 1) and n over the runs (lib/report_seeds.h's mean_sd).
// The rules on summary.csv are by named columns (gradient, Mea_cum_over_M0, ...); a gradient's value
// is that of its last extraction row.
#pragma once
#include <string>
#include <vector>

#include "csv_table.h"

namespace suff {

// The columns of the per-run table (--out) and of <stem>_by_Pi.csv, in order.
const std::vector<std::string>& sweep_columns();
const std::vector<std::string>& sweep_by_pi_columns();

// Mea_cum_over_M0 of the last row of the first gradient; InputError if the table has no row.
double mea_first_gradient(const CsvTable& summary);
// First gradient after the first whose last row's Mea_cum_over_M0 exceeds mea_first_gradient by
// more than kActiveOnset (0.002): the onset of Pi-driven active erosion, past the active fines that
// the first gradient erodes whatever Pi; NaN if none.
double onset_increment_gradient(const CsvTable& summary);

// The cells of a run's row that come from its summary.csv, in sweep_columns() order from
// onset_gradient to porosity_final ("" where a value is not available).
std::vector<std::string> sweep_summary_cells(const CsvTable& summary);

// Rows (no header) of <stem>_by_Pi.csv from the per-run table: runs grouped by Pi (equal within a
// relative 1e-9), by Pi ascending; blank cells are left out of means, sd blank for n < 2, a mean
// blank for n = 0.
std::string sweep_by_pi_rows(const CsvTable& runs);

}  // namespace suff
