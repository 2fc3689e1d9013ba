// analyse modules of the fidelity charts (pipelines/fidelity.mk, issue 10): what each numerical
// knob's setting costs and what it buys. See lib/analyse_fidelity.h for the run records they read and
// the error measures.
#include "analyse_fidelity.h"

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "analyse_registry.h"
#include "analysis.h"
#include "csv_table.h"
#include "errors.h"
#include "report_seeds.h"
#include "stage_triaxial.h"  // friction_angle_from_stress_ratio
#include "state_io.h"
#include "tool.h"

namespace suff {

namespace fs = std::filesystem;
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string cell(double v) { return csv_cell(v); }

// Linear interpolation of y(x) at xq on a curve sorted by x; NaN outside [x0, xn].
double interpolate(const std::vector<double>& x, const std::vector<double>& y, double xq) {
  if (x.empty() || xq < x.front() || xq > x.back()) return kNaN;
  auto it = std::lower_bound(x.begin(), x.end(), xq);
  size_t k = static_cast<size_t>(it - x.begin());
  if (k == 0) return y[0];
  const double t = (x[k] == x[k - 1]) ? 0.0 : (xq - x[k - 1]) / (x[k] - x[k - 1]);
  return y[k - 1] + t * (y[k] - y[k - 1]);
}

struct Curve {
  std::vector<double> ea, qp, ev;
};

Curve triaxial_curve(const State& s, const std::string& path) {
  const Table& t = triaxial_table(s, path);
  auto col = [&](const std::string& name) {
    auto it = std::find(t.columns.begin(), t.columns.end(), name);
    if (it == t.columns.end()) throw InputError(path + ": /tables/triaxial has no column " + name);
    return static_cast<size_t>(it - t.columns.begin());
  };
  const size_t ce = col("axial_strain"), cq = col("q_over_p"), cv = col("volumetric_strain");
  Curve c;
  for (const auto& r : t.data) {
    if (!c.ea.empty() && r[ce] <= c.ea.back()) continue;  // keep the curve strictly increasing in ea
    c.ea.push_back(r[ce]);
    c.qp.push_back(r[cq]);
    c.ev.push_back(r[cv]);
  }
  if (c.ea.size() < 2) throw InputError(path + ": /tables/triaxial has fewer than two samples");
  return c;
}

// RMS over the reference's samples (where both curves are defined) of |y - y_ref|.
double rms_difference(const std::vector<double>& xr, const std::vector<double>& yr, const std::vector<double>& x,
                      const std::vector<double>& y) {
  double sum = 0;
  size_t n = 0;
  for (size_t k = 0; k < xr.size(); ++k) {
    const double v = interpolate(x, y, xr[k]);
    if (std::isnan(v)) continue;
    sum += (v - yr[k]) * (v - yr[k]);
    ++n;
  }
  return n ? std::sqrt(sum / static_cast<double>(n)) : kNaN;
}

double max_of(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); }

// What one metric measures of one state, for comparing with the reference's.
struct Measure {
  double value = kNaN;        // the quantity reported in the `value` column
  double secondary = kNaN;    // the second quantity (its difference goes to secondary_error)
  Curve curve;                // triaxial only
  std::vector<Vec3> force;    // fluid_force only
  std::vector<int64_t> id;    // fluid_force only (forces are compared by particle id)
  double drift = kNaN;        // detach_drift_velocity of the state, m/s (blank where none)
  double porosity = kNaN;     // the state's porosity (the y of a map with analyse.map_y = porosity)
};

Measure measure(const std::string& metric, const std::string& path) {
  const State s = read_sample(path);
  Measure m;
  m.drift = scalar_or(s, "detach_drift_velocity", kNaN);
  m.porosity = s.porosity;
  if (metric == "triaxial") {
    m.curve = triaxial_curve(s, path);
    m.value = max_of(m.curve.qp);
  } else if (metric == "porosity") {
    m.value = s.porosity;
    m.secondary = coordination_report(s).rattler_fines_mass_share;
  } else if (metric == "fluid_force") {
    const auto& P = s.particles;
    if (P.fluid_force.size() != P.size()) throw InputError(path + ": no /particles/soil/fluid_force (not a flow output)");
    m.force = P.fluid_force;
    m.id = P.id;
    m.value = scalar_or(s, "permeability", kNaN);
    if (std::isnan(m.value)) throw InputError(path + ": no /observables/permeability (not a flow output)");
  } else if (metric == "detached") {
    const auto& P = s.particles;
    if (P.detached.size() != P.size()) throw InputError(path + ": no /particles/soil/detached (not a detach output)");
    double md = 0;
    for (size_t i = 0; i < P.size(); ++i)
      if (P.detached[i]) md += P.mass[i];
    m.value = md / fines_mass(s);
  } else if (metric == "extraction") {
    const double me = scalar_or(s, "eroded_mass_step", kNaN), md = scalar_or(s, "detached_mass", kNaN);
    if (std::isnan(me) || std::isnan(md)) throw InputError(path + ": no eroded_mass_step or detached_mass (not a transport output)");
    m.value = me / fines_mass(s);
    m.secondary = md / fines_mass(s);
  } else {
    throw ConfigError("analyse.metric = " + metric + " is not one of triaxial, porosity, fluid_force, detached, extraction");
  }
  return m;
}

