# The fidelity charts (issue 10): for each numerical knob, what a setting costs and what it buys.
#
#   make -f pipelines/fidelity.mk [QUICK=1] [OUT=runs/fidelity] -j2
#   (`make fidelity` and `make fidelity-quick` at the top level)
#
# One base sample of the default experiment (data/default/config.json, N_BASE particles): pack ->
# compress -> flow at i = FLOW_GRADIENT -> detach -> transport. Every case runs one tool, one
# thread, on a base state with one setting of one knob (pipelines/timed.sh records its CPU and wall
# times, exit code and message), so `make -j` runs the cases side by side: the cost charted is the
# CPU time, which a neighbouring case does not inflate. Then, per knob,
#   $(OUT)/<knob>.csv          setting, seconds (CPU), error, status, value, secondary_error,
#                              reference_setting, drift_velocity, wall_seconds
#   $(OUT)/<knob>_summary.csv  the cheapest setting within the tolerance, the default's error and cost
#   $(OUT)/<knob>.png          cost against error, log scales, failed settings marked
# and $(OUT)/report.md over all knobs (analyse.what = fidelity, fidelity_rev, fidelity_report; the
# error measures are in lib/analyse_fidelity.h). QUICK=1 runs the same sweeps on a small sample with
# fewer settings (about two minutes; tests/pipeline/test_fidelity_quick.sh checks its CSVs).
include $(dir $(lastword $(MAKEFILE_LIST)))common.mk
QUICK ?=
OUT ?= $(ROOT)/runs/$(if $(QUICK),fidelity-quick,fidelity)
CONFIG ?= $(ROOT)/data/default/config.json
TIMED := bash $(PIPE_DIR)timed.sh
RUN = --config $(CONFIG) --threads 1 --force --quiet

# --- the sizes of the run --------------------------------------------------------------------------
ifeq ($(QUICK),)
N_BASE ?= 2000
TRI_STRAIN ?= 0.1
REV_N ?= 500 1000 2000 4000
REV_SEEDS ?= 1 2 3
else
N_BASE ?= 300
TRI_STRAIN ?= 0.03
REV_N ?= 150 300
REV_SEEDS ?= 1 2
endif
FLOW_GRADIENT ?= 1.2
BASE_SEED ?= 1
B := $(OUT)/base

# --- the knobs: settings swept (quick / full), the tool, its input, the option per setting ------------
# Settings are written as file-name-safe words ('_' separates the parts of a composite setting).
ifeq ($(QUICK),)
timestep_SETTINGS ?= 0.05 0.1 0.2 0.3 0.5 0.7 0.9 1.2 1.6 2.4
damping_SETTINGS ?= 0 0.05 0.1 0.2 0.4 0.7
inertial_SETTINGS ?= 0.01 0.003 0.001 0.0003 0.0001
compress_tol_SETTINGS ?= 0.03 0.01 0.003 0.001 0.0003 0.0001 0.00001
relax_tol_SETTINGS ?= 0.03 0.01 0.003 0.001 0.0003 0.0001 0.00001
relax_timestep_SETTINGS ?= 0.25 0.5 0.7 1.0 1.4 2.0
relax_damping_SETTINGS ?= 0.05 0.1 0.2 0.3 0.5 0.7
relax_rattlers_SETTINGS ?= 0 0.0001 0.0003 0.001 0.003 0.01
detach_cycles_SETTINGS ?= 100 300 1000 3000 10000 30000
solver_SETTINGS ?= cholmod amg_1e-3 amg_1e-4 amg_1e-6 amg_1e-8 amg_1e-10 amg_1e-12 cg_1e-6 cg_1e-10
amg_strength_SETTINGS ?= cholmod 0.08_1 0.2_1 0.3_1 0.5_1 0.3_0.25 0.3_0.5 0.5_0.5
image_margin_SETTINGS ?= 0.05 0.1 0.25 0.5 1 2 4
coupling_SETTINGS ?= 0 500 250 100 50 20 10
transport_criterion_SETTINGS ?= dc path
else
timestep_SETTINGS ?= 0.1 0.5 0.9 2.4
damping_SETTINGS ?= 0 0.2 0.7
inertial_SETTINGS ?= 0.01 0.001 0.0001
compress_tol_SETTINGS ?= 0.01 0.001 0.00001
relax_tol_SETTINGS ?= 0.01 0.001 0.00001
relax_timestep_SETTINGS ?= 0.5 1.0 2.0
relax_damping_SETTINGS ?= 0.05 0.2 0.7
relax_rattlers_SETTINGS ?= 0 0.0003 0.01
detach_cycles_SETTINGS ?= 100 1000 10000
solver_SETTINGS ?= cholmod amg_1e-4 amg_1e-8 amg_1e-12
amg_strength_SETTINGS ?= cholmod 0.08_1 0.3_0.5
image_margin_SETTINGS ?= 0.1 1 4
coupling_SETTINGS ?= 0 250 50
transport_criterion_SETTINGS ?= dc path
endif
# The quasi-static triaxial reference of the damping and inertial-number knobs.
QS_INERTIAL ?= 0.0001
TRI := --set triaxial.max_axial_strain=$(TRI_STRAIN)

KNOBS := timestep damping inertial compress_tol relax_tol relax_timestep relax_damping relax_rattlers detach_cycles solver amg_strength image_margin coupling \
  transport_criterion

