# Suffusion DEM-PFV pipeline: build, test, bench, experiments.
# `make` builds lib/ into build/libsuffusion.a and every tools/<t>.cpp into bin/<t>.
# `make deps` installs the Debian packages (run as root or with sudo); every build target relies on it.
SHELL := bash
.SHELLFLAGS := -eu -o pipefail -c
.DEFAULT_GOAL := all
# Build on every core by default (`make -j1` or `make JOBS=1` to override).
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
ifeq ($(filter -j%,$(MAKEFLAGS)),)
MAKEFLAGS += -j$(JOBS)
endif

CXX      ?= g++
# -march=x86-64-v3: AVX2 + FMA, on every x86-64 machine of this kind (about 20 % faster DEM steps,
# measured with build/bench/bench_dem); `make ARCH=` builds for any x86-64. No FMA contraction:
# fused and unfused code paths would round differently, and the 1- and 2-thread DEM paths must agree
# bit for bit. The DEM's contact law has a second kernel of eight lanes compiled for x86-64-v4
# (AVX-512) by a `#pragma GCC target` region of lib/dem_step.cpp, whatever ARCH is; it runs only
# where the CPU has AVX-512 (dem.kernel) and gives the same bits.
ARCH     ?= -march=x86-64-v3 -ffp-contract=off
OPT      ?= -O3 $(ARCH)
CXXFLAGS ?= $(OPT) -g -std=c++17 -Wall -Wextra -Wpedantic -Wno-unused-parameter -fopenmp -MMD -MP
CPPFLAGS += -Ilib -isystem /usr/include/eigen3 -isystem /usr/include/hdf5/serial -isystem /usr/include/suitesparse -isystem /usr/include/hypre -isystem /usr/lib/x86_64-linux-gnu/openmpi/include -isystem /usr/lib/x86_64-linux-gnu/openmpi/include/openmpi -DEIGEN_NO_DEBUG $(CGAL_CHECKS)
# CGAL's own assertions and pre/postconditions (CGAL_NDEBUG off) cost a quarter of the regular
# triangulation's insertion (9,392 points at 5,000 spheres: 35 -> 26 ms, build/bench/bench_flow) and
# change no result. They are off in the release build and on in `make test-sanitize`.
CGAL_CHECKS ?= -DCGAL_NDEBUG
# Start-up: every tool starts twice (lib/tool.cpp, the passive OpenMP wait), and loading 68 shared
# libraries cost about 25 ms each time. HDF5 is linked statically (Debian's libhdf5-dev ships
# libhdf5.a: the shared one pulls in curl, TLS, Kerberos and LDAP for drivers we never use), and
# the optional pressure solvers (CHOLMOD; hypre, which needs MPI) are a plugin loaded on first use
# (lib/solver_plugin.h), so every tool loads 11 libraries at start (40 for flow and detach before
# session 13).
HDF5_LIBS := /usr/lib/x86_64-linux-gnu/hdf5/serial/libhdf5.a -lsz -laec -lz -ldl
LDLIBS   += -Wl,--as-needed $(HDF5_LIBS) -lnettle -lgmp -lmpfr -fopenmp -lpthread
PLUGIN_LIBS := -lcholmod -lHYPRE -L/usr/lib/x86_64-linux-gnu/openmpi/lib -lmpi_cxx -lmpi

# Debian packages the project needs (build, tests, plots, inspection). Any gnuplot build will do:
# gnuplot-nox is installed only when neither gnuplot-qt nor gnuplot-x11 is (installing it would
# replace the user's).
DEB_PACKAGES := g++ make libeigen3-dev libcgal-dev libsuitesparse-dev libhdf5-dev hdf5-tools \
  nlohmann-json3-dev libgtest-dev libboost-dev libgmp-dev libmpfr-dev gnuplot-nox pkg-config \
  libopenblas0-pthread nettle-dev python3 paraview python3-paraview python3-h5py xvfb xauth \
  slurm-wlm munge libhypre-dev time

