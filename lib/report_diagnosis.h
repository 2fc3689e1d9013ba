// The report's diagnosis of the Targets rows that fail (analysis layer; issue 9: "show, with numbers,
// why a row cannot be met"). It is computed from run A's tables only, so it can be checked on
// hand-made CSVs, and it says what the numbers say without judging the rows again:
//
// - Porosity. A sample's porosity after erosion follows from NE's, the eroded share of the solid
//   and the compaction (the mass balance, every grain of one density):
//       n = 1 − (1 − n_NE)(1 − m)/(1 − ε_v),   m = (M0 / M_solid) × M_e/M0,
//   so, at this run's eroded mass and compaction, the paper's group porosity n_p needs an NE at
//       n_NE* = 1 − (1 − n_p)(1 − ε_v)/(1 − m).
//   The paper's own numbers (M_e/M0 ≥ 25 % by i = 1 with no volume change, group 1 at n_p = 0.46)
//   bound its NE by 1 − (1 − 0.46)/(1 − 0.25 × M0/M_solid).
// - Stiffness and fabric: secant q/ε_a at ε_a = 0.5 % beside Zm and n of every test (Fig. 15's row).
// - Peak against the large-strain angle: the difference is the part of the peak that dilatancy
//   carries; a peak above NE's with a smaller difference is carried by the large-strain strength.
// - Onset against compaction: the gradient where M_ea/M0 passes 0.2 % and the first gradient whose
//   ε_v passes 1 % (the collapse).
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "csv_table.h"

namespace suff {

// One triaxial test of run A. Role: "NE", "LS" or "i = <g>" (an eroded sample; gradient g).
struct DiagnosisRow {
  std::string role;
  double gradient = 0;          // NaN for NE and LS
  double porosity = 0;          // initial_porosity of strength.csv (before shearing)
  double me = 0;                // M_e/M0 (0 for NE and LS)
  double solid_share = 0;       // m: eroded share of NE's solid mass
  double volumetric_strain = 0; // ε_v of the erosion at the sample's gradient (0 for NE and LS)
  double porosity_balance = 0;  // n from the balance (NaN for LS)
  double ne_porosity_needed = 0;// NE's n for the paper's group porosity (NaN for NE and LS)
  double zm = 0;                // NaN when the coordination table has no row for the test
  double stiffness = 0;         // Pa; NaN when the curve is shorter than ε_a = 0.5 %
  double peak = 0, large = 0;   // peak and large-strain friction angles (deg)
};

struct DiagnosisInputs {
  CsvTable strength;                    // run A's triaxial/strength.csv
  CsvTable summary;                     // run A's summary.csv
  std::optional<CsvTable> coordination; // report/micro_coordination.csv (label NE, "i = <g>", LS)
  // Secant stiffness (Pa) of each test, by role as above.
  std::vector<std::pair<std::string, double>> stiffness;
  double fines_share = 0;               // M0 / M_solid of NE
};

// The rows NE, the eroded samples by gradient, then LS. InputError if strength.csv has no NE row.
std::vector<DiagnosisRow> diagnose(const DiagnosisInputs& in);
// role,gradient,initial_porosity,Me_over_M0,eroded_solid_share,volumetric_strain,porosity_from_balance,
// NE_porosity_for_paper_group,Zm,secant_stiffness_at_0.5pct_MPa,peak_friction_angle_deg,
// large_strain_friction_angle_deg,peak_minus_large_strain_deg
const std::vector<std::string>& diagnosis_columns();
std::string diagnosis_csv(const std::vector<DiagnosisRow>& rows);
// The report's section: the four readings above in this run's numbers, the table included.
std::string diagnosis_markdown(const std::vector<DiagnosisRow>& rows, const DiagnosisInputs& in);

}  // namespace suff
