#include "observable_units.h"

#include <map>

namespace suff {

namespace {

const char* const kDegree = "0.017453292519943295 rad";

const std::map<std::string, const char*>& units() {
  static const std::map<std::string, const char*> u = {
      // reserved
      {"stress", "Pa"}, {"unbalanced_force", ""}, {"porosity", ""},
      // pack, compress
      {"fines_mass_initial", "kg"}, {"d50_initial", "m"}, {"next_id", ""}, {"pressure_goal", "Pa"},
      {"compress_cycles", ""},
      // flow
      {"gradient", ""}, {"permeability", "m2"}, {"kozeny_carman_permeability", "m2"}, {"flow_residual", ""},
      {"flow_seconds", "s"}, {"fluid_force_total_x", "N"}, {"fluid_force_total_y", "N"},
      {"fluid_force_total_z", "N"}, {"hidden_spheres", ""}, {"flow_triangulation_moved", ""}, {"pores", ""}, {"throats", ""},
      {"conductance_min", "m4 Pa-1 s-1"}, {"conductance_max", "m4 Pa-1 s-1"}, {"extraction_step", ""},
      {"extraction_repetition", ""}, {"erosion_reference_volume", "m3"}, {"scene_min_critical_gradient", ""},
      {"throat_pore0", ""}, {"throat_pore1", ""}, {"throat_length", "m"}, {"throat_fluid_area", "m2"},
      {"throat_constriction_radius", "m"}, {"throat_conductance", "m4 Pa-1 s-1"}, {"pore_void_volume", "m3"},
      {"pore_pressure", "Pa"},
      // detach
      {"detach_cycles", ""}, {"detach_drift_velocity", "m s-1"}, {"detach_flow_refreshes", ""},
      {"detach_flow_seconds", "s"}, {"detached_count", ""}, {"detached_mass", "kg"}, {"detached_fine_mass", "kg"},
      // transport
      {"csd", "m"}, {"dc_controlling", "m"}, {"transport_path_blocked", ""}, {"transport_triangulation_moved", ""}, {"eroded_mass", "kg"},
      {"eroded_mass_step", "kg"}, {"eroded_active_mass", "kg"}, {"eroded_active_mass_step", "kg"},
      {"eroded_count_step", ""},
      // relax
      {"relax_cycles", ""}, {"relax_removed_drift_velocity", "m s-1"}, {"relax_rattler_rests", ""},
      // triaxial (lib/SCHEMA.md, "Data added by triaxial")
      {"triaxial_confining_pressure", "Pa"}, {"triaxial_axis", ""}, {"triaxial_d50", "m"},
      {"triaxial_axial_strain_rate", "s-1"}, {"triaxial_inertial_number_target", ""},
      {"triaxial_inertial_number_max", ""}, {"triaxial_peak_stress_ratio", ""},
      {"triaxial_peak_friction_angle", kDegree}, {"triaxial_peak_axial_strain", ""},
      {"triaxial_large_strain_stress_ratio", ""}, {"triaxial_large_strain_friction_angle", kDegree},
      {"triaxial_critical_porosity", ""}, {"triaxial_initial_porosity", ""}, {"triaxial_max_lateral_error", ""},
      {"triaxial_mean_lateral_error", ""}, {"triaxial_median_unbalanced", ""}, {"triaxial_cycles", ""},
  };
  return u;
}

}  // namespace

const char* observable_unit(const std::string& name) {
  auto it = units().find(name);
  return it == units().end() ? nullptr : it->second;
}

}  // namespace suff
