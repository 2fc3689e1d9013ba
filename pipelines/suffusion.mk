# The suffusion pipeline (paper §3-4, Figure 1): pack -> compress, then for every hydraulic gradient
# of the schedule the extraction flow -> detach -> transport -> relax, repeated at the same gradient
# until an extraction erodes nothing (at most MAX_REPETITIONS), then the next gradient.
#
#   make -f pipelines/suffusion.mk EXP=data/default [OUT=runs/default] [SEED=k] [GRADIENTS="0.50 1.00"] [target]
#
# Targets: suffusion (default: the whole schedule and summary.csv), compress, gradient-<i>,
#   method-figures (Figures 2 and 3 of the paper, CSV + PNG), print-schedule.
# Files:   $(OUT)/pack.h5, $(OUT)/compress.h5, $(OUT)/g<i>/xNN_{flow,detach,transport,relax}.h5,
#   $(OUT)/g<i>/final.h5 (the state after the last repetition at gradient i), $(OUT)/summary.csv.
#
# The first flow of the schedule runs the scene check (flow.scene_check_gradient = the last gradient):
# a warning when no active fine can meet the detachment criterion within the schedule.
# Every state is kept and named by gradient and repetition. Every rule depends on its input state,
# the experiment config and its tool binary. The repetition loop is not a static DAG: the rule of
# g<i>/final.h5 runs one repetition at a time through a sub-make and reads how much it eroded, so a
# killed run resumes at the first missing state, `make -n` prints the commands of the next
# repetition it cannot yet decide beyond, and `make -j` runs independent branches together (the
# method figures' cases, the triaxial tests of pipelines/triaxial.mk).
include $(dir $(lastword $(MAKEFILE_LIST)))common.mk
OUT  ?= $(ROOT)/runs/$(notdir $(EXP))
CONFIG := $(EXP)/config.json
# THREADS empty: each tool chooses (all cores for large samples, 1 for small ones).
THREADS ?=
RUN = --config $(CONFIG) $(if $(THREADS),--threads $(THREADS)) --force $(if $(VERBOSE),,--brief)
# SEED: the packing's random seed (pack.seed), overriding the config's; pipelines/seeds.mk sets it.
# PACK_SET: extra options of pack; DEM_SET: extra options of the DEM tools (compress, detach, relax),
# e.g. PACK_SET="--set pack.diameter_scale=100" DEM_SET="--set servo.max_strain_rate=0.1"
# (pipelines/pi_sweep.mk). FLOW_SET, DETACH_SET and TRANSPORT_SET: extra options of flow, detach and
# transport alone (pipelines/ablation.mk). They are not part of the state names: give each variant
# its own OUT.
SEED ?=
PACK_SET ?=
DEM_SET ?=
FLOW_SET ?=
DETACH_SET ?=
TRANSPORT_SET ?=

# The gradient schedule, as a list (GRADIENTS, two decimals each: they name the folders g<i>), set in
# $(EXP)/experiment.mk or on the command line. The default is the paper's schedule up to i = 3:
# steps of 0.05 below 0.2, of 0.2 up to 3 (data/paper/experiment.mk continues with steps of 0.5 to 5).
MAX_REPETITIONS ?= 10
# STOP_FRACTION f > 0 also ends a gradient's repetitions at an extraction that erodes at most f M0
# (M0 the initial mass of fines): the paper's "until no particle erodes" counts particles, so a
# larger sample, in which some particle nearly always goes, runs more extractions per gradient for
# the same eroded mass per extraction (10,000 particles: 10 at nearly every gradient, 2,000: 1-5;
# data/paper/calibration.md, session 15). 0 (default) = the paper's rule alone.
STOP_FRACTION ?= 0
-include $(EXP)/experiment.mk
GRADIENTS ?= 0.05 0.10 0.15 0.20 0.40 0.60 0.80 1.00 1.20 1.40 1.60 1.80 2.00 2.20 2.40 2.60 2.80 3.00
ifeq ($(strip $(GRADIENTS)),)
$(error empty gradient schedule (GRADIENTS))
endif
LAST_GRADIENT := $(lastword $(GRADIENTS))
DRY := $(findstring n,$(firstword -$(MAKEFLAGS)))

.PHONY: suffusion compress method-figures print-schedule
suffusion: $(OUT)/summary.csv

print-schedule:
	@echo "gradients: $(GRADIENTS)"
	@echo "max repetitions per gradient: $(MAX_REPETITIONS)"
	@echo "stop fraction of M0 per extraction: $(STOP_FRACTION)"

compress: $(OUT)/compress.h5

