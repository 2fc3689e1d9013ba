# Shared head of every pipeline .mk: strict bash recipes, no half-written targets, intermediate
# states kept; where the project and its tools are. Include it first (EXP may be set before).
SHELL := bash
.SHELLFLAGS := -eu -o pipefail -c
.DELETE_ON_ERROR:
# No `.SECONDARY:` without prerequisites here: it makes every target intermediate, and make then
# never builds a missing target whose dependants are up to date (a case added to a calibration grid
# or an ablation was silently skipped). suffusion.mk keeps the states of its pattern chains itself.
.SUFFIXES:

# $(call upto,W,LIST): the words of LIST up to W, W included (W must be in LIST);
# $(call before,W,LIST): the word of LIST before W, or x when W is the first.
upto = $(if $(filter $(1),$(firstword $(2))),$(1),$(firstword $(2)) $(call upto,$(1),$(wordlist 2,999,$(2))))
before = $(word $(words $(call upto,$(1),$(2))),x $(2))

PIPE_DIR := $(dir $(lastword $(MAKEFILE_LIST)))
ROOT := $(abspath $(PIPE_DIR)/..)
BIN  ?= $(ROOT)/bin
EXP  ?= $(ROOT)/data/default
# LAUNCH: a prefix of every simulation tool call (pack, compress, flow, detach, transport, relax,
# triaxial) in suffusion.mk and triaxial.mk, e.g. LAUNCH="srun -n1 -c1" inside a Slurm allocation,
# so that each tool runs as a job step; analyse, make and its shell stay where make runs.
LAUNCH ?=
# OpenBLAS (pulled in through CHOLMOD) starts one server thread per core when a tool starts, and
# they spin for about 0.1 s of CPU before sleeping, on the core another tool of `make -j2` is using:
# one BLAS thread per tool (only flow.solver = cholmod calls BLAS). A whole bin/flow job at 5,000
# spheres: 0.46 s wall and 0.13 s of system CPU without it, 0.40 s and 0.04 s with it.
export OPENBLAS_NUM_THREADS ?= 1
# The tools set OMP_WAIT_POLICY=passive and their malloc tunables (transparent huge pages, a 32 MiB
# heap padding, no trimming) themselves by starting a second time (lib/tool.cpp); set here, each
# tool call of a pipeline starts once. The results are the same either way.
export OMP_WAIT_POLICY ?= passive
export GLIBC_TUNABLES ?= glibc.malloc.hugetlb=1:glibc.malloc.top_pad=33554432:glibc.malloc.trim_threshold=1073741824
