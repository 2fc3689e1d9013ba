#!/usr/bin/env bash
# Runs every test (GoogleTest unit tests, then pipeline tests on the real tools) and prints one
# closing line "test: N passed, M failed". Exit status non-zero when anything failed.
set -uo pipefail
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build}
mkdir -p "$BUILD"
unit_log=$BUILD/unit_tests.log
"$BUILD/unit_tests" --gtest_color=no 2>&1 | tee "$unit_log" | grep -E '^\[ *(FAILED|PASSED|  OK) *\]|^\[==========\]' || true
unit_rc=${PIPESTATUS[0]}
up=$(sed -n 's/^\[  PASSED  \] \([0-9]*\) test.*/\1/p' "$unit_log" | tail -1)
uf=$(sed -n 's/^\[  FAILED  \] \([0-9]*\) test.*/\1/p' "$unit_log" | tail -1)
up=${up:-0}; uf=${uf:-0}
if [ "$unit_rc" != 0 ] && [ "$uf" = 0 ]; then uf=1; echo "unit tests exited with status $unit_rc"; fi

pp=0; pf=0
for t in tests/pipeline/test_*.sh; do
  [ -e "$t" ] || continue
  log=$BUILD/$(basename "$t" .sh).log
  start=$(date +%s)
  if bash "$t" > "$log" 2>&1; then
    echo "PASS $t ($(( $(date +%s) - start )) s)"; pp=$((pp+1))
  else
    echo "FAIL $t (log: $log)"; tail -30 "$log"; pf=$((pf+1))
  fi
done
echo "unit: $up passed, $uf failed"
echo "pipeline: $pp passed, $pf failed"
echo "test: $((up+pp)) passed, $((uf+pf)) failed"
[ $((uf+pf)) = 0 ]
