#!/usr/bin/env bash
# `make bench`: the benchmark figures, on dense 100 kPa packings made by the tools themselves
# (bin/pack + bin/compress, cached under build/bench/data/), printed and recorded with the machine
# and the commit in tests/bench/results/.
#   BENCH_DEM_N   particle counts for the DEM benchmark   (default "5000 20000")
#   BENCH_FLOW_N  particle counts for the flow benchmark  (default "5000 50000")
#   BENCH_JOB_RUNS  runs of the whole flow job at 5,000 (default 10)
set -euo pipefail
cd "$(dirname "$0")/../.."
DEM_N=${BENCH_DEM_N:-5000 20000}
FLOW_N=${BENCH_FLOW_N:-5000 50000}
DATA=build/bench/data
mkdir -p "$DATA" tests/bench/results
packing() {  # dense packing of $1 particles at 100 kPa (friction 0 during compression)
  local n=$1 f=$DATA/dense_$1.h5
  if [ ! -s "$f" ]; then
    echo "preparing a dense 100 kPa packing of $n particles with bin/pack + bin/compress (cached in $f)" >&2
    bin/pack --out "$DATA/loose_$n.h5" --set pack.count="$n" --set pack.seed=1 --force --quiet
    bin/compress --in "$DATA/loose_$n.h5" --out "$f" --set compress.compaction_friction=0 --force --quiet
  fi
  echo "$f"
}
# A whole bin/flow job (start, read, solve, write, fsync, rename) at 5,000 spheres, in the
# pipelines' environment (pipelines/common.mk: each tool starts once), BENCH_JOB_RUNS times after one
# warm-up run: the fastest, the median and the slowest wall time (bash's clock, microseconds).
flow_job() {
  local f runs=${BENCH_JOB_RUNS:-10} out=$DATA/flow_job_out.h5 t0 t1 k
  f=$(packing 5000)
  local -a ms=()
  for ((k = -1; k < runs; ++k)); do  # k = -1: the warm-up, not timed
    t0=${EPOCHREALTIME/./}
    env OPENBLAS_NUM_THREADS=1 OMP_WAIT_POLICY=passive \
      GLIBC_TUNABLES=glibc.malloc.hugetlb=1:glibc.malloc.top_pad=33554432:glibc.malloc.trim_threshold=1073741824 \
      bin/flow --in "$f" --out "$out" --set flow.gradient=1 --force --quiet
    t1=${EPOCHREALTIME/./}
    if ((k >= 0)); then ms+=($((t1 - t0))); fi
  done
  rm -f "$out"
  mapfile -t ms < <(printf '%s\n' "${ms[@]}" | sort -n)
  local lo=${ms[0]} mid=${ms[$((runs / 2))]} hi=${ms[$((runs - 1))]}
  printf '  bin/flow --in %s --set flow.gradient=1 (the tool'"'"'s own threads), %d runs: fastest %d.%01d ms, median %d.%01d ms, slowest %d.%01d ms\n' \
    "$f" "$runs" $((lo / 1000)) $((lo % 1000 / 100)) $((mid / 1000)) $((mid % 1000 / 100)) $((hi / 1000)) $((hi % 1000 / 100))
}
commit=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
dirty=$(git status --porcelain 2>/dev/null | grep -q . && echo "+changes" || true)
out=tests/bench/results/$(date -u +%Y%m%dT%H%M%SZ)_$commit.txt
{
  echo "# suffusion benchmark, commit $commit$dirty, $(date -u +%Y-%m-%dT%H:%M:%SZ)"
  echo "# machine: $(uname -srm), $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), load $(cut -d' ' -f1-3 /proc/loadavg)"
  echo
  echo "## DEM (build/bench/bench_dem)"
  for n in $DEM_N; do build/bench/bench_dem --state "$(packing "$n")"; done
  echo
  echo "## Flow (build/bench/bench_flow, one core)"
  for n in $FLOW_N; do OMP_NUM_THREADS=1 build/bench/bench_flow --state "$(packing "$n")"; done
  echo
  echo "## A whole flow job at 5,000 spheres (bin/flow as a process, the pipelines' environment)"
  flow_job
  echo
  echo "## Pressure solver: ours against hypre BoomerAMG (build/bench/bench_hypre, one core)"
  for n in $FLOW_N; do OMP_NUM_THREADS=1 build/bench/bench_hypre --state "$(packing "$n")"; done
} 2>&1 | tee "$out"
echo "recorded in $out"
