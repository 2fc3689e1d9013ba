// `analyse` (analysis layer): reports from one state or a lineage of states, as CSV with PNG plots
// beside it (<out stem>_<plot>.png). What is computed is chosen by analyse.what:
//   value                  print one scalar observable (analyse.key) of one state
//   extraction_table       the suffusion summary, one row per extraction (inputs: relaxed states in order)
//   detached_vs_threshold  the paper's Figure 2: M_d/M0 against lambda, from one detach state
//   detached_vs_cycles     the paper's Figure 3: detached particles (active, inactive) against the
//                          number of DEM cycles, from detach states that differ in detach.cycles
#pragma once
#include <string>
#include <vector>

#include "config.h"

namespace suff {

struct AnalyseParams {                // section "analyse"
  std::string what = "extraction_table";
  std::string key = "porosity";       // for what = value
  std::string thresholds = "0.001 0.002 0.005 0.01 0.02 0.05 0.1 0.2 0.5 1";  // lambdas, for detached_vs_threshold
  bool plots = true;                  // write PNG plots beside the CSV
  void declare(ConfigSchema& s);
};

void run_analyse(const std::vector<std::string>& inputs, const std::string& out, const AnalyseParams& p);

}  // namespace suff
