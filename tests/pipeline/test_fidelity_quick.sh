# make fidelity-quick (pipelines/fidelity.mk QUICK=1): every knob's CSV, summary, chart and report.md;
# the errors recomputed here from the cases' own outputs (h5dump and the triaxial CSVs, not our
# reader); a failed setting recorded as a row with its reason; bad records refused.
source "$(dirname "$0")/lib.sh"
OUT=$WORK/fid
make --no-print-directory -j2 -f pipelines/fidelity.mk QUICK=1 OUT=$OUT >"$WORK/make.log" 2>&1 \
  || { tail -30 "$WORK/make.log"; fail "make fidelity-quick failed"; }
KNOBS="timestep damping inertial compress_tol relax_tol relax_timestep relax_damping relax_rattlers detach_cycles solver amg_strength image_margin coupling transport_criterion"
for k in $KNOBS rev dt_map rate_map solver_map; do
  for f in $OUT/$k.csv $OUT/${k}_summary.csv $OUT/$k.png; do [ -s "$f" ] || fail "no $f"; done
  [ "$(head -c 8 $OUT/$k.png | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] || fail "$k.png is not a PNG"
  grep -q "^## .*" $OUT/report.md || fail "report.md has no knob sections"
  grep -q "($k.png)" $OUT/report.md || fail "report.md does not show $k.png"
done

python3 - "$OUT" "$KNOBS" <<'PY' || fail "fidelity CSVs"
import csv, math, subprocess, sys
out, knobs = sys.argv[1], sys.argv[2].split()
def rows(name):
    with open(f"{out}/{name}.csv") as f:
        return list(csv.DictReader(f))
def settings(knob):
    r = subprocess.run(["make", "--no-print-directory", "-s", "-f", "pipelines/fidelity.mk", "QUICK=1",
                        f"OUT={out}", f"print-{knob}"], capture_output=True, text=True, check=True)
    return r.stdout.split()
def check(cond, what):
    if not cond:
        print("FAIL:", what); sys.exit(1)
for k in knobs:
    t = rows(k)
    check(list(t[0].keys())[:4] == ["setting", "seconds", "error", "status"], f"{k}: header {list(t[0].keys())}")
    check([r["setting"] for r in t] == settings(k), f"{k}: settings {[r['setting'] for r in t]} vs {settings(k)}")
    check("wall_seconds" in t[0], f"{k}: no wall_seconds column")
    for r in t:
        check(float(r["seconds"]) > 0, f"{k} {r['setting']}: seconds {r['seconds']}")
        # seconds is the case's CPU time (one thread): never much above its wall time
        check(float(r["seconds"]) <= 1.05 * float(r["wall_seconds"]) + 0.05,
              f"{k} {r['setting']}: CPU {r['seconds']} s above wall {r['wall_seconds']} s")
        check(r["status"] in ("ok", "blow-up", "no-convergence", "not-quasi-static", "degenerate", "failed"), f"{k}: status {r['status']}")
        if r["status"] == "ok":
            check(float(r["error"]) >= 0 and math.isfinite(float(r["error"])), f"{k} {r['setting']}: error {r['error']}")
        else:
            check(r["error"] == "", f"{k} {r['setting']}: a failed row has an error")
    refs = [r for r in t if r["setting"] == r["reference_setting"]]
    for r in refs:
        check(float(r["error"]) == 0, f"{k}: the reference's own error is {r['error']}")
    with open(f"{out}/{k}_summary.csv") as f:
        s = list(csv.DictReader(f))
    check(len(s) == 1, f"{k}: summary rows {len(s)}")
    s = s[0]
    ok = [r for r in t if r["status"] == "ok" and float(r["error"]) <= float(s["tolerance"])]
    if ok:
        cheapest = min(ok, key=lambda r: float(r["seconds"]))
        check(s["cheapest_setting"] == cheapest["setting"], f"{k}: cheapest {s['cheapest_setting']} vs {cheapest['setting']}")
    else:
        check(s["cheapest_setting"] == "", f"{k}: a cheapest setting where none is within tolerance")

# the time-step factor 2.4 blows up, and says so
ts = {r["setting"]: r for r in rows("timestep")}
check(ts["2.4"]["status"] == "blow-up", f"timestep 2.4: {ts['2.4']['status']}")
rec = dict(l.rstrip("\n").split("=", 1) for l in open(f"{out}/timestep/s2.4.rec"))
check(rec["exit_code"] == "1" and "blow-up" in rec["message"], f"timestep 2.4 record: {rec}")
check(ts["0.5"]["status"] == "ok" and float(ts["0.5"]["error"]) > 0, "timestep 0.5")

# RMS q/p error recomputed from the triaxial tool's own curve CSVs (linear interpolation on the
# reference's samples where both curves exist)
def curve(path):
    with open(path) as f:
        c = [(float(r["axial_strain"]), float(r["q_over_p"])) for r in csv.DictReader(f)]
    x, y = [], []
    for a, b in c:
        if not x or a > x[-1]:
            x.append(a); y.append(b)
    return x, y
def interp(x, y, q):
    if q < x[0] or q > x[-1]:
        return None
    for i in range(1, len(x)):
        if x[i] >= q:
            t = (q - x[i - 1]) / (x[i] - x[i - 1])
            return y[i - 1] + t * (y[i] - y[i - 1])
    return y[-1]
xr, yr = curve(f"{out}/inertial/s0.0001.csv")
x, y = curve(f"{out}/inertial/s0.01.csv")
d = [(interp(x, y, a) - b) ** 2 for a, b in zip(xr, yr) if interp(x, y, a) is not None]
rms = math.sqrt(sum(d) / len(d))
inert = {r["setting"]: r for r in rows("inertial")}
check(abs(rms - float(inert["0.01"]["error"])) <= 1e-6 * rms, f"inertial 0.01: {rms} vs {inert['0.01']['error']}")
check(float(inert["0.01"]["error"]) > float(inert["0.001"]["error"]), "a faster test is not further from the slowest")

# fluid-force error of amg at 1e-4 against the direct solve, from h5dump (17 digits)
def dump(path, ds):
    r = subprocess.run(["h5dump", "-m", "%.17g", "-d", ds, "-y", "-w", "0", path], capture_output=True, text=True,
                       check=True)
    body = r.stdout.split("DATA {", 1)[1].split("}", 1)[0]
    return [float(v) for v in body.replace("\n", " ").replace(",", " ").split()]
def forces(path):
    f, ids = dump(path, "/particles/soil/fluid_force"), dump(path, "/particles/soil/id")
    return {int(i): f[3 * k:3 * k + 3] for k, i in enumerate(ids)}
def force_error(path, ref):
    """||F - F_ref|| / ||F_ref|| over every particle, matched by id"""
    f = forces(path)
    num = sum(sum((a - b) ** 2 for a, b in zip(f[i], ref[i])) for i in ref)
    return math.sqrt(num / sum(sum(b * b for b in ref[i]) for i in ref))
err = force_error(f"{out}/solver/samg_1e-4.h5", forces(f"{out}/solver/scholmod.h5"))
sol = {r["setting"]: r for r in rows("solver")}
check(abs(err - float(sol["amg_1e-4"]["error"])) <= 1e-6 * err, f"amg_1e-4: {err} vs {sol['amg_1e-4']['error']}")
check(float(sol["amg_1e-12"]["error"]) < float(sol["amg_1e-4"]["error"]), "a tighter tolerance is not closer")
# the multigrid threshold: every setting at the default tolerance, each error recomputed from its forces
ref_a = forces(f"{out}/amg_strength/scholmod.h5")
for r in rows("amg_strength"):
    if r["setting"] == "cholmod":
        continue
    e = force_error(f"{out}/amg_strength/s{r['setting']}.h5", ref_a)
    check(r["status"] == "ok" and abs(e - float(r["error"])) <= 1e-6 * e + 1e-15, f"amg_strength {r['setting']}: {e} vs {r['error']}")
    check(e < 1e-6, f"amg_strength {r['setting']}: error {e} at the default tolerance")
print("fidelity CSVs: ok")
PY

# the conductance chart: the lattice and its jittered copy agree (the degenerate triangulation is
# handled), touching spheres within 10 % of the exact Stokes permeability (simple cubic: Zick & Homsy;
# BCC and FCC: our lattice Boltzmann values), k_exact = 2 a^2/(9 phi K), a from the spheres per cell
python3 - "$OUT/conductance.csv" <<'PY' || fail "conductance.csv"
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
per_cell = {"sc": 1, "bcc": 2, "fcc": 4}
by = {}
for r in rows:
    if r["status"] != "ok":
        print("FAIL:", r); sys.exit(1)
    lattice, kind = r["arrangement"].split("_")
    phi, K = float(r["solid_fraction"]), float(r["K_exact"])
    a = 1e-3 * (3 * phi / (4 * math.pi * per_cell[lattice])) ** (1 / 3)
    if abs(float(r["k_exact_m2"]) - 2 * a * a / (9 * phi * K)) > 1e-9 * float(r["k_exact_m2"]):
        print("FAIL: k_exact", r); sys.exit(1)
    by.setdefault((lattice, r["solid_fraction"]), {})[kind] = float(r["ratio"])
counts = {l: sum(1 for (m, _) in by if m == l) for l in per_cell}
if counts != {"sc": 7, "bcc": 4, "fcc": 5}:
    print("FAIL: solid fractions per lattice", counts); sys.exit(1)
for key, d in by.items():
    if abs(d["lattice"] / d["jittered"] - 1) > 0.02:
        print("FAIL: lattice and jittered differ at", key, d); sys.exit(1)
for touching in (("sc", "0.5236"), ("bcc", "0.6802"), ("fcc", "0.7405")):
    if abs(by[touching]["lattice"] - 1) > 0.1:
        print("FAIL: touching spheres", touching, by[touching]); sys.exit(1)
print("conductance: ok")
PY

# the random arrays: the fit's permeability recomputed from its formula, the RSA arrays at their
# solid fractions, the compressed ones touching (phi 0.55-0.66), the frictionless one the densest
python3 - "$OUT/random_arrays.csv" <<'PY' || fail "random_arrays.csv"
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
d = 1e-3
for r in rows:
    if r["status"] != "ok":
        print("FAIL:", r); sys.exit(1)
    phi = float(r["solid_fraction"])
    F = 10 * phi / (1 - phi) ** 2 + (1 - phi) ** 2 * (1 + 1.5 * math.sqrt(phi))
    k = (1 - phi) * d * d / (18 * phi * F)
    if abs(float(r["k_fit_m2"]) - k) > 1e-9 * k or abs(float(r["ratio"]) - float(r["k_pfv_m2"]) / k) > 1e-6:
        print("FAIL: k_fit or ratio", r, k); sys.exit(1)
rsa = [r for r in rows if r["arrangement"] == "rsa"]
comp = [r for r in rows if r["arrangement"] == "compressed"]
if len(rsa) != 4 or len(comp) != 5:
    print("FAIL: rows", len(rsa), len(comp)); sys.exit(1)
for r in rsa:
    if abs(float(r["solid_fraction"]) - float(r["setting"])) > 1e-6:
        print("FAIL: RSA solid fraction", r); sys.exit(1)
phis = [float(r["solid_fraction"]) for r in comp]
if not all(0.55 < p < 0.66 for p in phis) or phis[0] != max(phis) or phis[0] <= phis[-1] + 0.03:
    print("FAIL: compressed solid fractions", phis); sys.exit(1)
if not 0.75 < float(comp[0]["ratio"]) < 1.3:
    print("FAIL: the densest array is far from the fit", comp[0]); sys.exit(1)
print("random arrays: ok")
PY

# the constriction model (flow.conductance_model's default): within 10 % of the exact values on
# every ordered array of the tables and on the random arrays from phi 0.30 (issue 10 item 4)
python3 - "$OUT/conductance_constriction.csv" "$OUT/random_arrays_constriction.csv" <<'PY' || fail "constriction model"
import csv, sys
for path in sys.argv[1:]:
    rows = list(csv.DictReader(open(path)))
    if len(rows) < 9:
        print("FAIL: rows", path, len(rows)); sys.exit(1)
    for r in rows:
        ratio, phi = float(r["ratio"]), float(r["solid_fraction"])
        if r["status"] != "ok" or not (0.9 <= ratio <= 1.1 if phi >= 0.3 else 0.85 <= ratio <= 1.15):
            print("FAIL:", path, r); sys.exit(1)
print("constriction model: ok")
PY

# the degenerate-input map: every lattice runs once the triangulation may move its centres; the ones
# refused without that name the degeneracy; nothing ran off without an error
python3 - "$OUT/degenerate.csv" <<'PY' || fail "degenerate.csv"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 3 * 5 * 5, len(rows)
for r in rows:
    assert r["verdict"] != "inaccurate", r
    if float(r["degeneracy_jitter"]) > 0: assert r["verdict"] == "ok", r
    if r["verdict"] == "failed": assert "degenerate" in r["status"] and float(r["degeneracy_jitter"]) == 0, r
    if r["verdict"] == "ok": assert float(r["error"]) <= 0.02, r
fcc = [r for r in rows if r["lattice"] == "fcc" and float(r["jitter_over_step"]) == 0]
assert all(r["verdict"] == "failed" for r in fcc if float(r["degeneracy_jitter"]) == 0), "fcc as it is now triangulates"
assert all(r["moved_by_triangulation"] == "1" for r in fcc if float(r["degeneracy_jitter"]) > 0), fcc
print("degenerate map: ok")
PY

# porosity rows against the states' own observable
pq=$(python3 -c "import csv; print({r['setting']: r['value'] for r in csv.DictReader(open('$OUT/compress_tol.csv'))}['0.001'])")
pv=$(value $OUT/compress_tol/s0.001.h5 porosity)
python3 -c "import sys; a, b = float('$pq'), float('$pv'); sys.exit(abs(a - b) > 1e-9 * b)" || fail "compress_tol value $pq vs $pv"

# records: a usage error is refused, a missing record named, timed.sh misuse is exit 2
sed 's/^exit_code=.*/exit_code=2/' $OUT/solver/samg_1e-4.rec > $WORK/bad.rec
expect_exit 3 "bad.rec: the case did not run \(exit code 2" -- $BIN/analyse --in $WORK/bad.rec --out $WORK/x.csv \
  --set analyse.what=fidelity --set analyse.knob=x --set analyse.metric=fluid_force --set analyse.reference=$OUT/solver/scholmod.rec
expect_exit 3 "nothere.rec: cannot read the run record" -- $BIN/analyse --in $WORK/nothere.rec --out $WORK/x.csv \
  --set analyse.what=fidelity --set analyse.knob=x
[ ! -e $WORK/x.csv ] || fail "partial output after a refused record"
expect_exit 2 "usage" -- bash pipelines/timed.sh $WORK/r.rec 1 $WORK/s.h5 true
# timed.sh records CPU time, not wall time: a sleep costs none, and its exit code is kept
bash pipelines/timed.sh $WORK/sleep.rec 1 $WORK/s.h5 -- bash -c 'sleep 1; exit 1'
grep -qx "exit_code=1" $WORK/sleep.rec || fail "timed.sh lost the exit code: $(cat $WORK/sleep.rec)"
python3 - "$WORK/sleep.rec" <<'PY' || fail "timed.sh: the CPU time of a sleep"
import sys
rec = dict(l.rstrip("\n").split("=", 1) for l in open(sys.argv[1]))
wall, cpu = float(rec["end"]) - float(rec["start"]), float(rec["cpu_user"]) + float(rec["cpu_system"])
print(f"timed.sh: sleep 1 took {wall:.2f} s wall, {cpu:.3f} s CPU")
sys.exit(0 if wall >= 1 and cpu < 0.5 else 1)
PY
sed 's/^cpu_user=.*/cpu_user=-1/' $OUT/solver/samg_1e-4.rec > $WORK/badcpu.rec
expect_exit 3 "badcpu.rec: cpu_user and cpu_system must be non-negative numbers" -- $BIN/analyse --in $WORK/badcpu.rec \
  --out $WORK/x.csv --set analyse.what=fidelity --set analyse.knob=x --set analyse.metric=fluid_force \
  --set analyse.reference=$OUT/solver/scholmod.rec
echo "fidelity-quick: ok"
