# The loose reference sample LS of the paper (§6): the PSD of an eroded sample of group 1, packed
# afresh and compressed with temporary cohesion ("moist tamping"), not eroded.
#
#   make -f pipelines/loose.mk EXP=data/paper REF_STATE=runs/paper/g1.00/final.h5 [OUT=runs/paper]
#
# psd.csv holds the sample's real diameters, so the pack's diameter_scale is reset to 1.
# Gives $(OUT)/ls/psd.csv (the PSD of REF_STATE by mass), $(OUT)/ls/pack.h5, $(OUT)/ls/compress.h5.
EXP ?= $(abspath $(dir $(lastword $(MAKEFILE_LIST)))../data/paper)
include $(dir $(lastword $(MAKEFILE_LIST)))common.mk
OUT  ?= $(ROOT)/runs/$(notdir $(EXP))
CONFIG := $(EXP)/config.json
# Temporary cohesion (Pa; tensile strength cohesion * min(R)^2), friction and moments during
# compaction, and the solid fraction of the initial cloud (a sparser cloud forms looser aggregates).
# Measured at 2,000 particles (PSD of runs/default/g0.40): cohesion 1e6 / 1e7 / 1e8 Pa from a cloud
# at 0.3 gave n = 0.418 / 0.421 / 0.425; from 0.1, 1e7 and 1e8 Pa gave 0.439 and 0.440, from 0.05
# 1e7 Pa gave 0.437 (paper: 0.444).
LS_COHESION ?= 1e7
LS_FRICTION ?= 30
LS_MOMENTS ?= true
LS_SOLID_FRACTION ?= 0.1
-include $(EXP)/experiment.mk
REF_STATE ?= $(OUT)/g1.00/final.h5
RUN = --config $(CONFIG) --force $(if $(VERBOSE),,--quiet)

.PHONY: loose
loose: $(OUT)/ls/compress.h5

$(OUT)/ls/psd.csv: $(REF_STATE) $(BIN)/analyse
	@mkdir -p $(@D)
	$(BIN)/analyse --in $< --out $@ --force --quiet --set analyse.what=psd
$(OUT)/ls/pack.h5: $(OUT)/ls/psd.csv $(CONFIG) $(BIN)/pack
	$(BIN)/pack --out $@ $(RUN) --set pack.psd=$< --set pack.diameter_scale=1 --set pack.solid_fraction=$(LS_SOLID_FRACTION)
$(OUT)/ls/compress.h5: $(OUT)/ls/pack.h5 $(CONFIG) $(BIN)/compress
	$(BIN)/compress --in $< --out $@ $(RUN) \
	  --set compress.compaction_cohesion=$(LS_COHESION) --set compress.compaction_friction=$(LS_FRICTION) \
	  --set compress.compaction_moments=$(LS_MOMENTS)