timestep_TOOL := triaxial
timestep_IN := $(B)/compress.h5
timestep_ARGS = $(TRI) --set dem.timestep_safety=$(1)
damping_TOOL := triaxial
damping_IN := $(B)/compress.h5
damping_ARGS = $(TRI) --set dem.local_damping=$(1)
inertial_TOOL := triaxial
inertial_IN := $(B)/compress.h5
inertial_ARGS = $(TRI) --set triaxial.inertial_number=$(1)
compress_tol_TOOL := compress
compress_tol_IN := $(B)/pack.h5
compress_tol_ARGS = --set servo.unbalanced_tolerance=$(1)
relax_tol_TOOL := relax
relax_tol_IN := $(B)/transport_loaded.h5
relax_tol_ARGS = --set servo.unbalanced_tolerance=$(1)
# relax's own time-step factor and the damping during relax, on the relax threshold's base; a cycle
# cap well above what the converging settings need (31,000-132,000 cycles at 2,000 particles) ends
# the ones that do not converge sooner than relax.max_cycles would
RELAX_CAP ?= 400000
relax_timestep_TOOL := relax
relax_timestep_IN := $(B)/transport_loaded.h5
relax_timestep_ARGS = --set relax.max_cycles=$(RELAX_CAP) --set relax.timestep_safety=$(1)
relax_damping_TOOL := relax
relax_damping_IN := $(B)/transport_loaded.h5
relax_damping_ARGS = --set relax.max_cycles=$(RELAX_CAP) --set dem.local_damping=$(1)
relax_rattlers_TOOL := relax
relax_rattlers_IN := $(B)/transport_loaded.h5
relax_rattlers_ARGS = --set relax.max_cycles=$(RELAX_CAP) --set relax.rattler_rest_below=$(1)
detach_cycles_TOOL := detach
detach_cycles_IN := $(B)/flow.h5
detach_cycles_ARGS = --set detach.cycles=$(1)
solver_TOOL := flow
solver_IN := $(B)/compress.h5
solver_ARGS = --set flow.gradient=$(FLOW_GRADIENT) --set flow.solver=$(word 1,$(subst _, ,$(1))) \
  $(if $(word 2,$(subst _, ,$(1))),--set flow.cg_tolerance=$(word 2,$(subst _, ,$(1))))
# amg_strength: the multigrid's strength threshold and its decay per level (setting theta_decay), at
# the default tolerance; cholmod is the reference
amg_strength_TOOL := flow
amg_strength_IN := $(B)/compress.h5
amg_strength_ARGS = --set flow.gradient=$(FLOW_GRADIENT) $(if $(filter cholmod,$(1)),--set flow.solver=cholmod,\
  --set flow.solver=amg --set flow.amg_strength=$(word 1,$(subst _, ,$(1))) \
  --set flow.amg_strength_decay=$(word 2,$(subst _, ,$(1))))
image_margin_TOOL := flow
image_margin_IN := $(B)/compress.h5
image_margin_ARGS = --set flow.gradient=$(FLOW_GRADIENT) --set flow.image_margin=$(1)
transport_criterion_TOOL := transport
transport_criterion_IN := $(B)/detach.h5
transport_criterion_ARGS = --set transport.criterion=$(1)
# coupling: detach with the flow re-solved every K cycles (0 = one-way), then transport; the case's
# state is the transport output (one whole extraction but the relaxation)
coupling_TOOL := detach
coupling_IN := $(B)/flow.h5

# How each knob is judged (analyse.* of analyse.what = fidelity) and why its default is what it is.
timestep_META := --set analyse.metric=triaxial --set analyse.reference=first \
  --set "analyse.knob=DEM time step" --set analyse.parameter=dem.timestep_safety \
  --set "analyse.reference_name=the smallest factor swept" --set analyse.tolerance=0.05 \
  --set "analyse.error_unit=RMS of q/p" --set analyse.default_setting=0.5 \
  --set "analyse.note=dt = factor x min R sqrt(rho/E), divided by the square root of the stiffest other mode's ratio to the normal one (lib/MODEL.md 1.9). The tolerance 0.05 is the paper's q/p tolerance; two equally valid runs differ by 0.015-0.03 RMS (chaotic divergence: 0.1 against 0.05), so errors below that are noise. The default 0.5 is kept although larger factors are within the tolerance: from 1.2 to 1.6 the error grows 24-fold (session 8's base: 0.0074 to 0.18, blow-up at 2.4), and the margin covers denser, stiffer or more polydisperse samples than the base one (the time-step x rolling-stiffness map shows how the limit moves)."
damping_META := --set analyse.metric=triaxial --set analyse.reference=$(OUT)/qs.rec \
  --set "analyse.knob=local damping" --set analyse.parameter=dem.local_damping \
  --set "analyse.reference_name=the quasi-static test at I = $(QS_INERTIAL) with damping 0.2" --set analyse.tolerance=0.05 \
  --set "analyse.error_unit=RMS of q/p" --set analyse.default_setting=0.2 \
  --set "analyse.note=Cundall damping costs nothing per step: it changes how far a test at I = 1e-3 is from the quasi-static response. Every setting is within the tolerance and the differences are of the order of the run-to-run scatter (0.015-0.03), so the chart does not prefer another value; 0.2 stays, the value of the reference runs this project compares with."
inertial_META := --set analyse.metric=triaxial --set analyse.reference=last \
  --set "analyse.knob=triaxial strain rate" --set analyse.parameter=triaxial.inertial_number \
  --set "analyse.reference_name=the slowest test" --set analyse.tolerance=0.05 \
  --set "analyse.error_unit=RMS of q/p" --set analyse.default_setting=0.001 \
  --set "analyse.note=The inertial number I = rate d50 sqrt(rho/p) sets the strain rate; cost grows as 1/I. The default stays at the paper's quasi-static limit 1e-3 although 1e-2 is cheaper: its error sits at the edge of the tolerance, and the errors from 3e-3 down are the run-to-run scatter."
