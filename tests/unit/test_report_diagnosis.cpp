// The diagnosis of the failing rows (lib/report_diagnosis.h) on hand-made tables whose numbers are
// worked out by hand below: the mass balance of the porosity and the NE porosity the paper's group
// porosity needs, the roles matched across strength.csv, the coordination table and the stiffness,
// the stiffness-Zm ranking and the onset against the collapse.
#include <gtest/gtest.h>

#include <cmath>

#include "errors.h"
#include "report_diagnosis.h"

using namespace suff;

namespace {
DiagnosisInputs hand_made() {
  DiagnosisInputs in{
      CsvTable::parse("label,Me_over_M0,peak_friction_angle_deg,large_strain_friction_angle_deg,initial_porosity\n"
                      "not eroded (compress),0,37,33,0.40\n"
                      "i = 5,0.5,37.5,36,0.5\n"
                      "i = 1,0.3,31,30,0.489489\n"
                      "not eroded (ls_compress),0,34,32,0.45\n",
                      "strength.csv"),
      CsvTable::parse("gradient,Mea_cum_over_M0,volumetric_strain\n"
                      "0.5,0.001,0\n1,0.003,0.001\n5,0.02,0.1\n",
                      "summary.csv"),
      CsvTable::parse("label,Zm\nNE,4.5\ni = 1.00,4.4\ni = 5.00,3.6\nLS,3.8\n", "micro_coordination.csv"),
      {{"NE", 10e6}, {"i = 1.00", 9e6}, {"i = 5.00", 4e6}, {"LS", 6e6}},
      0.5};
  return in;
}
}  // namespace

// i = 1: m = 0.5 x 0.3 = 0.15, ε_v = 0.001: n = 1 - 0.6 x 0.85 / 0.999 = 0.489489; the paper's 0.46
// needs n_NE = 1 - 0.54 x 0.999 / 0.85 = 0.365341. i = 5: m = 0.25, ε_v = 0.1: n = 1 - 0.6 x 0.75 / 0.9
// = 0.5; the paper's 0.43 needs 1 - 0.57 x 0.9 / 0.75 = 0.316.
TEST(ReportDiagnosis, PorosityBalanceAndTheNeededNe) {
  const auto rows = diagnose(hand_made());
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0].role, "NE");
  EXPECT_EQ(rows[1].role, "i = 1");  // eroded samples by gradient, whatever their order in the file
  EXPECT_EQ(rows[2].role, "i = 5");
  EXPECT_EQ(rows[3].role, "LS");
  EXPECT_NEAR(rows[1].solid_share, 0.15, 1e-12);
  EXPECT_NEAR(rows[1].volumetric_strain, 0.001, 1e-12);
  EXPECT_NEAR(rows[1].porosity_balance, 0.489489, 1e-6);
  EXPECT_NEAR(rows[1].ne_porosity_needed, 0.365341, 1e-6);
  EXPECT_NEAR(rows[2].porosity_balance, 0.5, 1e-12);
  EXPECT_NEAR(rows[2].ne_porosity_needed, 0.316, 1e-12);
  EXPECT_TRUE(std::isnan(rows[3].porosity_balance));
  // Zm and stiffness found by role across the three labellings (i = 5 / i = 5.00 / g5.00's role).
  EXPECT_DOUBLE_EQ(rows[2].zm, 3.6);
  EXPECT_DOUBLE_EQ(rows[2].stiffness, 4e6);
  EXPECT_DOUBLE_EQ(rows[3].zm, 3.8);
}

TEST(ReportDiagnosis, MarkdownStatesWhatTheNumbersSay) {
  const auto in = hand_made();
  const std::string md = diagnosis_markdown(diagnose(in), in);
  // Every pair ranks stiffness as Zm does; LS (Zm 3.8) is above i = 5's Zm 3.6.
  EXPECT_NE(md.find("ranks with Zm in 6 of 6 pairs"), std::string::npos) << md;
  EXPECT_NE(md.find("cannot be clearly softer than i = 5,"), std::string::npos) << md;
  // Group 2 at NE's peak with 1.5° of dilatancy against NE's 4°, its large-strain angle 3° above.
  EXPECT_NE(md.find("large-strain angle is 3° above NE's"), std::string::npos) << md;
  // Onset at i = 1 (M_ea/M0 0.3 %), ε_v above 1 % from i = 5.
  EXPECT_NE(md.find("passed 0.2 % at i = 1; ε_v passed 1 % at i = 5, 5 times later"), std::string::npos) << md;
  // The paper's bound on its NE: 1 - 0.54 / (1 - 0.25 x 0.5) = 0.383; ours, 0.40, is looser by more than 0.01.
  EXPECT_NE(md.find("NE at n ≤ 0.383"), std::string::npos) << md;
  EXPECT_NE(md.find("needs an NE at n = 0.365"), std::string::npos) << md;
  EXPECT_NE(md.find("The groups are loose because"), std::string::npos) << md;  // 0.40 > 0.383 + 0.01
}

TEST(ReportDiagnosis, NoNeRowIsAnInputError) {
  DiagnosisInputs in = hand_made();
  in.strength = CsvTable::parse("label,Me_over_M0,peak_friction_angle_deg,large_strain_friction_angle_deg,initial_porosity\n"
                                "i = 1,0.3,31,30,0.49\n",
                                "strength.csv");
  EXPECT_THROW(diagnose(in), InputError);
}
