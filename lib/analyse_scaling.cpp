// analyse.what = scaling (`make bench-scaling`, tests/bench/run_scaling.sh): how the wall time and the
// peak memory of every stage grow with the number of particles. Input: one CSV of measurements
// (columns stage, particles, wall_seconds, peak_kib; one row per stage run, any order). Output: one
// row per stage with the least-squares slopes of log(time) and log(memory) against log(N), the
// time and memory at the largest N and the marginal memory per particle between the two largest
// N (the process's fixed part, libraries and buffers, cancels there); one curve file per stage,
// and two log-log plots (<stem>_time.png, <stem>_memory.png).
#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "analyse_registry.h"
#include "csv_table.h"
#include "errors.h"

namespace suff {

namespace {

struct Point {
  double n, seconds, kib;
};

// Least-squares slope of log y against log x (needs two distinct x).
double log_slope(const std::vector<Point>& v, double Point::*y) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (const auto& p : v) {
    const double lx = std::log(p.n), ly = std::log(p.*y);
    sx += lx;
    sy += ly;
    sxx += lx * lx;
    sxy += lx * ly;
  }
  const double m = static_cast<double>(v.size());
  return (m * sxy - sx * sy) / (m * sxx - sx * sx);
}

void run_scaling(const AnalyseJob& j) {
  require_one_input(j, "a CSV of measurements (stage, particles, wall_seconds, peak_kib)");
  const CsvTable t = CsvTable::read(j.inputs[0]);
  std::vector<std::string> order;  // stages in order of first appearance
  std::map<std::string, std::vector<Point>> by_stage;
  for (size_t r = 0; r < t.rows(); ++r) {
    const std::string stage = t.text(r, "stage");
    const Point p{t.number(r, "particles"), t.number(r, "wall_seconds"), t.number(r, "peak_kib")};
    if (!(p.n >= 1) || !(p.seconds > 0) || !(p.kib > 0))
      throw InputError(t.origin() + ": row " + std::to_string(r + 1) + " (" + stage +
                       "): particles must be >= 1, wall_seconds and peak_kib > 0");
    if (!by_stage.count(stage)) order.push_back(stage);
    by_stage[stage].push_back(p);
  }
  if (order.empty()) throw InputError(t.origin() + ": no measurements");
  std::ostringstream o;
  o.precision(6);
  for (size_t k = 0; k < order.size(); ++k) {
    auto& v = by_stage[order[k]];
    std::sort(v.begin(), v.end(), [](const Point& a, const Point& b) { return a.n < b.n; });
    const bool fit = v.size() >= 2 && v.front().n < v.back().n;
    const Point& last = v.back();
    o << csv_safe(order[k]) << "," << v.front().n << "," << last.n << "," << v.size() << ",";
    if (fit) o << log_slope(v, &Point::seconds) << "," << log_slope(v, &Point::kib);
    else o << ",";
    o << "," << last.seconds << "," << last.kib / 1024.0 << ",";
    if (fit) {
      const Point& prev = v[v.size() - 2];
      o << (last.kib - prev.kib) * 1024.0 / (last.n - prev.n);
    }
    o << "\n";
    std::ostringstream c;
    c.precision(10);
    for (const auto& p : v) c << p.n << "," << p.seconds << "," << p.kib / 1024.0 << "\n";
    j.write("<stem>_curve<k>.csv", curve_file(j.stem, k), c.str());
  }
  j.write("--out", j.out, o.str());
  if (!j.plotting()) return;
  PlotSpec time{"Wall time of each stage against the number of particles", "particles N", "wall time (s)", true,
                true, {}};
  PlotSpec mem{"Peak memory of each stage against the number of particles", "particles N",
               "peak resident memory (MiB)", true, true, {}};
  time.pad = mem.pad = true;
  for (size_t k = 0; k < order.size(); ++k) {
    time.series.push_back(j.series("<stem>_curve<k>.csv", curve_file(j.stem, k), "particles", "wall_seconds", order[k],
                                   "linespoints"));
    mem.series.push_back(
        j.series("<stem>_curve<k>.csv", curve_file(j.stem, k), "particles", "peak_mib", order[k], "linespoints"));
  }
  plot_png(j.stem + "_time.png", time);
  plot_png(j.stem + "_memory.png", mem);
}

}  // namespace

AnalyseModule module_scaling() {
  return {"scaling",
          "growth of cost with the sample (make bench-scaling): input one CSV of measurements (stage, particles, "
          "wall_seconds, peak_kib); one row per stage with the log-log slopes of time and memory against N, and plots "
          "<stem>_time.png and <stem>_memory.png on log-log axes",
          {{"--out",
            {"stage", "n_min", "n_max", "points", "time_slope", "memory_slope", "seconds_at_n_max", "peak_mib_at_n_max",
             "marginal_bytes_per_particle"},
            "one row per stage, in order of first appearance; slopes and the marginal memory blank with one N"},
           {"<stem>_curve<k>.csv", {"particles", "wall_seconds", "peak_mib"}, "stage k's measurements by N"}},
          run_scaling};
}

}  // namespace suff
