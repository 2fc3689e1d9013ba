# The report over two seeds: run A in OUT, a second seed of the same experiment (another pack.seed)
# in OUT/seed2, each with triaxial tests on NE and its last state; seeds.csv and seed_stats.csv are
# recomputed from the states and tables (tests/pipeline/report_check.py, columns by name), and the
# Targets table has every row with a verdict, "not run" for the missing loose sample.
source "$(dirname "$0")/lib.sh"
for k in 5 7; do
  mkdir -p "$WORK/exp$k"
  cat > "$WORK/exp$k/config.json" <<JSON
{ "pack": {"count": 250, "seed": $k, "psd": "data/psd_default.csv"},
  "dem": {"rolling_friction": 0.025},
  "compress": {"compaction_friction": 18},
  "detach": {"cycles": 300},
  "triaxial": {"max_axial_strain": 0.06, "samples": 12} }
JSON
  printf 'GRADIENTS := 0.50 1.50\nMAX_REPETITIONS := 2\n' > "$WORK/exp$k/experiment.mk"
done
O=$WORK/out
run_seed() {  # EXP OUT
  make --no-print-directory -f pipelines/suffusion.mk EXP="$1" OUT="$2" THREADS=1 suffusion > "$WORK/log" 2>&1 \
    || { cat "$WORK/log"; fail "suffusion.mk for $2"; }
  make --no-print-directory -f pipelines/triaxial.mk EXP="$1" SUFFUSION_OUT="$2" THREADS=1 \
    STATES="$2/compress.h5 $2/g0.50/final.h5 $2/g1.50/final.h5" > "$WORK/log" 2>&1 || { cat "$WORK/log"; fail "triaxial.mk for $2"; }
}
run_seed "$WORK/exp5" "$O"
run_seed "$WORK/exp7" "$O/seed2"
bash pipelines/report.sh "$WORK/exp5" "$O" > /dev/null
python3 tests/pipeline/report_check.py seeds "$O" 2 || fail "seeds.csv / seed_stats.csv"
python3 tests/pipeline/report_check.py report "$O" || fail "report's numbers"
python3 - "$O" <<'PY' || fail "seeds.csv / targets.csv content"
import csv, sys
run = sys.argv[1]
seeds = list(csv.DictReader(open(run + "/seeds.csv")))
assert [r["seed_folder"] for r in seeds] == [".", "seed2"], seeds
assert [r["pack_seed"] for r in seeds] == ["5", "7"], [r["pack_seed"] for r in seeds]
for r in seeds:  # both seeds have NE, group 1 (i = 0.5) and group 2 (i = 1.5)
    assert r["group1_gradient"] == "0.5" and r["group2_gradient"] == "1.5", r
    assert r["NE_peak_friction_angle_deg"] and r["group2_peak_friction_angle_deg"], r
stats = {r["quantity"]: r for r in csv.DictReader(open(run + "/seed_stats.csv"))}
assert stats["NE_peak_friction_angle_deg"]["n"] == "2" and stats["NE_peak_friction_angle_deg"]["sd"], stats
targets = list(csv.DictReader(open(run + "/targets.csv")))
assert len(targets) == 15, len(targets)
assert all(t["verdict"] in ("pass", "unsure", "fail", "not run") for t in targets), targets
ls = [t for t in targets if t["quantity"].startswith("LS")][0]
assert ls["verdict"] == "not run", ls
ne = [t for t in targets if t["quantity"] == "NE peak friction angle"][0]
assert ne["verdict"] in ("pass", "fail") and "(2 seeds)" in ne["ours"], ne
text = open(run + "/report.md").read()
assert "| NE peak friction angle | 37.5° | ± 1° | %s | %s |" % (ne["ours"], ne["verdict"]) in text
# The diagnosis of the failing rows: run A's samples NE, i = 0.5, i = 1.5 (no LS here); the mass
# balance from NE's porosity, the eroded mass (strength.csv), the fines' share (compress.h5) and
# ε_v (summary.csv) meets the porosity the triaxial test found before shearing: the stages agree on
# masses and volumes.
assert "## The rows that fail, in this run's numbers" in text
diag = list(csv.DictReader(open(run + "/report/diagnosis.csv")))
assert [d["role"] for d in diag] == ["NE", "i = 0.5", "i = 1.5"], [d["role"] for d in diag]
strength = {r["label"]: r for r in csv.DictReader(open(run + "/triaxial/strength.csv"))}
for d in diag:
    n = float(d["initial_porosity"])
    assert abs(float(d["porosity_from_balance"]) - n) < 1e-6, d
    if d["role"] != "NE":
        assert abs(float(d["Me_over_M0"]) - float(strength[d["role"]]["Me_over_M0"])) < 1e-9, d
        assert d["NE_porosity_for_paper_group"] and d["Zm"] and d["secant_stiffness_at_0.5pct_MPa"], d
PY
# A low-stress run (p0 = 100 Pa, E = 100 kPa): the report's labels are the run's, not 100 kPa.
mkdir -p "$WORK/low"
cat > "$WORK/low/config.json" <<JSON
{ "pack": {"count": 250, "seed": 3, "psd": "data/psd_default.csv"},
  "dem": {"rolling_friction": 0.025, "young_modulus": 100000.0},
  "compress": {"compaction_friction": 18, "pressure": 100.0},
  "detach": {"cycles": 300} }
JSON
printf 'GRADIENTS := 0.50 1.50\nMAX_REPETITIONS := 2\n' > "$WORK/low/experiment.mk"
make --no-print-directory -f pipelines/suffusion.mk EXP="$WORK/low" OUT="$WORK/low/out" THREADS=1 suffusion > "$WORK/log" 2>&1 \
  || { cat "$WORK/log"; fail "low-stress run"; }
bash pipelines/report.sh "$WORK/low" "$WORK/low/out" > /dev/null
python3 tests/pipeline/report_check.py report "$WORK/low/out" || fail "low-stress report's labels"
grep -q "(p0 = 100 Pa)" "$WORK/low/out/report.md" || fail "low-stress report not labelled p0 = 100 Pa"
# A triaxial test of an eroded state only (no NE): the report is still made, and its diagnosis says
# why it has no rows instead of failing the whole report.
make --no-print-directory -f pipelines/triaxial.mk EXP="$WORK/low" SUFFUSION_OUT="$WORK/low/out" THREADS=1 \
  STATES="$WORK/low/out/g1.50/final.h5" TRIAXIAL_SET="--set triaxial.max_axial_strain=0.02 --set triaxial.samples=6" \
  > "$WORK/log" 2>&1 || { cat "$WORK/log"; fail "triaxial.mk on the eroded state alone"; }
bash pipelines/report.sh "$WORK/low" "$WORK/low/out" > /dev/null || fail "report without NE's triaxial test"
grep -q "Not made: run A has no triaxial test of NE" "$WORK/low/out/report.md" || fail "diagnosis without NE not explained"
[ "$(wc -l < "$WORK/low/out/report/diagnosis.csv")" = 1 ] || fail "diagnosis.csv without NE should hold its header only"
echo "report over two seeds: seeds.csv, seed_stats.csv and the Targets table check; low-stress labels check"