// error and secondary_error of `m` against the reference `r`.
std::pair<double, double> compare(const std::string& metric, const Measure& m, const Measure& r) {
  if (metric == "triaxial")
    return {rms_difference(r.curve.ea, r.curve.qp, m.curve.ea, m.curve.qp),
            rms_difference(r.curve.ea, r.curve.ev, m.curve.ea, m.curve.ev)};
  if (metric == "fluid_force") {
    std::map<int64_t, Vec3> ref;
    for (size_t k = 0; k < r.id.size(); ++k) ref[r.id[k]] = r.force[k];
    double num = 0, den = 0;
    for (size_t k = 0; k < m.id.size(); ++k) {
      auto it = ref.find(m.id[k]);
      if (it == ref.end()) throw InputError("fluid_force: particle id " + std::to_string(m.id[k]) + " is not in the reference");
      num += (m.force[k] - it->second).squaredNorm();
      den += it->second.squaredNorm();
    }
    if (m.id.size() != r.id.size()) throw InputError("fluid_force: the state and the reference differ in particles");
    return {den > 0 ? std::sqrt(num / den) : kNaN, std::abs(m.value - r.value) / std::abs(r.value)};
  }
  if (metric == "porosity" || metric == "extraction")
    return {std::abs(m.value - r.value), std::abs(m.secondary - r.secondary)};
  return {std::abs(m.value - r.value), kNaN};  // detached
}

std::string lower(std::string t) {
  std::transform(t.begin(), t.end(), t.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return t;
}

}  // namespace

// --- run records ------------------------------------------------------------------------------------

RunRecord read_run_record(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw InputError(path + ": cannot read the run record (made by pipelines/timed.sh)");
  std::map<std::string, std::string> kv;
  std::string line;
  while (std::getline(f, line)) {
    if (line.empty()) continue;
    const size_t eq = line.find('=');
    if (eq == std::string::npos) throw InputError(path + ": not a key=value line: " + line);
    kv[line.substr(0, eq)] = line.substr(eq + 1);
  }
  auto need = [&](const char* k) -> const std::string& {
    auto it = kv.find(k);
    if (it == kv.end()) throw InputError(path + ": run record without " + k);
    return it->second;
  };
  RunRecord r;
  r.path = path;
  r.setting = need("setting");
  r.state = need("state");
  r.message = kv.count("message") ? kv["message"] : "";
  double start = 0, end = 0, code = 0;
  if (!parse_number(need("start"), start) || !parse_number(need("end"), end) || !parse_number(need("exit_code"), code))
    throw InputError(path + ": start, end and exit_code must be numbers");
  if (!(end >= start)) throw InputError(path + ": end before start");
  r.wall_seconds = r.seconds = end - start;
  if (kv.count("cpu_user") || kv.count("cpu_system")) {
    double u = 0, sy = 0;
    if (!parse_number(need("cpu_user"), u) || !parse_number(need("cpu_system"), sy) || !(u >= 0) || !(sy >= 0))
      throw InputError(path + ": cpu_user and cpu_system must be non-negative numbers");
    // to the millisecond the record holds: the sum is then the number its CSV cell prints, so that
    // equal costs stay equal (a tie for the cheapest setting goes to the first, in the CSV too)
    r.seconds = std::round((u + sy) * 1000.0) / 1000.0;
    r.cpu = true;
  }
  r.exit_code = static_cast<int>(code);
  if (r.exit_code >= 2)
    throw InputError(path + ": the case did not run (exit code " + std::to_string(r.exit_code) + ", a usage or input " +
                     "error, not a failure of the method): " + r.message);
  // a relative state path is relative to the record's folder
  if (!r.state.empty() && fs::path(r.state).is_relative())
    r.state = (fs::path(path).parent_path() / r.state).lexically_normal().string();
  return r;
}