compress_tol_META := --set analyse.metric=porosity --set analyse.reference=last \
  --set "analyse.knob=equilibrium threshold (compress)" --set analyse.parameter=servo.unbalanced_tolerance \
  --set "analyse.reference_name=the smallest threshold swept" --set analyse.tolerance=0.002 \
  --set "analyse.error_unit=porosity (-)" --set analyse.default_setting=0.00001 \
  --set "analyse.note=The unbalanced-force ratio at which compress calls the sample in equilibrium (the paper: 1e-3; the experiments: 1e-5 since session 14, the key being the one relax uses). The error is in the porosity at 100 kPa; secondary_error is the change in the rattler share of the fines' mass: 4 % of the fines' mass between 1e-3 and 1e-4 on the dense base sample of sessions 4-7, 0.25 % on session 8's loose one, against the rattler target's 5 %. A tighter threshold costs little (the chart); from 1e-3 to 1e-5 the compressed sample's contacts and rattlers barely move (data/paper/calibration.md, session 14)."
relax_tol_META := --set analyse.metric=porosity --set analyse.reference=last \
  --set "analyse.knob=equilibrium threshold (relax)" --set analyse.parameter=servo.unbalanced_tolerance \
  --set "analyse.reference_name=the smallest threshold swept" --set analyse.tolerance=0.0005 \
  --set "analyse.error_unit=porosity (-)" --set analyse.default_setting=0.00001 \
  --set "analyse.note=The same threshold in relax, after the removal of the eroded particles: its error in porosity is the error in the volumetric strain of one extraction. The base is the base sample after a second extraction at i = 5 with every detached particle let through (transport.percentile = 1), so that active fines have left as well as rattlers. Even there every threshold is far within the tolerance (porosity errors of 9e-6 at 3e-2, 3e-6 at 1e-2 and 5e-7 at 1e-3 against 1e-4, on 2,000 particles in session 5), and the cost difference is a fraction of a second per extraction; secondary_error, the change in the rattler share, was 1.4 % of the fines' mass at 3e-2 and below 0.1 % from 1e-2 on (session 5), and is 0.63 % from 3e-2 to 1e-3 and 0 from 3e-4 on session 8's base. The experiments relax to 1e-5 since session 14: on their extraction the threshold decides when the fragile skeleton collapses (at 1e-3 at i = 3-5 or not at all, at 1e-5 at i = 1.6-2 on the same samples, data/paper/calibration.md), which one relax of this chart's base cannot show."
relax_timestep_META := --set analyse.metric=porosity --set analyse.reference=first \
  --set "analyse.knob=DEM time step in relax" --set analyse.parameter=relax.timestep_safety \
  --set "analyse.reference_name=the smallest factor swept" --set analyse.tolerance=0.02 \
  --set "analyse.error_unit=porosity (-)" --set analyse.default_setting=1.0 \
  --set "analyse.note=relax.timestep_safety replaces dem.timestep_safety in relax alone (the code default 0 keeps it; the experiments set 1.0). The base is the relax threshold's (active fines gone and n = 0.61 before relax) and its skeleton collapses in relax. The porosity it ends at is chaotic: the factors 0.25 and 0.5 are equally valid and end 0.011 apart. So the tolerance is the seed-to-seed scatter of the experiments' compaction (sd of the volumetric strain at i = 5: 4.3 % or about 0.02 of porosity) and not the round-off of one equilibrium. secondary_error is the change in the rattler share of the fines' mass: it moves with the collapse (0.49 to 0.58 on this base from 0.25 to 1.0; 0.33 to 0.35 with no trend in the factor on the paper run's collapsing extraction). The relax threshold of 1e-5 is what limits the factor: from 1.4 on relax no longer reaches it (the unbalanced force stays near 2e-3: no-convergence) where the triaxial time-step chart allows 1.2. The equilibrium search is the experiments' dominant cost (86 % of the summed tool times of a 10000-particle paper run in session 14). So they relax at 1.0: half the cycles of 0.5 and a factor 1.4 below the failure. On a collapsing extraction of that run (seed 2 at i = 1.8 with 6000 particles) the factors 0.5 / 0.8 / 1.0 took 63800 / 40200 / 33600 cycles and ended at n = 0.503 / 0.498 / 0.504 from 0.523 (data/paper/calibration.md: session 15)."
relax_damping_META := --set analyse.metric=porosity --set analyse.reference=$(OUT)/relax_damping/s0.2.rec \
  --set "analyse.knob=local damping in relax" --set analyse.parameter=dem.local_damping \
  --set "analyse.reference_name=the default damping 0.2" --set analyse.tolerance=0.02 \
  --set "analyse.error_unit=porosity (-)" --set analyse.default_setting=0.2 \
  --set "analyse.note=The base of relax_timestep relaxed with another Cundall damping (in relax alone and at the config's relax factor). Damping is not a numerical knob of a collapse: the less damped skeleton compacts further. On session 14's base n = 0.43 / 0.47 / 0.52 at 0.05 / 0.2 / 0.7 with relax's factor 1.0 (0.42 / 0.48 / 0.53 with 0.5). On a collapsing extraction of the 10000-particle paper run the damping 0.5 or 0.7 let no collapse happen at all (n 0.523 kept against 0.503 at 0.2: data/paper/calibration.md: session 15) though it converges three to six times sooner. The default stays at 0.2 (the paper's and YADE's) with which the strength and compaction targets were calibrated. The tolerance is relax_timestep's."
