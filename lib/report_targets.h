// The pass/fail table of issue 9's Targets (analysis layer): one row per target, the paper's value,
// our tolerance, our value (mean ± sd over the seeds where seeds exist) and the verdict, computed
// from tables only (seeds.csv, strength.csv, triaxial curves), so it can be checked on hand-made
// CSVs. A row whose sample or quantity is missing says "not run", never "pass".
//
// Sign convention: volumetric strain is compression positive (lib/SCHEMA.md: ev = 1 - V/V0), so
// contraction is ev > 0 and dilation a fall of ev. Shape rows are numeric proxies:
//   group 1 "contraction from ea ≈ 5 %": ev at the end of the test > 0 and > ev at ea = 5 %;
//   group 2 "contraction, then slight dilation": max ev > 0, the end ev below the max by at least
//     1e-4 (dilation after the contraction), and still > 0 (the dilation smaller than the contraction);
//   n at critical state "rising with the eroded mass": n_cs of every eroded sample above NE's and
//     n_cs increasing with M_e/M0 on average (positive covariance over NE and the eroded samples);
//   LS "initial stiffness clearly below": secant q/ea at ea = 0.5 % of LS < 0.7 × the smallest of
//     NE's and the eroded samples'.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "csv_table.h"

namespace suff {

// The paper's values that more than one module of the report uses.
constexpr double kPaperGroup1Porosity = 0.46;  // group 1 (i <= 1), n before shearing
constexpr double kPaperGroup2Porosity = 0.43;  // group 2 (i > 1)
constexpr double kPaperErodedAtOne = 0.25;     // M_e/M0 at i <= 1, at least (mostly rattlers)
constexpr double kPaperLargeStrainRatio = 1.2; // large-strain q/p of every sample

struct TargetRow {
  std::string quantity, paper, tolerance, ours, verdict;  // verdict: "pass", "fail" or "not run"
};

struct TargetInputs {
  std::optional<CsvTable> seeds;            // seeds.csv (lib/report_seeds.h)
  std::vector<CsvTable> strength;           // triaxial/strength.csv of every seed that has one
  // Triaxial curves of run A (triaxial.csv: /tables/triaxial), absent when the test was not run.
  std::optional<CsvTable> ne, group1, group2, ls;
  std::vector<CsvTable> eroded;             // every eroded sample's curve (for the stiffness row)
};

std::vector<TargetRow> evaluate_targets(const TargetInputs& in);
// quantity,paper,tolerance,ours,verdict
std::string targets_csv(const std::vector<TargetRow>& rows);

// Secant stiffness q / ea (Pa) at the first row with axial_strain >= ea; NaN if the curve is shorter.
double secant_stiffness(const CsvTable& curve, double ea);
// volumetric_strain at the first row with axial_strain >= ea (NaN if shorter), and at the last row.
double strain_at(const CsvTable& curve, double ea);

}  // namespace suff