$(OUT)/pack.h5: $(CONFIG) $(BIN)/pack
	@mkdir -p $(@D)
	$(LAUNCH) $(BIN)/pack --out $@ $(RUN) $(if $(SEED),--set pack.seed=$(SEED)) $(PACK_SET)

$(OUT)/compress.h5: $(OUT)/pack.h5 $(CONFIG) $(BIN)/compress
	$(LAUNCH) $(BIN)/compress --in $< --out $@ $(RUN) $(DEM_SET)

# --- one extraction: xNN = repetition NN at the gradient of the folder g<i> ---------------------
# Input of repetition 01 at gradient i: the final state of the previous gradient (or compress.h5).
prev_final = $(if $(filter x,$(call before,$(1),$(GRADIENTS))),$(OUT)/compress.h5,$(OUT)/g$(call before,$(1),$(GRADIENTS))/final.h5)
# 1-based position of gradient $(1) in the schedule
step_index = $(words $(call upto,$(1),$(GRADIENTS)))

define gradient_rules
$(OUT)/g$(1)/x01_flow.h5: $(call prev_final,$(1)) $(CONFIG) $(BIN)/flow
	@mkdir -p $$(@D)
	$(LAUNCH) $(BIN)/flow --in $$< --out $$@ $(RUN) --set flow.gradient=$(1) $(FLOW_SET) \
	  --set flow.gradient_step=$(call step_index,$(1)) --set flow.repetition=1 \
	  $(if $(filter 1,$(call step_index,$(1))),--set flow.scene_check_gradient=$(LAST_GRADIENT))

$(OUT)/g$(1)/final.h5: $(call prev_final,$(1)) $(CONFIG) $(BIN)/flow $(BIN)/detach $(BIN)/transport $(BIN)/relax
	+@r=1; while :; do rr=$$$$(printf %02d $$$$r); \
	  $(MAKE) --no-print-directory -f $(PIPE_DIR)suffusion.mk EXP=$(EXP) OUT=$(OUT) BIN=$(BIN) \
	    -o $(call prev_final,$(1)) $(OUT)/g$(1)/x$$$${rr}_relax.h5; \
	  if [ -n "$(DRY)" ]; then echo "# then: repeat at i = $(1) while an extraction erodes something (at most $(MAX_REPETITIONS) times), then $$@"; break; fi; \
	  n=$$$$($(BIN)/analyse --in $(OUT)/g$(1)/x$$$${rr}_transport.h5 --out - --quiet --set analyse.what=value --set analyse.key=eroded_count_step); \
	  echo "i = $(1), repetition $$$$r: eroded $$$$n particles"; \
	  small=; $(if $(filter-out 0 0.0,$(STOP_FRACTION)),f=$$$$($(BIN)/analyse --in $(OUT)/g$(1)/x$$$${rr}_transport.h5 --out - --quiet \
	    --set analyse.what=value --set analyse.key=eroded_mass_step_over_M0) && \
	  if [ "$$$$(printf '%s\n%s\n' "$$$$f" "$(STOP_FRACTION)" | sort -g | head -n 1)" = "$$$$f" ]; then small=1; \
	    echo "i = $(1) repetition $$$$r: eroded $$$$f of M0 (at most STOP_FRACTION = $(STOP_FRACTION))"; fi;) \
	  if [ "$$$$n" = 0 ] || [ -n "$$$$small" ] || [ $$$$r -ge $(MAX_REPETITIONS) ]; then cp $(OUT)/g$(1)/x$$$${rr}_relax.h5 $$@.tmp.$$$$$$$$ && mv $$@.tmp.$$$$$$$$ $$@; break; fi; \
	  r=$$$$((r+1)); \
	done

.PHONY: gradient-$(1)
gradient-$(1): $(OUT)/g$(1)/final.h5
endef
$(foreach g,$(GRADIENTS),$(eval $(call gradient_rules,$(g))))

# Every state of the pattern chains below is kept (never deleted as an intermediate): the states are
# the record of the run. The target patterns are listed, as .PRECIOUS needs them.
.PRECIOUS: $(OUT)/g%_flow.h5 $(OUT)/g%_detach.h5 $(OUT)/g%_transport.h5 $(OUT)/g%_relax.h5 $(OUT)/method/detach_c%.h5

# Repetition NN+1 starts from the relaxed state of repetition NN at the same gradient, and takes its
# gradient and schedule step from that state (values, not the folder's name; `analyse` fails with
# the state's name if one is missing, and the recipe stops).
define repetition_rule
.PRECIOUS: $(OUT)/g%/x$(2)_flow.h5
$(OUT)/g%/x$(2)_flow.h5: $(OUT)/g%/x$(1)_relax.h5 $(CONFIG) $(BIN)/flow
	g=$$$$($(BIN)/analyse --in $$< --out - --quiet --set analyse.what=value --set analyse.key=gradient) && \
	k=$$$$($(BIN)/analyse --in $$< --out - --quiet --set analyse.what=value --set analyse.key=extraction_step) && \
	$(LAUNCH) $(BIN)/flow --in $$< --out $$@ $(RUN) --set flow.gradient=$$$$g $(FLOW_SET) \
	  --set flow.gradient_step=$$$$k --set flow.repetition=$(3)