relax_rattlers_META := --set analyse.metric=porosity --set analyse.reference=$(OUT)/relax_rattlers/s0.rec \
  --set "analyse.knob=rattlers at rest in relax" --set analyse.parameter=relax.rattler_rest_below \
  --set "analyse.reference_name=the search without rests (0)" --set analyse.tolerance=0.02 \
  --set "analyse.error_unit=porosity (-)" --set analyse.default_setting=0.0003 \
  --set "analyse.note=Below this unbalanced-force ratio every check of relax sets the particles without a contact at rest (lib/MODEL.md 4.4): Cundall damping never slows a particle in free flight, and the fines that spring out of their contacts when the fluid forces go keep hitting the skeleton. On the 10000-particle paper run of session 18 (seed 1) they held the unbalanced force at 1e-5 to 4e-5 for three quarters of each relax while the porosity stayed constant to 1e-7; with 3e-4 six extractions took 2400-8000 cycles instead of 13000-34200 and ended within 1e-6 of the same porosity, and a collapsing one (i = 3, n 0.532 to 0.510) took 16000 instead of 27200 cycles and ended 8e-6 from it. Setting free particles at rest at every check from the start of the search held that collapse back to n = 0.519: a grain falling through a collapse is free too, so the threshold must stay below the unbalanced force of a collapse (1e-3 and more). The base here collapses in relax; the tolerance is relax_timestep's. One relax is the same, the schedule is not: with 3e-4 the paper run's active erosion before the collapse fell by two thirds and one seed in three, and every seed of make default, no longer collapsed by i = 5 (README, Performance, session 19). Since session 20 the experiments set 3e-4 with every diameter x 400 instead of x 200, the scale at which their targets have the verdicts they had without rests (data/paper/calibration.md, session 20); the code default stays 0, which is this chart's reference."
detach_cycles_META := --set analyse.metric=detached --set analyse.reference=last \
  --set "analyse.knob=detach cycles" --set analyse.parameter=detach.cycles \
  --set "analyse.reference_name=the most cycles swept" --set analyse.tolerance=0.02 \
  --set "analyse.error_unit=M_d/M0" --set analyse.default_setting=1000 \
  --set "analyse.note=The paper's Fig. 3 question: M_d grows with the cycles because the frozen fluid forces keep acting on moving particles; the most cycles is a reference only in name. drift_velocity is the packing's drift at the check (m/s); it grows with the scale of the grains. On session 14's default (diameters x 200: drift 0.31 m/s at 1,000 cycles) every count from 100 up is within the tolerance (1,000: 0.012). On session 8's (x 600) the packing moved ten times faster under the frozen forces than on the dense base of sessions 4-7 (drift 0.94 m/s at 1,000 cycles), 1,000 was 0.045 off and M_d/M0 settled only between 3,000 and 10,000 cycles (3,000: 0.003 off in one run, 0.028 in another). On session 20's default (x 400) the drift at 1,000 cycles is 0.62 m/s, twice x 200's, and 1,000 is 0.029 off (outside, as on x 600); M_d/M0 is not monotonic in the count there (1,000: 0.48, 3,000: 0.45, 30,000: 0.45). The default stays at the paper's 1000: the paper's procedure fixes it, the eroded mass (transport) is decided on the detached particles finer than Dc35, and the drift grows linearly with the cycles (the paper's Fig. 3 argument for a small count)."
solver_META := --set analyse.metric=fluid_force --set analyse.reference=first \
  --set "analyse.knob=flow solver and tolerance" --set "analyse.parameter=flow.solver, flow.cg_tolerance" \
  --set "analyse.reference_name=the direct solve (CHOLMOD)" --set analyse.tolerance=1e-4 \
  --set "analyse.error_unit=relative L2 error of the fluid forces" --set analyse.default_setting=amg_1e-10 \
  --set "analyse.note=Settings are solver_tolerance. secondary_error is the relative permeability error. The default was amg at 1e-12; it is now 1e-10: fluid forces within 4e-9 of the direct solve and the worst pore's flux imbalance at 1e-4 (bench_flow, 20,000 spheres: 33 AMG-CG iterations against 42, the solve 20 % shorter). 1e-8 saves 10 more iterations but leaves a pore's flux imbalance at 0.7 %, and 1e-6 is within the force tolerance but 40 times closer to it; the whole-process times of this chart differ by less than their noise at 2,000 particles (the solve is a small part of it). CHOLMOD is slower already at 2,000 particles and grows superlinearly."
amg_strength_META := --set analyse.metric=fluid_force --set analyse.reference=first \
  --set "analyse.knob=multigrid strength threshold" --set "analyse.parameter=flow.amg_strength, flow.amg_strength_decay" \
  --set "analyse.reference_name=the direct solve (CHOLMOD)" --set analyse.tolerance=1e-4 \
  --set "analyse.error_unit=relative L2 error of the fluid forces" --set analyse.default_setting=0.3_0.5 \
  --set "analyse.note=Settings are theta_decay: pores i, j are strongly coupled on level l when |a_ij| >= theta decay^l sqrt(a_ii a_jj) (lib/amg.h). Every setting solves to the same relative residual (flow.cg_tolerance), so the errors are all far within the tolerance and the knob is one of cost only. At this chart's 2,000 particles the multigrid is a small part of a whole flow job and the costs differ by about their noise (0.09-0.10 s), but for theta 0.5 on every level (0.25 s: its set-up took 0.17 s instead of 0.01 s in a rerun, the coarse levels shrinking slowly); the default 0.3_0.5 (session 13; 0.08_1 before) was chosen from bench_flow at 5,000 and 100,000 spheres, where it takes the CG from 31 to 18 and from 38 to 21 iterations (README, Performance)."
