#include "stage_flow.h"

#include <cmath>
#include <cstdio>
#include <limits>

#include "analysis.h"
#include "errors.h"
#include "progress.h"
#include "tool.h"

namespace suff {

void FlowStageParams::declare(ConfigSchema& s) {
  s.add("flow", "export_network", &export_network, "write the pore network (pores, throats) into the output state");
  s.add("flow", "scene_check_gradient", &scene_check_gradient, "",
        "scene check: the largest gradient of the schedule; warn when no active fine can detach below it "
        "(critical gradients of eq. 8, contacts frozen); 0 = no check",
        0.0, 1e12);
  s.add("flow", "scene_check_threshold", &scene_check_threshold, "", "lambda of eq. 8 for the scene check", 0.0, 1e6);
  s.add("flow", "min_particles", &min_particles, "", "the flow refuses a state with fewer particles than this", 1,
        1000000000);
  s.add("flow", "max_porosity", &max_porosity, "1",
        "the flow refuses a state looser than this: the pore-scale conductances assume grains in contact (a "
        "loose cloud from pack is not a soil; compress it first). The collapse experiments reach 0.55",
        0.0, 1.0);
  s.add("flow", "gradient_step", &gradient_step, "",
        "index (from 1) of this gradient in the extraction schedule, recorded as extraction_step; 0 = none", 0,
        1000000);
  s.add("flow", "repetition", &repetition, "",
        "repetition (from 1) of the extraction at this gradient, recorded as extraction_repetition; 0 = none", 0,
        1000000);
  s.add("flow", "max_hidden_fraction", &max_hidden_fraction, "1",
        "degenerate network: the flow fails if more than this fraction of the spheres is hidden from the regular "
        "triangulation (they would get no fluid force; overlapping or coincident particles)",
        0.0, 1.0);
}

void FlowStageParams::validate() const { validate_declared(*this); }

double kozeny_carman(double d, double n) { return d * d * n * n * n / (180.0 * (1 - n) * (1 - n)); }

FlowResult run_flow(State& s, const FlowParams& p, const FlowStageParams& sp) {
  sp.validate();
  auto& P = s.particles;
  FlowParams q = p;
  if (sp.export_network) q.constrictions = true;  // the exported throats carry their constriction radius
  // a pressure drop across the cell that doubles cannot hold is refused before any work
  // (the solver squares pressures in its norms: beyond about 1e150 Pa they overflow)
  const double drop = p.pressure_gradient().cwiseAbs().maxCoeff() * s.cell.edges.maxCoeff();
  if (!std::isfinite(drop) || drop > 1e150) {
    char msg[300];
    std::snprintf(msg, sizeof msg,
                  "flow.gradient = %g gives a pressure drop across the cell of %g Pa, beyond what the solver can "
                  "represent (its norms overflow above about 1e150 Pa)",
                  p.gradient, drop);
    throw ConfigError(msg);
  }
  require_min_particles(s, sp.min_particles, "flow", "a pore network needs", "flow.min_particles");
  const auto count = static_cast<int64_t>(P.size());
  const double n_in = s.compute_porosity();
  if (!(n_in <= sp.max_porosity)) {
    char msg[300];
    std::snprintf(msg, sizeof msg,
                  "flow: the input state's porosity is %.3f, above flow.max_porosity = %g: a cloud of grains, not a "
                  "packing (compress it first)",
                  n_in, sp.max_porosity);
    throw InputError(msg);
  }
  require_memory("flow on " + std::to_string(count) + " particles", kFlowBytesPerParticle * static_cast<double>(count));
  FlowResult r;
  Progress::note("flow", "triangulating " + std::to_string(count) + " spheres and solving the pore pressures...");
  try {
    r = solve_flow(P.position, P.radius, s.cell.edges, q);
  } catch (const RuntimeFailure& e) {
    throw RuntimeFailure("flow at gradient i = " + std::to_string(p.gradient) + ": " + e.what());
  }
  if (static_cast<double>(r.hidden_spheres) > sp.max_hidden_fraction * static_cast<double>(count)) {
    char msg[400];
    std::snprintf(msg, sizeof msg,
                  "flow: degenerate network: %d of %lld spheres are hidden from the regular triangulation (more than "
                  "flow.max_hidden_fraction = %g); they would get no fluid force. Overlapping or coincident "
                  "particles? (%zu pores)",
                  r.hidden_spheres, static_cast<long long>(count), sp.max_hidden_fraction, r.net.pores.size());
    throw RuntimeFailure(msg);
  }
  if (r.net.degeneracy_moved)
    std::fprintf(stderr, "flow: warning: the centres as they are give no correct periodic triangulation (a lattice?); "
                         "triangulated from centres moved by at most flow.degeneracy_jitter = %g x the largest radius\n",
                 q.degeneracy_jitter);
  if (r.hidden_spheres > 0)
    std::fprintf(stderr, "flow: warning: %d of %lld spheres are hidden from the regular triangulation (no fluid force)\n",
                 r.hidden_spheres, static_cast<long long>(count));
  P.fluid_force = r.fluid_force;
  double dmean = 0;
  for (double x : P.radius) dmean += 2 * x;
  dmean /= static_cast<double>(P.size());
  s.porosity = n_in;  // the flow moves no particle
  s.scalars["gradient"] = p.gradient;
  if (sp.gradient_step > 0) s.scalars["extraction_step"] = static_cast<double>(sp.gradient_step);
  if (sp.repetition > 0) s.scalars["extraction_repetition"] = static_cast<double>(sp.repetition);
  s.scalars["permeability"] = r.permeability;
  s.scalars["kozeny_carman_permeability"] = kozeny_carman(dmean, s.porosity);
  s.scalars["pores"] = static_cast<double>(r.net.pores.size());
  s.scalars["throats"] = static_cast<double>(r.net.throats.size());
  s.scalars["hidden_spheres"] = r.hidden_spheres;
  s.scalars["flow_triangulation_moved"] = r.net.degeneracy_moved ? 1.0 : 0.0;
  s.scalars["conductance_min"] = r.conductance_min;
  s.scalars["conductance_max"] = r.conductance_max;
  s.scalars["fluid_force_total_x"] = r.total_force[0];
  s.scalars["fluid_force_total_y"] = r.total_force[1];
  s.scalars["fluid_force_total_z"] = r.total_force[2];
  s.scalars["flow_residual"] = r.max_flux_residual;
  s.scalars["flow_seconds"] = r.timings.total();
  {
    const FlowTimings& t = r.timings;
    char msg[400];
    std::snprintf(msg, sizeof msg,
                  "solved in %.2f s (triangulation %.2f, geometry %.2f, assembly %.2f, factorisation %.2f, solve %.2f, "
                  "forces %.2f s); %zu pores, flux residual %.1e, permeability %.3g m2",
                  t.total(), t.triangulate, t.geometry, t.assemble, t.factorise, t.solve, t.forces, r.net.pores.size(),
                  r.max_flux_residual, r.permeability);
    Progress::line("flow", msg);
  }
  s.mark_erosion_start();
  if (sp.scene_check_gradient > 0 && p.gradient > 0 && !s.contacts.normal_force.empty()) {
    const DetachMargin m = detach_margin(s, sp.scene_check_threshold, true);
    const double ic = m.rows.empty() ? std::numeric_limits<double>::infinity() : m.rows.front().critical_gradient;
    s.scalars["scene_min_critical_gradient"] = std::isfinite(ic) ? ic : -1.0;
    if (!(ic <= sp.scene_check_gradient))
      std::fprintf(stderr,
                   "flow: warning: scene check: no active fine meets the detachment criterion below i = %g with its "
                   "contacts as they are (the smallest critical gradient of eq. 8, lambda = %g, is %g over %lld "
                   "active fines): expect only rattlers to erode; raise the gradients or the scale "
                   "Pi = gamma_w d50 / p0\n",
                   sp.scene_check_gradient, sp.scene_check_threshold, ic, static_cast<long long>(m.active_count));
  }
  if (sp.export_network) {
    // Written as 1-D series (one value per pore or throat) until the state has tables.
    std::vector<double> pv, pp, tp0, tp1, ta, tg, tc, tl;
    for (const auto& q : r.net.pores) { pv.push_back(q.void_volume); pp.push_back(q.pressure); }
    for (size_t k = 0; k < r.net.throats.size(); ++k) {
      const Throat& t = r.net.throats[k];
      const ThroatDetail& d = r.net.throat_details.at(k);  // kept: export_network turns the details on
      tp0.push_back(t.pore[0]); tp1.push_back(t.pore[1]); ta.push_back(d.fluid_area);
      tg.push_back(d.conductance); tc.push_back(d.constriction_radius); tl.push_back(d.length);
    }
    s.series["pore_void_volume"] = pv;
    s.series["pore_pressure"] = pp;
    s.series["throat_pore0"] = tp0;
    s.series["throat_pore1"] = tp1;
    s.series["throat_fluid_area"] = ta;
    s.series["throat_conductance"] = tg;
    s.series["throat_constriction_radius"] = tc;
    s.series["throat_length"] = tl;
  }
  return r;
}

}  // namespace suff