endef
# The repetitions 01 .. MAX_REPETITIONS, numbered in make itself from one shell call: this file is
# read again for every extraction (the loop of final.h5), and a shell per number cost about 0.1 s each
# time.
REPETITIONS := $(shell seq -f %02g 1 $(MAX_REPETITIONS))
# "NN:MM": a repetition and the next
REPETITION_PAIRS := $(join $(addsuffix :,$(wordlist 1,$(words $(wordlist 2,999,$(REPETITIONS))),$(REPETITIONS))),$(wordlist 2,999,$(REPETITIONS)))
pair_part = $(word $(1),$(subst :, ,$(2)))
$(foreach p,$(REPETITION_PAIRS),$(eval $(call repetition_rule,$(call pair_part,1,$(p)),$(call pair_part,2,$(p)),$(patsubst 0%,%,$(call pair_part,2,$(p))))))

$(OUT)/g%_detach.h5: $(OUT)/g%_flow.h5 $(CONFIG) $(BIN)/detach
	$(LAUNCH) $(BIN)/detach --in $< --out $@ $(RUN) $(DEM_SET) $(DETACH_SET)

$(OUT)/g%_transport.h5: $(OUT)/g%_detach.h5 $(CONFIG) $(BIN)/transport
	$(LAUNCH) $(BIN)/transport --in $< --out $@ $(RUN) $(TRANSPORT_SET)

$(OUT)/g%_relax.h5: $(OUT)/g%_transport.h5 $(CONFIG) $(BIN)/relax
	$(LAUNCH) $(BIN)/relax --in $< --out $@ $(RUN) $(DEM_SET)

# --- the summary: one row per extraction, in order -----------------------------------------------
$(OUT)/summary.csv: $(OUT)/g$(LAST_GRADIENT)/final.h5 $(BIN)/analyse
	$(BIN)/analyse --out $@ --force --quiet --set analyse.what=extraction_table \
	  $(foreach g,$(GRADIENTS),$$(ls $(OUT)/g$(g)/x*_relax.h5 | sort | sed 's/^/--in /'))

# --- the paper's method checks (Figures 2 and 3) --------------------------------------------------
LAMBDAS ?= 0.001 0.002 0.005 0.01 0.02 0.05 0.1 0.2 0.5 1
FIG3_GRADIENT ?= 1.2
FIG3_CYCLES ?= 10 100 300 1000 3000 10000 30000
method-figures: $(OUT)/method/fig2_detached_vs_threshold.csv $(OUT)/method/fig3_detached_vs_cycles.csv

$(OUT)/method/flow_i0.h5: $(OUT)/compress.h5 $(CONFIG) $(BIN)/flow
	@mkdir -p $(@D)
	$(LAUNCH) $(BIN)/flow --in $< --out $@ $(RUN) --set flow.gradient=0
$(OUT)/method/detach_i0.h5: $(OUT)/method/flow_i0.h5 $(CONFIG) $(BIN)/detach
	$(LAUNCH) $(BIN)/detach --in $< --out $@ $(RUN) $(DEM_SET)
$(OUT)/method/fig2_detached_vs_threshold.csv: $(OUT)/method/detach_i0.h5 $(BIN)/analyse
	$(BIN)/analyse --in $< --out $@ --force --quiet --set analyse.what=detached_vs_threshold --set "analyse.thresholds=$(LAMBDAS)"

$(OUT)/method/flow_fig3.h5: $(OUT)/compress.h5 $(CONFIG) $(BIN)/flow
	@mkdir -p $(@D)
	$(LAUNCH) $(BIN)/flow --in $< --out $@ $(RUN) --set flow.gradient=$(FIG3_GRADIENT)
$(OUT)/method/detach_c%.h5: $(OUT)/method/flow_fig3.h5 $(CONFIG) $(BIN)/detach
	$(LAUNCH) $(BIN)/detach --in $< --out $@ $(RUN) $(DEM_SET) --set detach.cycles=$*
$(OUT)/method/fig3_detached_vs_cycles.csv: $(foreach c,$(FIG3_CYCLES),$(OUT)/method/detach_c$(c).h5) $(BIN)/analyse
	$(BIN)/analyse --out $@ --force --quiet --set analyse.what=detached_vs_cycles $(foreach f,$(filter %.h5,$^),--in $(f))