image_margin_META := --set analyse.metric=fluid_force --set analyse.reference=last \
  --set "analyse.knob=periodic image margin" --set analyse.parameter=flow.image_margin \
  --set "analyse.reference_name=the widest margin swept" --set analyse.tolerance=1e-6 \
  --set "analyse.error_unit=relative L2 error of the fluid forces" --set analyse.default_setting=1 \
  --set "analyse.note=The initial margin of periodic images around the cell, in largest diameters; flow grows it until the triangulation is verified, so a small margin costs a regrowth, never accuracy (every error is round-off). The cost differences below 2 are within the timing noise; 1 stays."
coupling_META := --set analyse.metric=extraction --set analyse.reference=last \
  --set "analyse.knob=fluid-solid coupling in detach" --set analyse.parameter=detach.refresh_every \
  --set "analyse.reference_name=the most frequent refresh swept" --set analyse.tolerance=0.01 \
  --set "analyse.error_unit=M_e/M0 of one extraction" --set analyse.default_setting=0 \
  --set "analyse.note=Setting K: the flow is solved again on the moved packing every K of the detach cycles (0: the paper's one-way coupling, forces frozen). The error is in the eroded mass of one extraction (detach + transport); secondary_error is the error in M_d/M0; drift_velocity is the packing's drift at the check. One-way coupling is enough where the error stays within the tolerance at the sweep's K: it changed M_e/M0 by 0.004 at a twentieth of the cost of K = 10 on the base of sessions 4-7, and by 0.0005 at a fifteenth of it on session 8's."
transport_criterion_META := --set analyse.metric=extraction --set analyse.reference=first \
  --set "analyse.knob=transport criterion" --set analyse.parameter=transport.criterion \
  --set "analyse.reference_name=the paper's controlling size Dc35" --set analyse.tolerance=0.01 \
  --set "analyse.error_unit=M_e/M0 of one extraction" --set analyse.default_setting=dc \
  --set "analyse.note=path: a detached particle erodes when the pore nearest to it belongs to a cluster of throats wider than it that percolates through the periodic cell along the flow (lib/percolation.h); dc: finer than Dc35 of the coarse fraction's constrictions (the paper's). The error is the change in the eroded mass of one extraction (here mostly rattlers); the default stays the paper's criterion, the path one is the option that tests its stated limitation."
REV_META := --set "analyse.knob=sample size (REV)" --set analyse.parameter=pack.count \
  --set "analyse.reference_name=the tolerances of the sd over seeds" --set analyse.tolerance=1 \
  --set "analyse.error_unit=largest sd over its tolerance" --set analyse.default_setting=2000 \
  --set "analyse.note=Per N: pack, compress, flow at i = $(FLOW_GRADIENT), detach, transport and a triaxial test to ea = $(TRI_STRAIN), for seeds $(REV_SEEDS); seconds is the mean CPU time of that chain per seed. Error = the largest of sd(peak phi)/1 deg, sd(rattler share)/2.5 %, sd(k)/(10 % of k), sd(M_e/M0)/2.5 %."

.PHONY: fidelity knobs
fidelity: $(OUT)/report.md

# --- the base sample -------------------------------------------------------------------------------
$(B)/pack.h5: $(CONFIG) $(BIN)/pack
	@mkdir -p $(@D)
	$(BIN)/pack --out $@ $(RUN) --set pack.count=$(N_BASE) --set pack.seed=$(BASE_SEED)
$(B)/compress.h5: $(B)/pack.h5 $(CONFIG) $(BIN)/compress
	$(BIN)/compress --in $< --out $@ $(RUN)
$(B)/flow.h5: $(B)/compress.h5 $(CONFIG) $(BIN)/flow
	$(BIN)/flow --in $< --out $@ $(RUN) --set flow.gradient=$(FLOW_GRADIENT)
$(B)/detach.h5: $(B)/flow.h5 $(CONFIG) $(BIN)/detach
	$(BIN)/detach --in $< --out $@ $(RUN)
$(B)/transport.h5: $(B)/detach.h5 $(CONFIG) $(BIN)/transport
	$(BIN)/transport --in $< --out $@ $(RUN)
# The relax threshold's base: the base sample relaxed, then eroded again at i = LOADED_GRADIENT with
# every detached particle let through (transport.percentile = 1), so that active fines leave and
# relax has a skeleton to re-equilibrate (after the first extraction only rattlers have left).
LOADED_GRADIENT ?= 5
$(B)/relax.h5: $(B)/transport.h5 $(CONFIG) $(BIN)/relax
	$(BIN)/relax --in $< --out $@ $(RUN)
$(B)/flow_loaded.h5: $(B)/relax.h5 $(CONFIG) $(BIN)/flow
	$(BIN)/flow --in $< --out $@ $(RUN) --set flow.gradient=$(LOADED_GRADIENT)
$(B)/detach_loaded.h5: $(B)/flow_loaded.h5 $(CONFIG) $(BIN)/detach
	$(BIN)/detach --in $< --out $@ $(RUN)
