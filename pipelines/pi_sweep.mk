# The scale sweep (issue 9 item 1): the onset of active erosion against Pi = gamma_w d50 / p0. One
# suffusion run per (scale factor F, seed): the experiment EXP with every diameter times F
# (pack.diameter_scale) and the servo's strain-rate cap divided by F (the time step grows with F, so
# the strain per step stays the same); p0, E and the law unchanged, so Pi is F times the table's.
#
#   make -j2 -f pipelines/pi_sweep.mk [EXP=data/default] [OUT=runs/pi_sweep] \
#        [FACTORS="30:0.3333 100:0.1 300:0.03333"] [SEEDS="1 2 3"] [GRADIENTS="0.20 0.40 ..."]
#
# FACTORS lists F:rate pairs (rate = the servo.max_strain_rate to use, 10/F for the default cap).
# Folders: $(OUT)/f<F>_s<seed>/ with the layout of suffusion.mk (summary.csv). Then
#   make -f pipelines/pi_sweep.mk table [OUT=...] [FACTORS=...] [SEEDS=...]
# tabulates them (analyse.what=sweep, lib/analyse_sweep.cpp; not a prerequisite of sweep).
include $(dir $(lastword $(MAKEFILE_LIST)))common.mk
OUT ?= $(ROOT)/runs/pi_sweep
FACTORS ?= 30:0.3333 100:0.1 300:0.03333
SEEDS ?= 1 2 3
GRADIENTS ?= 0.20 0.40 0.60 0.80 1.00 1.20 1.40 1.60 2.00 3.00 5.00
MAX_REPETITIONS ?= 4
f_of = $(word 1,$(subst :, ,$(1)))
rate_of = $(word 2,$(subst :, ,$(1)))
CASES := $(foreach f,$(FACTORS),$(foreach s,$(SEEDS),$(call f_of,$(f))_$(s)))
rate_for = $(call rate_of,$(filter $(1):%,$(FACTORS)))
SUB = $(MAKE) --no-print-directory

.PHONY: sweep print-cases $(foreach c,$(CASES),case-$(c))
sweep: $(foreach c,$(CASES),case-$(c))
print-cases:
	@$(foreach c,$(CASES),echo "$(OUT)/f$(subst _,_s,$(c))";)

define case_rule
case-$(1)_$(2):
	+$(SUB) -f $(PIPE_DIR)suffusion.mk EXP=$(EXP) OUT=$(OUT)/f$(1)_s$(2) BIN=$(BIN) SEED=$(2) THREADS=1 \
	  GRADIENTS="$(GRADIENTS)" MAX_REPETITIONS=$(MAX_REPETITIONS) \
	  PACK_SET="--set pack.diameter_scale=$(1)" DEM_SET="--set servo.max_strain_rate=$(call rate_for,$(1))" suffusion
endef
$(foreach f,$(FACTORS),$(foreach s,$(SEEDS),$(eval $(call case_rule,$(call f_of,$(f)),$(s)))))

# The sweep's table, chart and Pi groups: $(OUT)/pi_sweep.csv (one row per case), pi_sweep_by_Pi.csv
# (mean, sd, n per Pi) and pi_sweep.png (onsets against Pi, log x), made by analyse.what=sweep from
# the cases' compress.h5. Cases without summary.csv yet (running, failed or not run) are named on
# stderr and left out; no finished case at all is an error. Always rewritten (--force).
CASE_DIRS = $(foreach c,$(CASES),$(OUT)/f$(subst _,_s,$(c)))
.PHONY: table
table:
	@ins=(); missing=; \
	for d in $(CASE_DIRS); do \
	  if [ -s "$$d/summary.csv" ] && [ -s "$$d/compress.h5" ]; then ins+=(--in "$$d/compress.h5"); else missing="$$missing $$d"; fi; \
	done; \
	[ -z "$$missing" ] || echo "table: not finished, left out:$$missing" >&2; \
	[ $${#ins[@]} -gt 0 ] || { echo "table: no finished case under $(OUT)" >&2; exit 1; }; \
	echo "$(BIN)/analyse $${ins[*]} --out $(OUT)/pi_sweep.csv --force --quiet --set analyse.what=sweep"; \
	"$(BIN)/analyse" "$${ins[@]}" --out "$(OUT)/pi_sweep.csv" --force --quiet --set analyse.what=sweep
	@echo "table: $(OUT)/pi_sweep.csv $(OUT)/pi_sweep_by_Pi.csv $(OUT)/pi_sweep.png"
