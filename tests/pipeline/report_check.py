#!/usr/bin/env python3
"""Independent checks of a run's tables and report (pipeline tests): reads the CSVs with the csv
module by column name and the states with h5dump on dataset paths (lib/SCHEMA.md), recomputes the
numbers, and compares them with what summary.csv, seeds.csv, seed_stats.csv and report.md say.
None of the project's own code is used. Exits 1 with a message on the first mismatch.

  report_check.py summary RUN     invariants of RUN/summary.csv, Md_cum_over_M0 from the detach states
  report_check.py report RUN      report.md's numbers against the states and summary.csv
  report_check.py seeds RUN       seeds.csv against each seed's states and tables, seed_stats.csv
"""
import csv, glob, json, math, os, re, subprocess, sys


def fail(msg):
    print("FAIL: " + msg, file=sys.stderr)
    sys.exit(1)


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def h5(path, dataset):
    """Values of a numeric dataset, as floats."""
    out = subprocess.run(["h5dump", "-d", dataset, "-y", "-w", "0", "-m", "%.17g", path],
                         capture_output=True, text=True, check=True).stdout
    body = out[out.index("DATA {") + 6:]
    body = body[:body.index("}")]
    return [float(v) for v in re.split(r"[\s,]+", body) if v]


def h5_json(path, dataset):
    out = subprocess.run(["h5dump", "-d", dataset, "-w", "0", path], capture_output=True, text=True,
                         check=True).stdout
    line = [l for l in out.splitlines() if l.strip().startswith("(0):")][0]
    return json.loads(line[line.index('"') + 1:line.rindex('"')])


def scalar(path, name):
    return h5(path, "/observables/%s/value" % name)[0]


def close(a, b, rel=1e-8, what=""):
    if not math.isclose(float(a), float(b), rel_tol=rel, abs_tol=1e-15):
        fail("%s: %s != %s" % (what, a, b))


def check_summary(run):
    S = rows(run + "/summary.csv")
    if not S:
        fail("no rows in summary.csv")
    s = sa = 0.0
    for k, r in enumerate(S, 1):
        step, astep = float(r["Me_step_over_M0"]), float(r["Mea_step_over_M0"])
        if step < 0 or astep < 0:
            fail("negative mass at row %d" % k)
        if float(r["Mea_cum_over_M0"]) > float(r["Me_cum_over_M0"]) + 1e-12:
            fail("active eroded exceeds eroded at row %d" % k)
        s, sa = s + step, sa + astep
    close(s, S[-1]["Me_cum_over_M0"], 1e-8, "cumulative M_e vs sum of steps")
    close(sa, S[-1]["Mea_cum_over_M0"], 1e-8, "cumulative M_ea vs sum of steps") if sa else None
    # Md_cum_over_M0: the mass of the distinct ids detached so far (the detach states' flags)
    m0 = scalar(run + "/compress.h5", "fines_mass_initial")
    detach = sorted(glob.glob(run + "/g*/x*_detach.h5"), key=lambda p: (float(p.split("/")[-2][1:]), p))
    if len(detach) != len(S):
        fail("%d detach states for %d summary rows" % (len(detach), len(S)))
    seen, mass = set(), 0.0
    for r, d in zip(S, detach):
        ids, flags = h5(d, "/particles/soil/id"), h5(d, "/particles/soil/detached")
        masses = h5(d, "/particles/soil/mass")
        for i, f, m in zip(ids, flags, masses):
            if f and i not in seen:
                seen.add(i)
                mass += m
        close(mass / m0, r["Md_cum_over_M0"], 1e-8, "Md_cum_over_M0 of %s" % d)
    print("summary: %d rows, sums and Md_cum_over_M0 (%d distinct detached) check" % (len(S), len(seen)))


def d50_by_mass(state):
    rad, mass = h5(state, "/particles/soil/radius"), h5(state, "/particles/soil/mass")
    pairs = sorted(zip((2 * r for r in rad), mass))
    total, cum = sum(mass), 0.0
    for d, m in pairs:
        cum += m
        if cum / total >= 0.5 - 1e-12:
            return d


def porosity(state):
    edges = h5(state, "/cell/edges")
    v = sum(4 / 3 * math.pi * r ** 3 for r in h5(state, "/particles/soil/radius"))
    return 1 - v / (edges[0] * edges[1] * edges[2])


def pct(x):
    return "%.3g %%" % (100 * x)


def last_gradient_folder(run):
    g = [p for p in glob.glob(run + "/g*/final.h5")]
    return max(g, key=lambda p: float(p.split("/")[-2][1:])).rsplit("/", 1)[0]