$(B)/transport_loaded.h5: $(B)/detach_loaded.h5 $(CONFIG) $(BIN)/transport
	$(BIN)/transport --in $< --out $@ $(RUN) --set transport.percentile=1

# --- one case per knob and setting -----------------------------------------------------------------
# $(1) knob, $(2) setting
define case_rule
$(OUT)/$(1)/s$(2).rec: $$($(1)_IN) $(CONFIG) $(BIN)/$$($(1)_TOOL) $(PIPE_DIR)timed.sh
	$(TIMED) $$@ $(2) $(OUT)/$(1)/s$(2).h5 -- $(BIN)/$$($(1)_TOOL) --in $$< --out $(OUT)/$(1)/s$(2).h5 $(RUN) $$(call $(1)_ARGS,$(2))
endef
$(foreach k,$(filter-out coupling,$(KNOBS)),$(foreach s,$($(k)_SETTINGS),$(eval $(call case_rule,$(k),$(s)))))

define coupling_rule
$(OUT)/coupling/s$(1).rec: $(B)/flow.h5 $(CONFIG) $(BIN)/detach $(BIN)/transport $(PIPE_DIR)timed.sh
	@mkdir -p $(OUT)/coupling
	$(TIMED) $$@ $(1) $(OUT)/coupling/s$(1)_transport.h5 -- bash -c 'set -e; \
	  $(BIN)/detach --in $$< --out $(OUT)/coupling/s$(1)_detach.h5 $(RUN) --set detach.refresh_every=$(1); \
	  $(BIN)/transport --in $(OUT)/coupling/s$(1)_detach.h5 --out $(OUT)/coupling/s$(1)_transport.h5 $(RUN)'
endef
$(foreach s,$(coupling_SETTINGS),$(eval $(call coupling_rule,$(s))))

# the quasi-static triaxial reference
$(OUT)/qs.rec: $(B)/compress.h5 $(CONFIG) $(BIN)/triaxial $(PIPE_DIR)timed.sh
	$(TIMED) $@ $(QS_INERTIAL) $(OUT)/qs.h5 -- $(BIN)/triaxial --in $< --out $(OUT)/qs.h5 $(RUN) $(TRI) \
	  --set triaxial.inertial_number=$(QS_INERTIAL)

define knob_rule
$(OUT)/$(1).csv: $(foreach s,$($(1)_SETTINGS),$(OUT)/$(1)/s$(s).rec) $(if $(filter damping,$(1)),$(OUT)/qs.rec) $(BIN)/analyse
	$(BIN)/analyse --out $$@ --force --quiet --set analyse.what=fidelity $$($(1)_META) \
	  $(foreach s,$($(1)_SETTINGS),--in $(OUT)/$(1)/s$(s).rec)
endef
$(foreach k,$(KNOBS),$(eval $(call knob_rule,$(k))))

# --- the sample size (REV): N x seeds, each case a chain of tools in its own folder ----------------
define rev_rule
$(OUT)/rev/n$(1)_s$(2).rec: $(CONFIG) $(BIN)/pack $(BIN)/compress $(BIN)/flow $(BIN)/detach $(BIN)/transport $(BIN)/triaxial $(PIPE_DIR)timed.sh
	@mkdir -p $(OUT)/rev/n$(1)_s$(2)
	$(TIMED) $$@ $(1) $(OUT)/rev/n$(1)_s$(2) -- bash -c 'set -e; d=$(OUT)/rev/n$(1)_s$(2); \
	  $(BIN)/pack --out $$$$d/pack.h5 $(RUN) --set pack.count=$(1) --set pack.seed=$(2); \
	  $(BIN)/compress --in $$$$d/pack.h5 --out $$$$d/compress.h5 $(RUN); \
	  $(BIN)/flow --in $$$$d/compress.h5 --out $$$$d/flow.h5 $(RUN) --set flow.gradient=$(FLOW_GRADIENT); \
	  $(BIN)/detach --in $$$$d/flow.h5 --out $$$$d/detach.h5 $(RUN); \
	  $(BIN)/transport --in $$$$d/detach.h5 --out $$$$d/transport.h5 $(RUN); \
	  $(BIN)/triaxial --in $$$$d/compress.h5 --out $$$$d/triaxial.h5 $(RUN) $(TRI)'
endef
$(foreach n,$(REV_N),$(foreach s,$(REV_SEEDS),$(eval $(call rev_rule,$(n),$(s)))))

$(OUT)/rev.csv: $(foreach n,$(REV_N),$(foreach s,$(REV_SEEDS),$(OUT)/rev/n$(n)_s$(s).rec)) $(BIN)/analyse
	$(BIN)/analyse --out $@ --force --quiet --set analyse.what=fidelity_rev $(REV_META) \
	  $(foreach n,$(REV_N),$(foreach s,$(REV_SEEDS),--in $(OUT)/rev/n$(n)_s$(s).rec))

# --- stability maps: two knobs at once (analyse.what = fidelity_map) ----------------------------------
# dt_map: the time-step factor against the rolling stiffness alpha_r (the time step is
# f min R sqrt(rho/E), which does not see the rolling stiffness): a short triaxial test per cell.
ifeq ($(QUICK),)
dt_map_X ?= 0.2 0.35 0.5 0.7 1.0 1.4 2.0
dt_map_Y ?= 0.3 1 3 10 30
else
dt_map_X ?= 0.3 0.9 2.0
dt_map_Y ?= 1 30
endif
MAP_STRAIN ?= 0.02
MAPS := dt_map
dt_map_SETTINGS := $(foreach y,$(dt_map_Y),$(foreach x,$(dt_map_X),$(x)_$(y)))
dt_map_META := --set analyse.metric=triaxial --set "analyse.knob=time step x rolling stiffness" \
  --set "analyse.parameter=dem.timestep_safety x dem.rolling_stiffness" --set analyse.tolerance=0.01 \
  --set "analyse.error_unit=RMS of q/p" --set analyse.default_setting=0.5_1 \
  --set "analyse.reference_name=the smallest factor of the same rolling stiffness" \
  --set "analyse.note=Each cell is a triaxial test to ea = $(MAP_STRAIN) on the base sample. The time step does not depend on the rolling stiffness; the map shows from which factor each rolling stiffness fails or drifts from the small-step result."
