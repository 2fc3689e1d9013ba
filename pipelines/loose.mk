# The loose reference sample LS of the paper (§6): the PSD of an eroded sample of group 1, packed
# afresh and compressed with temporary cohesion ("moist tamping"), not eroded.
#
#   make -f pipelines/loose.mk EXP=data/paper REF_STATE=runs/paper/g1.00/final.h5 [OUT=runs/paper]
#
# Gives $(OUT)/ls/psd.csv (the PSD of REF_STATE by mass), $(OUT)/ls/pack.h5, $(OUT)/ls/compress.h5.
EXP ?= $(abspath $(dir $(lastword $(MAKEFILE_LIST)))../data/paper)
include $(dir $(lastword $(MAKEFILE_LIST)))common.mk
OUT  ?= $(ROOT)/runs/$(notdir $(EXP))
CONFIG := $(EXP)/config.json
# Temporary cohesion (Pa; tensile strength cohesion * min(R)^2) and friction during compaction.
LS_COHESION ?= 1e7
LS_FRICTION ?= 30
-include $(EXP)/experiment.mk
REF_STATE ?= $(OUT)/g1.00/final.h5
RUN = --config $(CONFIG) --force $(if $(VERBOSE),,--quiet)

.PHONY: loose
loose: $(OUT)/ls/compress.h5

$(OUT)/ls/psd.csv: $(REF_STATE) $(BIN)/analyse
	@mkdir -p $(@D)
	$(BIN)/analyse --in $< --out $@ --force --quiet --set analyse.what=psd
$(OUT)/ls/pack.h5: $(OUT)/ls/psd.csv $(CONFIG) $(BIN)/pack
	$(BIN)/pack --out $@ $(RUN) --set pack.psd=$<
$(OUT)/ls/compress.h5: $(OUT)/ls/pack.h5 $(CONFIG) $(BIN)/compress
	$(BIN)/compress --in $< --out $@ $(RUN) \
	  --set compress.compaction_cohesion=$(LS_COHESION) --set compress.compaction_friction=$(LS_FRICTION)
