# A tiny end-to-end suffusion pipeline (two gradients) and its invariants; then an interrupted and
# resumed run must redo only what was unfinished.
source "$(dirname "$0")/lib.sh"
N=300
cat > "$WORK/config.json" <<JSON
{ "pack": {"count": $N, "seed": 5, "psd": "data/psd_default.csv"},
  "dem": {"rolling_friction": 0.025},
  "compress": {"compaction_friction": 18} }
JSON
cat > "$WORK/experiment.mk" <<MK
GRADIENTS := 0.50 1.50
MAX_REPETITIONS := 3
MK
M="make --no-print-directory -f pipelines/suffusion.mk EXP=$WORK OUT=$WORK/out"
$M suffusion
S=$WORK/out/summary.csv
[ -s "$S" ] || fail "no summary table"
rows=$(($(wc -l < "$S") - 1))
[ "$rows" -ge 2 ] || fail "summary has $rows rows, expected at least one per gradient"
head -1 "$S" | grep -q "Mea_cum_over_M0" || fail "summary header lacks Mea_cum_over_M0"

final=$WORK/out/g1.50/final.h5
np=$(value "$final" particles)
ne=$(value "$final" eroded_total)
[ $((np + ne)) = $N ] || fail "particles ($np) + eroded ($ne) != $N"
[ "$ne" -gt 0 ] || fail "nothing eroded at all (rattlers of the fines should be)"
# Cumulative eroded mass equals the sum of the per-extraction masses, active <= all, and
# Md_cum_over_M0 is the mass of the distinct ids flagged in the detach states (columns by name,
# states through h5dump: tests/pipeline/report_check.py, independent of the project's code).
python3 tests/pipeline/report_check.py summary "$WORK/out" || fail "summary table does not add up"
# every gradient ends with an extraction that eroded nothing or at the repetition bound
for g in 0.50 1.50; do
  last=$(ls "$WORK/out/g$g"/x*_transport.h5 | sort | tail -1)
  n=$(value "$last" eroded_count_step)
  reps=$(ls "$WORK/out/g$g"/x*_relax.h5 | wc -l)
  [ "$n" = 0 ] || [ "$reps" = 3 ] || fail "gradient $g stopped after $reps repetitions with $n eroded"
done
# The eroded particles are finer than the controlling constriction size of their extraction.
e1=$WORK/out/g0.50/x01_transport.h5
dc=$(value "$e1" dc_controlling)
python3 - "$e1" "$dc" <<'PY' || fail "an eroded particle is not finer than Dc"
import sys
sys.path.insert(0, "tests/pipeline")
from report_check import h5
bad = [d for d in h5(sys.argv[1], "/erosion/diameter") if d >= float(sys.argv[2])]
assert not bad, "eroded diameters %s >= Dc %s" % (bad[:3], sys.argv[2])
PY
# make -n after a complete run has nothing to do but the dry-run notes.
if $M -n suffusion | grep -E "bin/(flow|detach|transport|relax|pack|compress) " ; then fail "make -n would rerun finished stages"; fi

# Resume: remove the last extraction's relax state and everything after it, record the times of the
# others, rerun: only the removed files are made again.
stamp() { find "$WORK/out" -name '*.h5' ! -name final.h5 -newer "$WORK/config.json" -printf '%p %T@\n' | sort; }
rm -f "$WORK/out/g1.50/final.h5" "$S"
lastrelax=$(ls "$WORK/out/g1.50"/x*_relax.h5 | sort | tail -1)
rm -f "$lastrelax"
before=$(stamp)
log=$($M suffusion 2>&1)
echo "$log" | grep -q "bin/relax" || fail "the removed relax state was not remade"
if echo "$log" | grep -E "bin/(pack|compress|flow|detach|transport) "; then fail "resume redid finished stages"; fi
after=$(stamp)
changed=$(diff <(echo "$before") <(echo "$after") | grep '^>' || true)
[ "$(echo "$changed" | grep -c h5)" = 1 ] || fail "expected only $lastrelax to change, got: $changed"
[ -s "$S" ] || fail "summary not remade"
# Every state of every repetition is kept (none deleted as an intermediate of make's pattern chains),
# and the schedule's position travels in the states: each transport output records the step and
# repetition its flow was given.
for r in "$WORK"/out/g*/x*_relax.h5; do
  p=${r%_relax.h5}
  for s in flow detach transport; do [ -s "${p}_$s.h5" ] || fail "${p}_$s.h5 was not kept"; done
  rep=$(basename "$p" | sed 's/^x0*//')
  [ "$(value "${p}_transport.h5" extraction_repetition)" = "$rep" ] || fail "${p}_transport.h5: repetition is not $rep"
  # the gradient and the schedule step are values carried by the states (later repetitions read
  # them from the previous relaxed state): they must be the schedule's, 0.50 step 1 and 1.50 step 2
  g=$(basename "$(dirname "$p")"); g=${g#g}
  case $g in 0.50) k=1 ;; 1.50) k=2 ;; *) fail "unexpected folder $g" ;; esac
  [ "$(printf %.2f "$(value "${p}_transport.h5" gradient)")" = "$g" ] || fail "${p}_transport.h5: gradient is not $g"
  [ "$(value "${p}_transport.h5" extraction_step)" = "$k" ] || fail "${p}_transport.h5: schedule step is not $k"