def check_report(run):
    text = open(run + "/report.md").read()
    S = rows(run + "/summary.csv")
    last = S[-1]
    line = "| M_e/M0, M_ea/M0 at the end (i = %s) | rising with i | %s, %s |" % (
        last["gradient"], pct(float(last["Me_cum_over_M0"])), pct(float(last["Mea_cum_over_M0"])))
    if line not in text:
        fail("report lacks the summary's final eroded masses: " + line)
    me1 = 0.0
    for r in S:
        if float(r["gradient"]) <= 1.0001:
            me1 = float(r["Me_cum_over_M0"])
    if "| M_e/M0 for i ≤ 1 | ≥ 25 %% (the rattlers) | %s |" % pct(me1) not in text:
        fail("report's M_e/M0 for i <= 1 is not the summary's %s" % pct(me1))
    # labels from the states: p0, d50, gamma_w (flow config), E (dem config), Pi
    comp = run + "/compress.h5"
    p0 = scalar(comp, "pressure_goal")
    p0_text = ("%.4g kPa" % (p0 / 1e3)) if 1000 <= p0 < 1e6 else ("%.4g Pa" % p0) if p0 < 1000 else None
    if p0_text is None:
        fail("p0 = %g Pa: this check knows kPa and Pa only" % p0)
    if "## The sample at the isotropic state (p0 = %s)" % p0_text not in text:
        fail("report's p0 label is not the state's %s" % p0_text)
    gw = h5_json(last_gradient_folder(run) + "/x01_flow.h5", "/parameters/config")["flow"]["fluid_unit_weight"]
    d50 = d50_by_mass(comp)
    young = h5_json(comp, "/parameters/config")["dem"]["young_modulus"]
    pi = "Π = %.3g." % (gw * d50 / p0)
    for want in ["d50 = %.3g mm" % (1e3 * d50), "γw = ρw g = %.4g N/m³" % gw, pi, "E/p0 = %.3g" % (young / p0)]:
        if want not in text:
            fail("report lacks '%s' (from the states)" % want)
    print("report: final and i <= 1 eroded masses, p0 %s, d50, gamma_w %g, E, %s check" % (p0_text, gw, pi))


def seed_folders(run):
    out = [(".", run)] if os.path.exists(run + "/summary.csv") else []
    more = [d for d in glob.glob(run + "/seed*") if re.fullmatch(r"seed\d+", os.path.basename(d))
            and os.path.exists(d + "/summary.csv")]
    return out + [(os.path.basename(d), d) for d in sorted(more, key=lambda d: int(os.path.basename(d)[4:]))]


def expected_seed_row(folder):
    S = rows(folder + "/summary.csv")
    comp = folder + "/compress.h5"
    e = {"pack_seed": h5_json(comp, "/parameters/config")["pack"]["seed"], "NE_porosity": porosity(comp),
         "final_gradient": S[-1]["gradient"], "final_Me_cum_over_M0": S[-1]["Me_cum_over_M0"],
         "final_Mea_cum_over_M0": S[-1]["Mea_cum_over_M0"], "final_volumetric_strain": S[-1]["volumetric_strain"]}
    ends = [r for k, r in enumerate(S) if k + 1 == len(S) or S[k + 1]["gradient"] != r["gradient"]]
    onset = [r["gradient"] for r in ends if float(r["Mea_cum_over_M0"]) > 0.002]
    e["onset_gradient"] = onset[0] if onset else ""
    low = [r["Me_cum_over_M0"] for r in S if float(r["gradient"]) <= 1 + 1e-9]
    e["Me_cum_over_M0_at_i_le_1"] = low[-1] if low else ""
    before = [float(r["volumetric_strain"]) for r in S if float(r["Mea_cum_over_M0"]) < 0.002]
    e["max_volumetric_strain_before_onset"] = max(before) if before else ""
    st = folder + "/triaxial/strength.csv"
    if os.path.exists(st):
        T = rows(st)
        ne = [r for r in T if r["label"] in ("not eroded (compress)", "NE")]
        if ne:
            e["NE_peak_friction_angle_deg"] = ne[0]["peak_friction_angle_deg"]
            e["NE_initial_porosity"] = ne[0]["initial_porosity"]
            e["NE_large_strain_q_over_p"] = ne[0]["large_strain_q_over_p"]
        for g, pick in ((1, lambda x: x <= 1 + 1e-9), (2, lambda x: x > 1 + 1e-9)):
            er = [(float(r["label"][4:]), r) for r in T if r["label"].startswith("i = ") and pick(float(r["label"][4:]))]
            if er:
                r = max(er, key=lambda t: t[0])[1]
                e["group%d_peak_friction_angle_deg" % g] = r["peak_friction_angle_deg"]
                e["group%d_initial_porosity" % g] = r["initial_porosity"]
    return e


def check_seeds(run, want=None):
    got = rows(run + "/seeds.csv")
    folders = seed_folders(run)
    if [r["seed_folder"] for r in got] != [n for n, _ in folders]:
        fail("seeds.csv lists %s, the run has %s" % ([r["seed_folder"] for r in got], [n for n, _ in folders]))
    if want and len(got) != want:
        fail("expected %d seeds, seeds.csv has %d" % (want, len(got)))
    for r, (name, folder) in zip(got, folders):
        for k, v in expected_seed_row(folder).items():
            if v == "" or r[k] == "":
                if str(v) != r[k]:
                    fail("seed %s: %s is '%s', expected '%s'" % (name, k, r[k], v))
                continue
            close(r[k], v, 1e-8, "seed %s: %s" % (name, k))
    stats = {r["quantity"]: r for r in rows(run + "/seed_stats.csv")}
    for col in got[0].keys():
        if col == "seed_folder":
            continue
        v = [float(r[col]) for r in got if r[col] != ""]
        s = stats[col]
        if int(s["n"]) != len(v):
            fail("seed_stats %s: n %s != %d" % (col, s["n"], len(v)))
        if v:
            close(s["mean"], sum(v) / len(v), 1e-8, "seed_stats %s mean" % col)
        if len(v) > 1:
            m = sum(v) / len(v)
            close(s["sd"], math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1)), 1e-8, "seed_stats %s sd" % col)
    print("seeds: %d seed rows and their stats check" % len(got))


if __name__ == "__main__":
    cmd, run = sys.argv[1], sys.argv[2]
    {"summary": check_summary, "report": check_report,
     "seeds": lambda r: check_seeds(r, int(sys.argv[3]) if len(sys.argv) > 3 else None)}[cmd](run)