std::string failure_status(const RunRecord& r) {
  if (r.exit_code == 0) return (r.state.empty() || fs::exists(r.state)) ? "ok" : "no-output";
  const std::string m = lower(r.message);
  if (m.find("blow-up") != std::string::npos || m.find("not finite") != std::string::npos ||
      m.find("cell edge") != std::string::npos)
    return "blow-up";
  if (m.find("not quasi-static") != std::string::npos) return "not-quasi-static";
  if (m.find("converge") != std::string::npos || m.find("equilibrium") != std::string::npos ||
      m.find("cycles") != std::string::npos)
    return "no-convergence";
  if (m.find("degenerate") != std::string::npos || m.find("no conductance") != std::string::npos) return "degenerate";
  return "failed";
}

namespace {

struct Row {
  RunRecord rec;
  std::string status;
  double error = kNaN, secondary_error = kNaN, value = kNaN, drift = kNaN;
};

std::string rows_csv(const std::vector<Row>& rows, const std::string& reference_setting) {
  std::ostringstream o;
  for (const auto& r : rows)
    o << csv_safe(r.rec.setting) << "," << cell(r.rec.seconds) << "," << cell(r.error) << "," << r.status << ","
      << cell(r.value) << "," << cell(r.secondary_error) << "," << csv_safe(reference_setting) << "," << cell(r.drift)
      << "," << cell(r.rec.wall_seconds) << "\n";
  return o.str();
}

// The chart: cost against error, every setting labelled, failed settings marked at the top.
void fidelity_chart(const AnalyseJob& j, const std::vector<Row>& rows) {
  double top = 0, bottom = std::numeric_limits<double>::infinity();
  for (const auto& r : rows)
    if (r.status == "ok" && r.error > 0) top = std::max(top, r.error), bottom = std::min(bottom, r.error);
  if (!(top > 0)) top = 1, bottom = 0.1;
  top = std::max(top, j.p.tolerance);  // failed settings are drawn above both the errors and the tolerance
  std::ostringstream ok, failed, tol;
  double fail_y = top * 3;  // each failed setting one step higher, so that failures of equal cost stay apart
  for (const auto& r : rows) {
    if (r.status == "ok" && r.error > 0)
      ok << cell(r.rec.seconds) << "," << cell(r.error) << "," << csv_safe(r.rec.setting) << "\n";
    else if (r.status != "ok") {
      failed << cell(r.rec.seconds) << "," << cell(fail_y) << "," << csv_safe(r.rec.setting + " " + r.status) << "\n";
      fail_y *= 2;
    }
  }
  double tmin = std::numeric_limits<double>::infinity(), tmax = 0;
  for (const auto& r : rows) tmin = std::min(tmin, r.rec.seconds), tmax = std::max(tmax, r.rec.seconds);
  tol << cell(std::max(tmin, 1e-3)) << "," << cell(j.p.tolerance) << ",tolerance\n"
      << cell(std::max(tmax, 1e-3)) << "," << cell(j.p.tolerance) << ",tolerance\n";
  const std::string pts = j.stem + "_chart_ok.csv", bad = j.stem + "_chart_failed.csv", tl = j.stem + "_chart_tol.csv";
  j.write("<stem>_chart_*.csv", pts, ok.str());
  j.write("<stem>_chart_*.csv", bad, failed.str());
  j.write("<stem>_chart_*.csv", tl, tol.str());
  bool cpu = !rows.empty();
  for (const auto& r : rows) cpu = cpu && r.rec.cpu;
  PlotSpec spec{j.p.knob + ": cost against error (reference: " + j.p.reference_name + ")",
                cpu ? "CPU time of the case (s, user + system, 1 thread)" : "wall time of the case (s, 1 thread)",
                "error: " + j.p.error_unit + " (the reference's 0 not drawn)", true,
                true, {}};
  spec.pad = true;
  spec.series.push_back(j.series("<stem>_chart_*.csv", pts, "seconds", "error", "setting (ok)", "points pt 7 ps 1.5"));
  PlotSeries lab = j.series("<stem>_chart_*.csv", pts, "seconds", "error", "", "labels offset char 1,1 tc rgb '#333333'");
  lab.label = "label";
  spec.series.push_back(lab);
  if (!failed.str().empty()) {
    spec.series.push_back(j.series("<stem>_chart_*.csv", bad, "seconds", "error", "failed setting (drawn at the top)",
                                   "points pt 2 ps 2.5 lc rgb '#d62728'"));
    PlotSeries fl = j.series("<stem>_chart_*.csv", bad, "seconds", "error", "", "labels offset char 0,-1.2 tc rgb '#d62728'");
    fl.label = "label";
    spec.series.push_back(fl);
  }
  spec.series.push_back(j.series("<stem>_chart_*.csv", tl, "seconds", "error", "tolerance", "lines dt 2 lc rgb '#888888'"));
  plot_png(j.stem + ".png", spec);
}

// One-row summary of a knob: the cheapest setting within the tolerance and the default's place.
std::string summary_row(const AnalyseJob& j, const std::vector<Row>& rows, const std::string& reference_setting) {
  const Row* cheapest = nullptr;
  const Row* def = nullptr;
  std::string failures;
  for (const auto& r : rows) {
    if (r.status != "ok") failures += (failures.empty() ? "" : " ") + r.rec.setting + ":" + r.status;
    if (r.rec.setting == j.p.default_setting) def = &r;
    if (r.status == "ok" && r.error <= j.p.tolerance && (!cheapest || r.rec.seconds < cheapest->rec.seconds))
      cheapest = &r;
  }
  std::string verdict = "default not swept";
  if (def) verdict = def->status != "ok" ? "default fails" : (def->error <= j.p.tolerance ? "default within tolerance" : "default outside tolerance");
  std::ostringstream o;
  o << csv_safe(j.p.knob) << "," << csv_safe(j.p.parameter) << "," << csv_safe(j.p.reference_name) << ","
    << csv_safe(reference_setting) << "," << cell(j.p.tolerance) << "," << csv_safe(j.p.error_unit) << ","
    << (cheapest ? csv_safe(cheapest->rec.setting) : "") << "," << (cheapest ? cell(cheapest->rec.seconds) : "") << ","
    << (cheapest ? cell(cheapest->error) : "") << "," << csv_safe(j.p.default_setting) << ","
    << (def ? cell(def->rec.seconds) : "") << "," << (def ? cell(def->error) : "") << "," << verdict << ","
    << csv_safe(failures) << "," << csv_safe(j.p.note) << "\n";
  return o.str();
}

void run_fidelity(const AnalyseJob& j) {
  if (j.out == "-") throw UsageError("analyse.what = fidelity writes a CSV, a summary and a chart: give --out <knob>.csv");
  if (j.p.knob.empty()) throw ConfigError("analyse.what = fidelity needs analyse.knob (the knob's name)");
  std::vector<Row> rows;
  for (const auto& in : j.inputs) {
    Row r;
    r.rec = read_run_record(in);
    r.status = failure_status(r.rec);
    rows.push_back(r);
  }
  // the reference: a record of the sweep (first, last) or one of its own
  RunRecord ref;
  if (j.p.reference == "first") ref = rows.front().rec;
  else if (j.p.reference == "last") ref = rows.back().rec;
  else ref = read_run_record(j.p.reference);
  if (failure_status(ref) != "ok")
    throw InputError(ref.path + ": the reference case failed (" + failure_status(ref) + "): " + ref.message);
  // every case read and measured once; a reference of the sweep is one of them
  std::vector<Measure> ms(rows.size());
  for (size_t k = 0; k < rows.size(); ++k)
    if (rows[k].status == "ok") ms[k] = measure(j.p.metric, rows[k].rec.state);
  const Measure mr = j.p.reference == "first" ? ms.front()
                     : j.p.reference == "last" ? ms.back()
                                               : measure(j.p.metric, ref.state);
  for (size_t k = 0; k < rows.size(); ++k) {
    Row& r = rows[k];
    if (r.status != "ok") continue;
    r.value = ms[k].value;
    r.drift = ms[k].drift;
    std::tie(r.error, r.secondary_error) = compare(j.p.metric, ms[k], mr);
    if (std::isnan(r.error)) r.status = "degenerate";
  }
  j.write("--out", j.out, rows_csv(rows, ref.setting));
  j.write("<stem>_summary.csv", j.stem + "_summary.csv", summary_row(j, rows, ref.setting));
  if (j.p.plots) fidelity_chart(j, rows);
}

// --- the REV (sample size N with seeds) -----------------------------------------------------------

double peak_angle_deg(const State& s, const std::string& path) {
  return friction_angle_from_stress_ratio(max_of(triaxial_curve(s, path).qp));
}

void run_fidelity_rev(const AnalyseJob& j) {
  if (j.out == "-") throw UsageError("analyse.what = fidelity_rev writes a CSV and a chart: give --out <knob>.csv");
  // settings in input order, each with its seeds' records
  std::vector<std::string> order;
  std::map<std::string, std::vector<RunRecord>> by;
  for (const auto& in : j.inputs) {
    RunRecord r = read_run_record(in);
    if (!by.count(r.setting)) order.push_back(r.setting);
    by[r.setting].push_back(r);
  }
  // tolerances of the four quantities (sd over seeds), from lib/MODEL.md's targets
  const double tol_phi = 1.0, tol_rattlers = 0.025, tol_k = 0.10, tol_me = 0.025;
  std::ostringstream o;
  std::vector<Row> chart_rows;
  for (const auto& setting : order) {
    std::vector<double> secs, phi, k, rat, me;
    std::string status = "ok";
    for (const auto& r : by[setting]) {
      secs.push_back(r.seconds);
      const std::string st = failure_status(r);
      if (st != "ok") {
        status = st;
        continue;
      }
      const std::string d = r.state;
      rat.push_back(coordination_report(read_sample(d + "/compress.h5")).rattler_fines_mass_share);
      k.push_back(scalar_or(read_sample(d + "/flow.h5"), "permeability", kNaN));
      me.push_back(eroded_ratio(read_sample(d + "/transport.h5"), false));
      const std::string tp = d + "/triaxial.h5";
      phi.push_back(peak_angle_deg(read_sample(tp), tp));
    }
    const MeanSd sp = mean_sd(phi), sk = mean_sd(k), sr = mean_sd(rat), sm = mean_sd(me), st = mean_sd(secs);
    double err = kNaN;
    if (status == "ok" && phi.size() >= 2)
      err = std::max({sp.sd / tol_phi, sr.sd / tol_rattlers, sk.sd / (tol_k * sk.mean), sm.sd / tol_me});
    o << csv_safe(setting) << "," << by[setting].size() << "," << cell(st.mean) << "," << cell(err) << "," << status
      << "," << cell(sp.mean) << "," << cell(sp.sd) << "," << cell(sk.mean) << "," << cell(sk.sd) << "," << cell(sr.mean)
      << "," << cell(sr.sd) << "," << cell(sm.mean) << "," << cell(sm.sd) << "\n";
    Row cr;
    cr.rec.setting = setting;
    cr.rec.seconds = st.mean;
    cr.status = status;
    cr.error = err;
    chart_rows.push_back(cr);
  }
  j.write("--out", j.out, o.str());
  j.write("<stem>_summary.csv", j.stem + "_summary.csv", summary_row(j, chart_rows, "sd over seeds"));
  if (j.p.plots) fidelity_chart(j, chart_rows);
}

// --- stability maps: two knobs at once ------------------------------------------------------------

// Settings "x_y"; per y, the reference is the ok case of smallest x. A cell is ok (error within
// the tolerance), inaccurate (ran, but the error exceeds it: the silent failure a map must show) or
// failed (the tool stopped with an error).
void run_fidelity_map(const AnalyseJob& j) {
  if (j.out == "-") throw UsageError("analyse.what = fidelity_map writes a CSV and a chart: give --out <map>.csv");
  struct Cell {
    Row row;
    double x = kNaN, y = kNaN;
    std::string ref_x;
    Measure m;  // of an ok case, read once
  };
  std::vector<Cell> cells;
  for (const auto& in : j.inputs) {
    Cell c;
    c.row.rec = read_run_record(in);
    c.row.status = failure_status(c.row.rec);
    const std::string& st = c.row.rec.setting;
    const size_t u = st.find('_');
    const bool y_from_state = j.p.map_y == "porosity";
    if (u == std::string::npos || !parse_number(st.substr(0, u), c.x) ||
        (!y_from_state && !parse_number(st.substr(u + 1), c.y)))
      throw InputError(in + ": setting " + st + " is not <x>_<y> (" +
                       (y_from_state ? "a number and a label" : "two numbers") + ")");
    if (y_from_state && c.row.status != "ok")
      throw InputError(in + ": analyse.map_y = porosity needs every case to have run");
    if (c.row.status == "ok") c.m = measure(j.p.metric, c.row.rec.state);
    if (y_from_state) c.y = c.m.porosity;
    cells.push_back(std::move(c));
  }
  std::map<double, const Cell*> ref;  // per y, the ok case of smallest x
  for (const auto& c : cells)
    if (c.row.status == "ok" && (!ref.count(c.y) || c.x < ref[c.y]->x)) ref[c.y] = &c;
  for (auto& c : cells) {
    if (!ref.count(c.y)) continue;
    c.ref_x = ref[c.y]->row.rec.setting;
    if (c.row.status != "ok") continue;
    std::tie(c.row.error, c.row.secondary_error) = compare(j.p.metric, c.m, ref[c.y]->m);
    c.row.value = c.m.value;
    if (std::isnan(c.row.error)) c.row.status = "degenerate";
  }
  std::ostringstream o, ok, inexact, failed;
  std::vector<Row> rows;
  for (const auto& c : cells) {
    const bool within = c.row.status == "ok" && c.row.error <= j.p.tolerance;
    const std::string verdict = c.row.status != "ok" ? c.row.status : (within ? "ok" : "inaccurate");
    o << cell(c.x) << "," << cell(c.y) << "," << csv_safe(c.row.rec.setting) << "," << cell(c.row.rec.seconds) << ","
      << cell(c.row.error) << "," << c.row.status << "," << verdict << "," << csv_safe(c.ref_x) << "\n";
    std::ostringstream& dst = c.row.status != "ok" ? failed : (within ? ok : inexact);
    dst << cell(c.x) << "," << cell(c.y) << "," << verdict << "\n";
    rows.push_back(c.row);
  }
  j.write("--out", j.out, o.str());
  j.write("<stem>_summary.csv", j.stem + "_summary.csv", summary_row(j, rows, "per row: the smallest x that ran"));
  if (!j.p.plots) return;
  const std::string f_ok = j.stem + "_map_ok.csv", f_in = j.stem + "_map_inaccurate.csv", f_bad = j.stem + "_map_failed.csv";
  j.write("<stem>_map_*.csv", f_ok, ok.str());
  j.write("<stem>_map_*.csv", f_in, inexact.str());
  j.write("<stem>_map_*.csv", f_bad, failed.str());
  const size_t u = j.p.parameter.find(" x ");
  const std::string xl = u == std::string::npos ? j.p.parameter : j.p.parameter.substr(0, u);
  const std::string yl = u == std::string::npos ? "" : j.p.parameter.substr(u + 3);
  PlotSpec spec{j.p.knob + ": stability map (error against the smallest " + xl + " of each row)", xl, yl, true, true, {}};
  spec.pad = true;
  if (!ok.str().empty())
    spec.series.push_back(j.series("<stem>_map_*.csv", f_ok, "x", "y", "ok (error <= " + cell(j.p.tolerance) + " " + j.p.error_unit + ")",
                                   "points pt 7 ps 2 lc rgb '#2ca02c'"));
  if (!inexact.str().empty())
    spec.series.push_back(j.series("<stem>_map_*.csv", f_in, "x", "y", "ran, error above the tolerance",
                                   "points pt 9 ps 2.2 lc rgb '#ff7f0e'"));
  if (!failed.str().empty())
    spec.series.push_back(j.series("<stem>_map_*.csv", f_bad, "x", "y", "failed (the tool stopped with an error)",
                                   "points pt 2 ps 2.5 lc rgb '#d62728'"));
  plot_png(j.stem + ".png", spec);
}

// --- ablation: each optional term switched off (or on) in turn -------------------------------------

// One variant's run folder: the final row of summary.csv and the peaks of triaxial/strength.csv.
struct AblationRow {
  RunRecord rec;
  std::string status;
  double me = kNaN, mea = kNaN, ev = kNaN, peak_ne = kNaN, peak_last = kNaN;
  std::string last_label;
};

AblationRow ablation_row(const std::string& record) {
  AblationRow a;
  a.rec = read_run_record(record);
  a.status = failure_status(a.rec);
  if (a.status != "ok") return a;
  const CsvTable sum = CsvTable::read(a.rec.state + "/summary.csv");
  if (sum.rows() == 0) throw InputError(a.rec.state + "/summary.csv: no extraction");
  const size_t r = sum.rows() - 1;
  a.me = sum.number(r, "Me_cum_over_M0");
  a.mea = sum.number(r, "Mea_cum_over_M0");
  a.ev = sum.number(r, "volumetric_strain");
  const CsvTable st = CsvTable::read(a.rec.state + "/triaxial/strength.csv");
  for (size_t k = 0; k < st.rows(); ++k) {
    const std::string label = st.text(k, "label");
    if (label.rfind("not eroded", 0) == 0) a.peak_ne = st.number(k, "peak_friction_angle_deg");
    else a.peak_last = st.number(k, "peak_friction_angle_deg"), a.last_label = label;
  }
  return a;
}

void run_ablation(const AnalyseJob& j) {
  if (j.out == "-") throw UsageError("analyse.what = ablation writes a CSV: give --out <folder>/ablation.csv");
  std::vector<AblationRow> rows;
  for (const auto& in : j.inputs) rows.push_back(ablation_row(in));
  const AblationRow& ref = rows.front();
  if (ref.status != "ok") throw InputError(ref.rec.path + ": the reference variant (the first input) failed: " + ref.rec.message);
  std::ostringstream o;
  for (const auto& a : rows) {
    o << csv_safe(a.rec.setting) << "," << cell(a.rec.seconds) << "," << cell(ref.rec.seconds - a.rec.seconds) << ","
      << a.status << "," << cell(a.me) << "," << cell(a.mea) << "," << cell(a.ev) << "," << cell(a.peak_ne) << ","
      << csv_safe(a.last_label) << "," << cell(a.peak_last) << "," << cell(a.me - ref.me) << "," << cell(a.mea - ref.mea)
      << "," << cell(a.ev - ref.ev) << "," << cell(a.peak_ne - ref.peak_ne) << "," << cell(a.peak_last - ref.peak_last)
      << "\n";
  }
  j.write("--out", j.out, o.str());
}

// --- report.md ----------------------------------------------------------------------------------

// A number cell of a summary shown with 3 significant digits ("-" if blank).
std::string short_number(const CsvTable& t, size_t r, const std::string& column) {
  if (t.blank(r, column)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", t.number(r, column));
  return buf;
}

void run_fidelity_report(const AnalyseJob& j) {
  if (j.out == "-") throw UsageError("analyse.what = fidelity_report writes report.md: give --out <folder>/report.md");
  std::ostringstream md;
  md << "# Fidelity: what each numerical knob costs and buys\n\n"
     << "Written by `analyse --set analyse.what=fidelity_report` from the knobs' summaries (`make fidelity`, "
     << "`pipelines/fidelity.mk`). Every case ran one tool (one thread) on the same base state; `seconds` is the "
     << "CPU time (user + system) of the whole tool process, which a case run beside another (make -j2) keeps, where "
     << "its wall time (`wall_seconds`) grows with the neighbour's share of the machine; records written before "
     << "session 13 carry only the wall time, and their `seconds` is that. The error of a case is measured "
     << "against the reference named in each "
     << "row; `within tolerance` compares it with the tolerance of the row. Failed settings are listed with the "
     << "reason the tool gave.\n\n"
     << "| knob | parameter | reference | tolerance | cheapest within tolerance | default | default's error, s | "
        "verdict | failed settings |\n|---|---|---|---|---|---|---|---|---|\n";
  std::ostringstream notes;
  for (const auto& in : j.inputs) {
    const CsvTable t = CsvTable::read(in);
    for (size_t r = 0; r < t.rows(); ++r) {
      const std::string knob = t.text(r, "knob");
      md << "| " << knob << " | `" << t.text(r, "parameter") << "` | " << t.text(r, "reference") << " ("
         << t.text(r, "reference_setting") << ") | " << short_number(t, r, "tolerance") << " " << t.text(r, "error_unit")
         << " | "
         << (t.blank(r, "cheapest_setting") ? "none"
                                             : t.text(r, "cheapest_setting") + " (" + short_number(t, r, "cheapest_seconds") + " s)")
         << " | " << t.text(r, "default_setting") << " | " << short_number(t, r, "default_error") << ", "
         << short_number(t, r, "default_seconds") << " s | " << t.text(r, "verdict") << " | "
         << (t.blank(r, "failed_settings") ? "none" : t.text(r, "failed_settings")) << " |\n";
      const std::string png = fs::path(in).filename().string();
      const std::string stem = png.substr(0, png.size() - std::string("_summary.csv").size());
      notes << "## " << knob << "\n\n![" << knob << "](" << stem << ".png)\n\nData: `" << stem << ".csv`. "
            << (t.blank(r, "note") ? "" : t.text(r, "note")) << "\n\n";
    }
  }
  write_text_atomic(j.out, md.str() + "\n" + notes.str());
}

}  // namespace

const std::vector<std::string>& fidelity_summary_columns() {
  static const std::vector<std::string> c = {
      "knob",         "parameter",        "reference",       "reference_setting", "tolerance",
      "error_unit",   "cheapest_setting", "cheapest_seconds", "cheapest_error",   "default_setting",
      "default_seconds", "default_error", "verdict",         "failed_settings",   "note"};
  return c;
}

AnalyseModule module_fidelity() {
  return {"fidelity",
          "one knob's cost against accuracy (pipelines/fidelity.mk): inputs are run records of "
          "pipelines/timed.sh (one per setting); the error of each case against analyse.reference (first, last "
          "or a record) by analyse.metric: triaxial (RMS over the reference's samples of |q/p - q/p_ref|; value = "
          "peak q/p; secondary = RMS |ev - ev_ref|), porosity (|n - n_ref|; secondary = |rattler share - ref|), "
          "fluid_force (||F - F_ref|| / ||F_ref|| over all particles by id; value = permeability; secondary = "
          "relative permeability error), detached (|M_d/M0 - ref|, on detach outputs), extraction (|M_e/M0 - ref| of "
          "one extraction, on transport outputs; value = M_e/M0; secondary = |M_d/M0 - ref|); drift_velocity = the "
          "detach stage's drift of the packing where the state has one (m/s); seconds = the case's CPU time (user + "
          "system, where the record has it; else its wall time), wall_seconds = its wall time; "
          "status ok or the failure (blow-up, no-convergence, degenerate, failed); the chart <stem>.png",
          {{"--out", {"setting", "seconds", "error", "status", "value", "secondary_error", "reference_setting", "drift_velocity",
                     "wall_seconds"},
            "one row per setting, in input order"},
           {"<stem>_summary.csv", fidelity_summary_columns(), "one row"},
           {"<stem>_chart_*.csv", {"seconds", "error", "label"}, "chart points (ok, failed, tolerance line)"}},
          run_fidelity};
}

AnalyseModule module_fidelity_rev() {
  return {"fidelity_rev",
          "the sample size N with seeds (the REV): inputs are run records whose state is a case folder with "
          "compress.h5, flow.h5, transport.h5 and triaxial.h5; per N the mean and sd over seeds of the peak "
          "friction angle, permeability, rattler share of the fines' mass and M_e/M0 of one extraction; error = "
          "the largest sd over its tolerance (1 deg, 10 % of the mean, 2.5 %, 2.5 %), so <= 1 holds all four",
          {{"--out",
            {"setting", "seeds", "seconds", "error", "status", "peak_phi_mean_deg", "peak_phi_sd_deg",
             "permeability_mean_m2", "permeability_sd_m2", "rattler_share_mean", "rattler_share_sd", "Me_over_M0_mean",
             "Me_over_M0_sd"},
            "one row per N"},
           {"<stem>_summary.csv", fidelity_summary_columns(), "one row"},
           {"<stem>_chart_*.csv", {"seconds", "error", "label"}, "chart points (ok, failed, tolerance line)"}},
          run_fidelity_rev};
}

AnalyseModule module_fidelity_map() {
  return {"fidelity_map",
          "a stability map of two knobs (issue 10 item 6): inputs are run records with settings <x>_<y>; per "
          "row y the reference is the case of smallest x that ran, the error by analyse.metric as for "
          "fidelity; each cell ok, inaccurate (ran, error above analyse.tolerance) or its failure; the map "
          "in <stem>.png (analyse.parameter = \"<x key> x <y key>\"); analyse.map_y = porosity takes y from "
          "each case's state instead (settings <x>_<label>)",
          {{"--out", {"x", "y", "setting", "seconds", "error", "status", "verdict", "reference_setting"}, "one row per case"},
           {"<stem>_summary.csv", fidelity_summary_columns(), "one row"},
           {"<stem>_map_*.csv", {"x", "y", "verdict"}, "map points (ok, inaccurate, failed)"}},
          run_fidelity_map};
}

AnalyseModule module_ablation() {
  return {"ablation",
          "the ablation table (pipelines/ablation.mk, issue 10 item 7): inputs are run records of whole "
          "experiments (suffusion + triaxial, one folder each), the first the full model; per variant its cost "
          "(seconds: the CPU time of all its tools, user + system, where the record has it; else the wall time), "
          "the saving against the first, the final M_e/M0, M_ea/M0 and volumetric strain of summary.csv, the peak "
          "friction angles of NE and of the last eroded sample tested, and each one's change against the first",
          {{"--out",
            {"variant", "seconds", "seconds_saved", "status", "Me_over_M0", "Mea_over_M0", "volumetric_strain",
             "NE_peak_deg", "last_sample", "last_peak_deg", "dMe_over_M0", "dMea_over_M0", "dvolumetric_strain",
             "dNE_peak_deg", "dlast_peak_deg"},
            "one row per variant, the full model first"}},
          run_ablation};
}

AnalyseModule module_fidelity_report() {
  return {"fidelity_report",
          "runs/fidelity/report.md from the knobs' <knob>_summary.csv (inputs): per knob the reference, the "
          "tolerance, the cheapest setting within it, the default with its error and cost, and the charts",
          {},
          run_fidelity_report};
}

}  // namespace suff