done
# Nothing half-written is left behind.
if find "$WORK/out" -name '*.tmp*' | grep -q .; then fail "temporary files left"; fi
# The report: every figure's section, numbers taken from this run's files.
make --no-print-directory -f pipelines/report.mk EXP="$WORK" RUN="$WORK/out" > /dev/null   # report.md and view.xmf
Rp=$WORK/out/report.md
[ -s "$WORK/out/view.xmf" ] && grep -q "compress.h5:/particles/soil/position/value" "$WORK/out/view.xmf" || fail "no ParaView view of the run"
for h in "Figure 5" "Figure 6" "Figure 7" "Figure 8" "Figures 9 and 10" "Figure 14" "Where we differ"; do
  grep -q "^## $h" "$Rp" || fail "report has no section '$h'"
done
# its numbers against the states and summary.csv (by column name, h5dump on dataset paths)
python3 tests/pipeline/report_check.py report "$WORK/out" || fail "report's numbers are not the run's"
python3 tests/pipeline/report_check.py seeds "$WORK/out" 1 || fail "seeds.csv / seed_stats.csv of one seed"
grep -q "^## Targets" "$Rp" || fail "report has no Targets section"
for f in report/psd_eroded.png report/csd.png report/slabs_porosity.png report/detach_margin.png report/micro_force_pdf.png; do
  [ -s "$WORK/out/$f" ] || fail "report plot $f missing"
done
if grep -Eq "nan|inf %|: $" "$Rp"; then fail "report has an undefined value: $(grep -En 'nan|inf %' "$Rp" | head -3)"; fi
# The report is a make target (pipelines/report.mk): up to date now, remade when a result it reads is
# newer, and a report killed mid-way (SIGKILL, no clean-up) is redone whole by the next make, with
# its plots and without stray temporary files.
R="make --no-print-directory -f pipelines/report.mk EXP=$WORK RUN=$WORK/out"
$R | grep -q "Nothing to be done" || fail "report.mk remade a report that was up to date"
plots=$(cd "$WORK/out/report" && ls *.png | sort)
touch "$WORK/out/summary.csv"
rm -f "$WORK/out/report"/*.png
setsid $R > /dev/null 2>&1 &
sid=$!
sleep 0.5
kill -KILL -- -"$sid" 2>/dev/null || true   # make, report.sh and analyse together
wait "$sid" 2>/dev/null || true
$R > /dev/null || fail "report.mk failed after a killed report"
[ "$Rp" -nt "$WORK/out/summary.csv" ] || fail "report.md was not remade after its input changed"
now=$(cd "$WORK/out/report" && ls *.png | sort)
[ "$now" = "$plots" ] || fail "the plots of the killed report were not all remade: $(diff <(echo "$plots") <(echo "$now"))"
left=$(find "$WORK/out" -name "*.tmp*"); [ -z "$left" ] || fail "temporary files left by the killed report: $left"

# STOP_FRACTION: an extraction that erodes at most that fraction of M0 ends its gradient. With the
# whole of M0 every gradient stops at its first extraction; the fraction analyse reports is the
# step's eroded mass over the initial fines mass, read here from the file itself.
$M OUT=$WORK/stop STOP_FRACTION=1 suffusion > "$WORK/stop.log" 2>&1 || { tail -20 "$WORK/stop.log"; fail "STOP_FRACTION=1 run failed"; }
for g in 0.50 1.50; do
  reps=$(ls "$WORK/stop/g$g"/x*_relax.h5 | wc -l)
  [ "$reps" = 1 ] || fail "STOP_FRACTION=1: gradient $g ran $reps extractions"
done
t=$WORK/stop/g0.50/x01_transport.h5
f=$(value "$t" eroded_mass_step_over_M0)
python3 - "$t" "$f" <<'PY' || fail "eroded_mass_step_over_M0 is not the step's eroded mass over M0"
import sys
sys.path.insert(0, "tests/pipeline")
from report_check import h5
m = h5(sys.argv[1], "/observables/eroded_mass_step/value")[-1]
m0 = h5(sys.argv[1], "/observables/fines_mass_initial/value")[-1]
assert m > 0 and abs(float(sys.argv[2]) - m / m0) <= 1e-12 * m / m0, (sys.argv[2], m, m0)
PY
grep -q "at most STOP_FRACTION = 1)" "$WORK/stop.log" || fail "the stop was not reported"
echo "tiny pipeline: $rows extractions, $ne eroded, invariants hold, report complete; STOP_FRACTION stops"