define map_case_rule
$(OUT)/dt_map/s$(1).rec: $(B)/compress.h5 $(CONFIG) $(BIN)/triaxial $(PIPE_DIR)timed.sh
	$(TIMED) $$@ $(1) $(OUT)/dt_map/s$(1).h5 -- $(BIN)/triaxial --in $$< --out $(OUT)/dt_map/s$(1).h5 $(RUN) \
	  --set triaxial.max_axial_strain=$(MAP_STRAIN) --set dem.timestep_safety=$(word 1,$(subst _, ,$(1))) \
	  --set dem.rolling_stiffness=$(word 2,$(subst _, ,$(1)))
endef
$(foreach s,$(dt_map_SETTINGS),$(eval $(call map_case_rule,$(s))))

# rate_map: the triaxial inertial number against the sample size N (seed 1 of the REV's compressed
# samples): where does a faster test stop being quasi-static, and does it depend on N?
ifeq ($(QUICK),)
rate_map_X ?= 0.0003 0.001 0.003 0.01 0.03
else
rate_map_X ?= 0.001 0.01 0.03
endif
rate_map_Y ?= $(REV_N)
MAPS += rate_map
rate_map_SETTINGS := $(foreach y,$(rate_map_Y),$(foreach x,$(rate_map_X),$(x)_$(y)))
rate_map_META := --set analyse.metric=triaxial --set "analyse.knob=strain rate x sample size" \
  --set "analyse.parameter=triaxial.inertial_number x pack.count" --set analyse.tolerance=0.05 \
  --set "analyse.error_unit=RMS of q/p" --set analyse.default_setting=0.001_2000 \
  --set "analyse.reference_name=the slowest test of the same N" \
  --set "analyse.note=Each cell is a triaxial test to ea = $(TRI_STRAIN) on the compressed sample of seed 1 of that size (the REV cases). The error of a faster test against the slowest of the same N; small samples scatter more from run to run, which sets the floor of each row."
define rate_case_rule
$(OUT)/rate_map/s$(1).rec: $(OUT)/rev/n$(word 2,$(subst _, ,$(1)))_s1.rec $(CONFIG) $(BIN)/triaxial $(PIPE_DIR)timed.sh
	$(TIMED) $$@ $(1) $(OUT)/rate_map/s$(1).h5 -- $(BIN)/triaxial --in $(OUT)/rev/n$(word 2,$(subst _, ,$(1)))_s1/compress.h5 \
	  --out $(OUT)/rate_map/s$(1).h5 $(RUN) $(TRI) --set triaxial.inertial_number=$(word 1,$(subst _, ,$(1)))
endef
$(foreach s,$(rate_map_SETTINGS),$(eval $(call rate_case_rule,$(s))))

# solver_map: the AMG tolerance against the porosity of the packing (the base sample dense, after its
# rattlers eroded, and as packed): y is each case's porosity (analyse.map_y = porosity). The packed
# cloud (n = 0.70) is above flow.max_porosity, which the map lifts: it charts the solver past the
# range the flow accepts by default.
ifeq ($(QUICK),)
solver_map_X ?= 1e-4 1e-6 1e-8 1e-10 1e-12
else
solver_map_X ?= 1e-4 1e-12
endif
solver_map_STATES := dense:$(B)/compress.h5 eroded:$(B)/transport.h5 packed:$(B)/pack.h5
MAPS += solver_map
solver_map_SETTINGS := $(foreach y,$(solver_map_STATES),$(foreach x,$(solver_map_X),$(x)_$(word 1,$(subst :, ,$(y)))))
solver_map_META := --set analyse.metric=fluid_force --set "analyse.knob=solver tolerance x porosity" \
  --set "analyse.parameter=flow.cg_tolerance x porosity" --set analyse.tolerance=1e-4 --set analyse.map_y=porosity \
  --set "analyse.error_unit=relative L2 error of the fluid forces" --set analyse.default_setting=1e-10_dense \
  --set "analyse.reference_name=the tightest tolerance of the same packing" \
  --set "analyse.note=AMG-CG at each tolerance on three packings of the base sample: compressed (dense), after the first extraction (its rattlers eroded) and as packed (before compression, the loosest). Errors against the tightest tolerance of the same packing."
define solver_case_rule
$(OUT)/solver_map/s$(1)_$(2).rec: $(3) $(CONFIG) $(BIN)/flow $(PIPE_DIR)timed.sh
	$(TIMED) $$@ $(1)_$(2) $(OUT)/solver_map/s$(1)_$(2).h5 -- $(BIN)/flow --in $(3) --out $(OUT)/solver_map/s$(1)_$(2).h5 \
	  $(RUN) --set flow.gradient=$(FLOW_GRADIENT) --set flow.solver=amg --set flow.cg_tolerance=$(1) \
	  --set flow.max_porosity=1
