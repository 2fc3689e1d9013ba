// Analyses of states (analysis layer, model.md §3 records and §5): per-particle contact summaries
// recomputed from the stored contact forces, the detachment ratio of eq. 8, the extraction records
// of the suffusion summary table, the mechanical coordination number Zm.
#pragma once
#include <string>
#include <vector>

#include "dem.h"
#include "state.h"

namespace suff {

// From the stored contacts (normal_force + shear_force act on particle 1, minus on particle 2).
std::vector<ParticleContactSummary> contact_summaries(const State& s);

// |sum Fc + Ff| / <|Fc|> per particle (eq. 8's ratio); +inf for a particle with no contact and a
// non-zero fluid force, 0 with neither. Needs the fluid forces (zero if absent).
std::vector<double> detachment_ratio(const State& s);

// One row of the suffusion summary table, from the relaxed state that ends an extraction.
struct ExtractionRow {
  int step = 0, repetition = 0;
  double gradient = 0;
  double detached_ratio = 0;           // M_d / M0 of this extraction (fines and coarse detached)
  double eroded_ratio_step = 0, eroded_active_ratio_step = 0;  // M_e, M_ea of this extraction / M0
  double eroded_ratio = 0, eroded_active_ratio = 0;            // cumulative / M0
  double porosity = 0, volumetric_strain = 0;                  // strain since erosion began, compression +
  double dc_controlling = 0, permeability = 0;
  int64_t cycles = 0;                  // detach + relax cycles
  int64_t eroded_count_step = 0;
};
ExtractionRow extraction_row(const State& s);
std::string extraction_table_csv(const std::vector<ExtractionRow>& rows);

// Mechanical coordination number Zm = (2 Nc - N1) / (Np - N0 - N1) (paper eq. 9).
double mechanical_coordination(const std::vector<int>& contacts_per_particle);
std::vector<int> contacts_per_particle(const State& s);

double scalar_or(const State& s, const std::string& name, double fallback);

}  // namespace suff
