# One experiment over several packing seeds (issue 9: near the onset one sample of 2,000 particles
# is noise). Every seed is a complete run of pipelines/suffusion.mk (its own pack.seed) followed by
# its triaxial tests (pipelines/triaxial.mk); the seeds are independent, so `make -j` runs them
# in parallel.
#
#   make -j2 -f pipelines/seeds.mk EXP=data/default [OUT=runs/default] [SEEDS="1 2 3"]
#
# Folders: the first seed of SEEDS runs in $(OUT) itself (with the method figures of paper Figs. 2-3),
# seed k of the others in $(OUT)/seed<k>, each with the layout of suffusion.mk (summary.csv, g<i>/...)
# and triaxial/ (strength.csv, curves.csv): the virgin sample NE (compress.h5) and the final state of
# every gradient of TRIAXIAL_GRADIENTS that the schedule reached. pipelines/report.sh reads them all.
# TRIAXIAL_GRADIENTS and SEEDS may be set in $(EXP)/experiment.mk. EXTRA_STATES are tested too, with
# the first seed (make paper: the loose sample LS, made from that seed's g1.00).
include $(dir $(lastword $(MAKEFILE_LIST)))common.mk
OUT ?= $(ROOT)/runs/$(notdir $(EXP))
-include $(EXP)/experiment.mk
SEEDS ?= 1 2 3
TRIAXIAL_GRADIENTS ?=
TRIAXIAL_THREADS ?= 1
EXTRA_STATES ?=
# Threads per tool call. The seeds run side by side, so one thread each: two 2-thread OpenMP runs on
# two cores spin against each other (session 3 saw two 10,000-particle compresses crawl that way).
THREADS ?= 1
# A stage with nothing beside it, or with only one-thread side work, lets the tool choose its threads
# (every core from 4,000 particles, one below, lib/tool.cpp): with one seed, its compression
# (everything else waits for it), its chain of extractions (the triaxial tests and the method
# figures run beside it on one thread each) and the last tested gradient's triaxial test (after
# the chain). The results do not depend on the thread count. (Two threads for a last test of 3,961
# particles took 42.6 s against 29.6 s on one, session 11. One seed of data/paper, session 17, two
# pairs of runs in alternating order: 580 and 588 s with the chain's own threads, 627 and 642 s
# with one, the same tables.)
ifeq ($(origin ALONE_THREADS),undefined)
ALONE_THREADS := $(if $(filter 1,$(words $(SEEDS))),,$(THREADS))
endif
seed_dir = $(if $(filter $(1),$(firstword $(SEEDS))),$(OUT),$(OUT)/seed$(1))
SUB = $(MAKE) --no-print-directory

.PHONY: seeds print-seeds $(foreach s,$(SEEDS),seed-$(s) seed-$(s)-compress seed-$(s)-ne seed-$(s)-method seed-$(s)-extraction)
seeds: $(foreach s,$(SEEDS),seed-$(s))

print-seeds:
	@$(foreach s,$(SEEDS),echo "seed $(s) -> $(call seed_dir,$(s))";)

# The sub-makes decide what is up to date; these rules only order them. The virgin sample's triaxial
# test (NE) needs nothing but compress.h5, so it runs beside the extraction (seed-<k>-ne), on a core
# that the one-thread chain of extractions leaves free when fewer seeds than cores are left; so do
# the method figures (paper Figs. 2-3, first seed) and the test of each gradient of
# TRIAXIAL_GRADIENTS that the schedule holds, as soon as the chain has reached that gradient's final
# state (seed-<k>-upto-<i>, one sub-make per such gradient, each after the one before). Only the
# last gradient's test follows the whole extraction.
seed_triaxial = +$(SUB) -f $(PIPE_DIR)triaxial.mk EXP=$(EXP) SUFFUSION_OUT=$(call seed_dir,$(1)) \
	  OUT=$(call seed_dir,$(1))/triaxial BIN=$(BIN) THREADS=$(TRIAXIAL_THREADS)
suffusion_sub = +$(SUB) -f $(PIPE_DIR)suffusion.mk EXP=$(EXP) OUT=$(call seed_dir,$(1)) BIN=$(BIN) SEED=$(1) \
	  THREADS=$(ALONE_THREADS)
# the gradients tested that the schedule holds, in the schedule's order (GRADIENTS of experiment.mk
# or of the command line; without it every test follows the extraction)
EARLY_GRADIENTS := $(filter $(TRIAXIAL_GRADIENTS),$(GRADIENTS))
# the target a tested gradient's chain follows: the previous tested gradient's, or the compression
upto_before = $(if $(filter x,$(call before,$(1),$(2))),compress,upto-$(call before,$(1),$(2)))
define seed_rule
seed-$(1)-compress:
	$(call suffusion_sub,$(1)) $(call seed_dir,$(1))/compress.h5
seed-$(1)-ne: seed-$(1)-compress
	$(call seed_triaxial,$(1)) STATES="$(call seed_dir,$(1))/compress.h5" runs
seed-$(1)-method: seed-$(1)-compress
	$(if $(filter $(1),$(firstword $(SEEDS))),$(call suffusion_sub,$(1)) THREADS=$(THREADS) method-figures)
$(foreach g,$(EARLY_GRADIENTS),$(eval $(call upto_rule,$(1),$(g))))
seed-$(1)-extraction: seed-$(1)-compress $(if $(EARLY_GRADIENTS),seed-$(1)-upto-$(lastword $(EARLY_GRADIENTS)))
	$(call suffusion_sub,$(1)) suffusion
seed-$(1): seed-$(1)-extraction seed-$(1)-ne seed-$(1)-method $(foreach g,$(EARLY_GRADIENTS),seed-$(1)-tri-$(g))
	$(call seed_triaxial,$(1)) \
	  STATES="$(call seed_dir,$(1))/compress.h5 $$$$(for g in $(TRIAXIAL_GRADIENTS); do \
	    f=$(call seed_dir,$(1))/g$$$$g/final.h5; [ -f $$$$f ] && echo $$$$f; done) \
	    $(if $(filter $(1),$(firstword $(SEEDS))),$(EXTRA_STATES))"
endef
# seed $(1), gradient $(2): the chain up to its final state (after the previous tested gradient's),
# then its triaxial test beside the rest of the chain
define upto_rule
.PHONY: seed-$(1)-upto-$(2) seed-$(1)-tri-$(2)
seed-$(1)-upto-$(2): seed-$(1)-$(call upto_before,$(2),$(EARLY_GRADIENTS))
	$(call suffusion_sub,$(1)) $(call seed_dir,$(1))/g$(2)/final.h5
seed-$(1)-tri-$(2): seed-$(1)-upto-$(2)
	$(call seed_triaxial,$(1)) STATES="$(call seed_dir,$(1))/g$(2)/final.h5" \
	  $(if $(filter $(2),$(lastword $(EARLY_GRADIENTS))),THREADS=$(ALONE_THREADS)) runs
endef
$(foreach s,$(SEEDS),$(eval $(call seed_rule,$(s))))