endef
$(foreach y,$(solver_map_STATES),$(foreach x,$(solver_map_X),$(eval $(call solver_case_rule,$(x),$(word 1,$(subst :, ,$(y))),$(word 2,$(subst :, ,$(y)))))))

# --- the conductance model against exact Stokes permeabilities (issue 10 item 4) -------------------
# Simple cubic arrays from dilute to touching (Zick & Homsy), body- and face-centred cubic arrays
# from a solid fraction of 0.35 to touching (our lattice Boltzmann values, data/stokes_cubic_arrays_lbm.csv,
# tests/bench/stokes_lbm.cpp, within 0.2 % of Zick & Homsy on simple cubic), as lattices
# (co-spherical: the triangulation's degenerate case) and with their centres moved by 1e-6
# (tests/bench/bench_conductance.cpp).
CONDUCTANCE_BENCH := $(ROOT)/build/bench/bench_conductance
$(CONDUCTANCE_BENCH): $(ROOT)/tests/bench/bench_conductance.cpp
	$(MAKE) --no-print-directory -C $(ROOT) build/bench/bench_conductance
# Random arrays of equal spheres (random sequential addition, and the same packs compressed at
# several frictions) against the lattice-Boltzmann fit of van der Hoef, Beetstra & Kuipers (2005)
# (tests/bench/bench_random_arrays.cpp).
RANDOM_ARRAYS_BENCH := $(ROOT)/build/bench/bench_random_arrays
RANDOM_ARRAYS_N := $(if $(QUICK),400,2000)
$(RANDOM_ARRAYS_BENCH): $(ROOT)/tests/bench/bench_random_arrays.cpp
	$(MAKE) --no-print-directory -C $(ROOT) build/bench/bench_random_arrays
# Both charts three times: the paper's hydraulic-radius conductance (suffix ""), with a Sampson
# orifice in series in every throat (suffix _orifice, flow.orifice_weight = 0.3), and the
# constriction model (suffix _constriction, flow.conductance_model's default since session 15).
ORIFICE_WEIGHT := 0.3
define conductance_rules
$(OUT)/conductance$(1).csv: $(CONDUCTANCE_BENCH) $(ROOT)/data/stokes_sc_arrays.csv $(ROOT)/data/stokes_cubic_arrays_lbm.csv
	@mkdir -p $$(@D)
	$(CONDUCTANCE_BENCH) --table $(ROOT)/data/stokes_sc_arrays.csv \
	  --table $(ROOT)/data/stokes_cubic_arrays_lbm.csv --lattices bcc,fcc $(2) --out $$@ > /dev/null
$(OUT)/random_arrays$(1).csv: $(RANDOM_ARRAYS_BENCH)
	@mkdir -p $$(@D)
	$(RANDOM_ARRAYS_BENCH) --n $(RANDOM_ARRAYS_N) $(2) --out $$@ > /dev/null 2> $$(@D)/random_arrays$(1).log
fidelity: $(OUT)/conductance$(1).csv $(OUT)/random_arrays$(1).csv
endef
$(eval $(call conductance_rules,,))
$(eval $(call conductance_rules,_orifice,--orifice $(ORIFICE_WEIGHT)))
$(eval $(call conductance_rules,_constriction,--model constriction))

# --- the flow on degenerate inputs (issue 10 item 6) -------------------------------------------------
# Simple, body-centred and face-centred cubic lattices, spheres from 0.8 to 1.1 x touching, unmoved
# (with and without flow.degeneracy_jitter) and moved by 1e-12 to 1e-6 of the step: each case ok,
# inaccurate or failed with its error, one map per lattice (tests/bench/bench_degenerate.cpp).
DEGENERATE_BENCH := $(ROOT)/build/bench/bench_degenerate
$(DEGENERATE_BENCH): $(ROOT)/tests/bench/bench_degenerate.cpp
	$(MAKE) --no-print-directory -C $(ROOT) build/bench/bench_degenerate
$(OUT)/degenerate.csv: $(DEGENERATE_BENCH)
	@mkdir -p $(@D)
	$(DEGENERATE_BENCH) --out $@ > /dev/null
fidelity: $(OUT)/degenerate.csv

# every map's table: its cases' run records (the same rule for each map of MAPS, complete from here on)
define map_csv_rule
$(OUT)/$(1).csv: $(foreach s,$($(1)_SETTINGS),$(OUT)/$(1)/s$(s).rec) $(BIN)/analyse
	$(BIN)/analyse --out $$@ --force --quiet --set analyse.what=fidelity_map $($(1)_META) \
	  $(foreach s,$($(1)_SETTINGS),--in $(OUT)/$(1)/s$(s).rec)
endef
$(foreach m,$(MAPS),$(eval $(call map_csv_rule,$(m))))

# every knob's and map's table without the report (MAPS is complete only from here on)
knobs: $(foreach k,$(KNOBS) rev $(MAPS),$(OUT)/$(k).csv)

# --- the report ------------------------------------------------------------------------------------
$(OUT)/report.md: $(foreach k,$(KNOBS) rev $(MAPS),$(OUT)/$(k).csv) $(BIN)/analyse
	$(BIN)/analyse --out $@ --force --quiet --set analyse.what=fidelity_report \
	  $(foreach k,$(KNOBS) rev $(MAPS),--in $(OUT)/$(k)_summary.csv)

# `make -f pipelines/fidelity.mk print-<knob>`: the settings it sweeps (print-rev: the sizes N)
print-rev:
	@echo $(REV_N)
print-%:
	@echo $($*_SETTINGS)