BUILD := build
LIB_SRC   := $(wildcard lib/*.cpp)
LIB_OBJ   := $(LIB_SRC:%.cpp=$(BUILD)/obj/%.o)
TOOL_SRC  := $(wildcard tools/*.cpp)
BINDIR    ?= bin
TOOLS     := $(TOOL_SRC:tools/%.cpp=$(BINDIR)/%)
# The solver plugin (lib/solver_plugin.h): lib/plugins/*.cpp, built beside the tools; the unit tests
# and benchmarks link its objects in directly.
PLUGIN_SRC := $(wildcard lib/plugins/*.cpp)
PLUGIN_OBJ := $(PLUGIN_SRC:%.cpp=$(BUILD)/obj/%.o)
PLUGIN    := $(BINDIR)/libsuffusion_solvers.so
TEST_SRC  := $(wildcard tests/unit/*.cpp)
TEST_OBJ  := $(TEST_SRC:%.cpp=$(BUILD)/obj/%.o)
BENCH_SRC := $(wildcard tests/bench/*.cpp)
BENCH_BIN := $(BENCH_SRC:tests/bench/%.cpp=$(BUILD)/bench/%)
LIBA := $(BUILD)/libsuffusion.a
DEPS_STAMP := $(BUILD)/.deps-ok

.PHONY: all deps test test-sanitize unit-test bench bench-scaling unstable clean default paper fidelity fidelity-quick
all: $(TOOLS) $(PLUGIN)

deps: $(DEPS_STAMP)
$(DEPS_STAMP): Makefile
	@installed() { dpkg-query -W -f='$${Status}\n' $$1 2>/dev/null | grep -q 'install ok installed'; }; \
	missing=$$(for p in $(DEB_PACKAGES); do \
	  case $$p in gnuplot-nox) installed gnuplot-nox || installed gnuplot-qt || installed gnuplot-x11 || echo $$p ;; \
	    *) installed $$p || echo $$p ;; esac; done); \
	if [ -n "$$missing" ]; then \
	  echo "deps: installing missing Debian packages:" $$missing; \
	  SUDO=; [ "$$(id -u)" = 0 ] || SUDO=sudo; \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq --no-install-recommends $$missing; \
	fi
	@mkdir -p $(BUILD) && touch $@

# Objects depend on the compiler flags too: changing OPT or ARCH rebuilds everything.
FLAGS_STAMP := $(BUILD)/.flags-$(shell echo '$(CXX) $(CPPFLAGS) $(CXXFLAGS)' | md5sum | cut -c1-12)
$(FLAGS_STAMP): | $(DEPS_STAMP)
	@rm -f $(BUILD)/.flags-*; mkdir -p $(BUILD); touch $@
# Programs depend on the link line too: changing LDLIBS relinks them (and recompiles nothing).
LINK_STAMP := $(BUILD)/.link-$(shell echo '$(CXX) $(CXXFLAGS) $(LDLIBS) $(PLUGIN_LIBS)' | md5sum | cut -c1-12)
$(LINK_STAMP): | $(DEPS_STAMP)
	@rm -f $(BUILD)/.link-*; mkdir -p $(BUILD); touch $@

$(BUILD)/obj/%.o: %.cpp $(FLAGS_STAMP) | $(DEPS_STAMP)
	@mkdir -p $(@D)
	$(CXX) $(CPPFLAGS) $(CXXFLAGS) -c $< -o $@

$(LIBA): $(LIB_OBJ)
	@rm -f $@
	ar rcs $@ $^

# a tool is built with the plugin beside it (order-only: the plugin is not linked in)
$(BINDIR)/%: $(BUILD)/obj/tools/%.o $(LIBA) $(LINK_STAMP) | $(PLUGIN)
	@mkdir -p $(@D)
	$(CXX) $(CXXFLAGS) $< $(LIBA) $(LDLIBS) -o $@

$(PLUGIN_OBJ): CXXFLAGS += -fPIC
$(PLUGIN): $(PLUGIN_OBJ) $(LINK_STAMP)
	@mkdir -p $(@D)
	$(CXX) $(CXXFLAGS) -shared $(PLUGIN_OBJ) -Wl,--as-needed $(PLUGIN_LIBS) -o $@

$(BUILD)/unit_tests: $(TEST_OBJ) $(PLUGIN_OBJ) $(LIBA) $(LINK_STAMP)
	$(CXX) $(CXXFLAGS) $(TEST_OBJ) $(PLUGIN_OBJ) $(LIBA) $(LDLIBS) $(PLUGIN_LIBS) -lgtest -lgtest_main -o $@

$(BUILD)/bench/%: $(BUILD)/obj/tests/bench/%.o $(PLUGIN_OBJ) $(LIBA) $(LINK_STAMP)
	@mkdir -p $(@D)
	$(CXX) $(CXXFLAGS) $< $(PLUGIN_OBJ) $(LIBA) $(LDLIBS) $(PLUGIN_LIBS) -o $@


# One test file alone, for quick iteration: make build/test_contact_law
$(BUILD)/test_%: $(BUILD)/obj/tests/unit/test_%.o $(PLUGIN_OBJ) $(LIBA) $(LINK_STAMP)
	$(CXX) $(CXXFLAGS) $< $(PLUGIN_OBJ) $(LIBA) $(LDLIBS) $(PLUGIN_LIBS) -lgtest -lgtest_main -o $@

unit-test: $(BUILD)/unit_tests
	$(BUILD)/unit_tests

# `make test`: unit tests, then the pipeline tests (tests/pipeline/test_*.sh run the real tools on
# tiny samples), then one closing line "test: N passed, M failed".
test: $(BUILD)/unit_tests $(TOOLS)
	bash tests/run_all.sh


# `make test-sanitize`: the unit tests and one tiny pipeline built with AddressSanitizer and
# UndefinedBehaviorSanitizer (build/sanitize, -O1), any report fatal. A few minutes on 2 cores.
SAN_DIR := $(BUILD)/sanitize
SAN_OPT := -O1 -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
test-sanitize: | $(DEPS_STAMP)
	$(MAKE) --no-print-directory BUILD=$(SAN_DIR) BINDIR=$(SAN_DIR)/bin OPT="$(SAN_OPT)" CGAL_CHECKS= $(SAN_DIR)/unit_tests all
	ln -sfn ../../data $(SAN_DIR)/data
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 UBSAN_OPTIONS=print_stacktrace=1 $(SAN_DIR)/unit_tests --gtest_brief=1
	ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 SUFF_BIN=$(CURDIR)/$(SAN_DIR)/bin \
	  bash tests/pipeline/test_suffusion_tiny.sh
	@echo "test-sanitize: the unit tests and the tiny pipeline are clean under ASan and UBSan"

bench: $(TOOLS) $(BENCH_BIN)
	bash tests/bench/run_bench.sh

# Wall time and peak memory of every stage against N (SCALING_N="2000 10000 50000 100000"), with
# the log-log slopes and plots (tests/bench/run_scaling.sh).
bench-scaling: $(TOOLS)
	bash tests/bench/run_scaling.sh

# The scale proof of issue 11 (data/unstable/README.md): the internally unstable, gap-graded PSD
# (d_max/d_min = 8) through pack, compress, flow, one extraction and a short triaxial test at
# UNSTABLE_N particles, each stage's wall time and peak memory recorded in tests/bench/results
# (<date>_<commit>_unstable*). About 25 minutes on 2 cores at the default N.
UNSTABLE_N ?= 30000 300000
unstable: $(TOOLS)
	SCALING_CONFIG=data/unstable/config.json SCALING_TAG=unstable SCALING_N="$(UNSTABLE_N)" \
	  bash tests/bench/run_scaling.sh

# The README's main command: the default experiment (small, minutes on 2 cores) with its figures.
EXP ?= data/default
RUNDIR = runs/$(notdir $(EXP))
default: $(TOOLS)
	$(MAKE) -j2 -f pipelines/seeds.mk EXP=$(EXP) OUT=$(RUNDIR)
	$(MAKE) --no-print-directory -f pipelines/report.mk EXP=$(EXP) RUN=$(RUNDIR)
	@echo "default experiment done: read $(RUNDIR)/report.md (tables and plots)"

# The paper's experiment at its scale (data/paper: 10,000 particles, schedule to i = 5), the loose
# reference LS, triaxial tests on the virgin, eroded (both groups) and LS samples, and the report.
# Its seeds (SEEDS) and triaxial gradients (TRIAXIAL_GRADIENTS) are set in data/paper/experiment.mk;
# the second seeds.mk call only adds LS to the first seed's triaxial tests (the rest is up to date).
paper: $(TOOLS)
	$(MAKE) -j2 -f pipelines/seeds.mk EXP=data/paper OUT=runs/paper
	$(MAKE) -f pipelines/loose.mk EXP=data/paper OUT=runs/paper REF_STATE=runs/paper/g1.00/final.h5
	$(MAKE) -j2 -f pipelines/seeds.mk EXP=data/paper OUT=runs/paper EXTRA_STATES=runs/paper/ls/compress.h5
	$(MAKE) --no-print-directory -f pipelines/report.mk EXP=data/paper RUN=runs/paper
	@echo "paper experiment done: read runs/paper/report.md"

# The fidelity charts (pipelines/fidelity.mk): each numerical knob's cost against its error, the
# failed settings, and runs/fidelity/report.md with the default chosen for each. fidelity-quick runs
# the same sweeps on a small sample (a couple of minutes; its pipeline test checks the CSVs).
fidelity: $(TOOLS)
	$(MAKE) -j2 -f pipelines/fidelity.mk OUT=$(CURDIR)/runs/fidelity
	@echo "fidelity done: read runs/fidelity/report.md"
fidelity-quick: $(TOOLS)
	$(MAKE) -j2 -f pipelines/fidelity.mk QUICK=1 OUT=$(CURDIR)/runs/fidelity-quick
	@echo "fidelity-quick done: read runs/fidelity-quick/report.md"

clean:
	rm -rf $(BUILD)/obj $(BUILD)/unit_tests $(BUILD)/bench $(BUILD)/libsuffusion.a $(SAN_DIR) bin

-include $(LIB_OBJ:.o=.d) $(PLUGIN_OBJ:.o=.d) $(TEST_OBJ:.o=.d) $(TOOL_SRC:tools/%.cpp=$(BUILD)/obj/tools/%.d) $(BENCH_SRC:tests/bench/%.cpp=$(BUILD)/obj/tests/bench/%.d)
