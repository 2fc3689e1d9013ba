// Accuracy of the pore-conductance model (issue 10 item 4): the PFV permeability of simple cubic
// arrays of spheres against the exact Stokes values (data/stokes_sc_arrays.csv: Zick & Homsy's drag
// coefficient K, k = 2 a^2 / (9 phi K)), from dilute arrays to touching spheres. Each array is solved
// as it is (a lattice: every cube's eight centres are co-spherical, the triangulation's worst case) and
// with the centres moved at random by 1e-6 of the lattice step (the same array, no degeneracy), which
// must give the same permeability.
// A table with a column `arrangement` (sc, bcc, fcc; e.g. data/stokes_cubic_arrays_lbm.csv, our own
// lattice Boltzmann values, tests/bench/stokes_lbm.cpp) builds that lattice: BCC 2 spheres per cubic
// cell at (0,0,0) and (1/2,1/2,1/2) of the step, FCC 4 at (0,0,0), (1/2,1/2,0), (1/2,0,1/2),
// (0,1/2,1/2), all shifted by a quarter step (tests/bench/cubic_lattices.h, shared with
// bench_degenerate) so that nothing sits on the cell boundary; a is then step cbrt(3 phi / (4 pi m)) with m spheres per cell. No such column:
// simple cubic, one sphere at the centre of each cell. Rows with a column `status` other than "ok"
// are skipped.
//
// Usage: bench_conductance [--table data/stokes_sc_arrays.csv [--lattices sc,bcc,fcc]]... [--cells n] [--orifice beta] [--model m]
//                          [--out conductance.csv]
//   (--table may be given several times: the rows of all tables; --lattices keeps only those
//   arrangements of the table just named, e.g. the LBM table's BCC and FCC beside Zick & Homsy's SC;
//   --orifice: flow.orifice_weight; 0 by default, the paper's model;
//   --model: flow.conductance_model: hydraulic_radius (default; with --orifice > 0 the orifice applies),
//   orifice (needs --orifice > 0) or constriction (lib/MODEL.md §3.5, session 15))
//   writes one row per solid fraction and arrangement (<lattice>_lattice, <lattice>_jittered), and
//   <out stem>.png (ratio against solid fraction, one series per lattice and arrangement).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "csv_table.h"
#include "cubic_lattices.h"
#include "errors.h"
#include "flow_solver.h"
#include "plot.h"
#include "analyse_registry.h"  // csv_safe
#include "tool.h"

using namespace suff;

namespace {

struct Case {
  std::string lattice;
  double phi, K, a, k_exact, k_pfv = 0, seconds = 0;
  bool jitter;
  std::string status = "ok";
};

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> tables, only;  // only[t]: the arrangements kept from table t ("" = all)
  std::string out = "conductance.csv";
  int cells = 3;
  double orifice = 0;
  std::string model = "hydraulic_radius";
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    if (s == "--table" && i + 1 < argc) {
      tables.push_back(argv[++i]);
      only.push_back("");
    } else if (s == "--lattices" && i + 1 < argc && !tables.empty()) only.back() = "," + std::string(argv[++i]) + ",";
    else if (s == "--cells" && i + 1 < argc) cells = std::atoi(argv[++i]);
    else if (s == "--out" && i + 1 < argc) out = argv[++i];
    else if (s == "--orifice" && i + 1 < argc) orifice = std::atof(argv[++i]);
    else if (s == "--model" && i + 1 < argc) model = argv[++i];
    else {
      std::fprintf(stderr, "usage: bench_conductance [--table CSV [--lattices sc,bcc,fcc]]... [--cells n] [--orifice beta] [--model m] "
                           "[--out CSV]\n");
      return 2;
    }
  }
  if (cells < 2) {
    std::fprintf(stderr, "bench_conductance: --cells must be at least 2\n");
    return 2;
  }
  if (tables.empty()) {
    tables.push_back("data/stokes_sc_arrays.csv");
    only.push_back("");
  }
  try {
    const double step = 1e-3;  // lattice step (m)
    std::vector<Case> cases;
    std::vector<std::string> lattices;  // in order of appearance
    for (size_t ti = 0; ti < tables.size(); ++ti) {
      for (const CubicDragRow& row : read_cubic_drag_table(tables[ti], only[ti])) {
        const std::string& lattice = row.lattice;
        const std::vector<Vec3>& basis = cubic_lattice(lattice, tables[ti]).basis;
        if (std::find(lattices.begin(), lattices.end(), lattice) == lattices.end()) lattices.push_back(lattice);
        for (bool jitter : {false, true}) {
          Case c;
          c.lattice = lattice;
          c.phi = row.solid_fraction;
          c.K = row.K;
          c.a = cubic_array_radius(step, c.phi, basis.size());
          c.k_exact = cubic_array_permeability(c.a, c.phi, c.K);
          c.jitter = jitter;
          std::vector<Vec3> x;
          std::vector<double> rad;
          cubic_array(basis, cells, step, c.a, jitter, x, rad);
          FlowParams fp;
          fp.gradient = 1;
          fp.solver = "cholmod";
          fp.orifice_weight = orifice;
          fp.conductance_model = model;
          const auto t0 = std::chrono::steady_clock::now();
          try {
            const FlowResult res = solve_flow(x, rad, Vec3(cells * step, cells * step, cells * step), fp);
            c.k_pfv = res.permeability;
          } catch (const Error& e) {
            c.status = std::string("failed: ") + e.what();
          }
          c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          cases.push_back(c);
        }
      }
    }
    std::ostringstream o;
    o.precision(10);
    o << "arrangement,solid_fraction,porosity,K_exact,k_exact_m2,k_pfv_m2,ratio,seconds,status\n";
    for (const auto& c : cases) {
      o << c.lattice << (c.jitter ? "_jittered" : "_lattice") << "," << c.phi << "," << 1 - c.phi << "," << c.K << "," << c.k_exact
        << ",";
      if (c.status == "ok") o << c.k_pfv << "," << c.k_pfv / c.k_exact;
      else o << ",";
      o << "," << c.seconds << "," << csv_safe(c.status) << "\n";
    }
    write_text_atomic(out, o.str());
    std::printf("%s", o.str().c_str());
    const std::string stem = stem_of(out);
    // one file per lattice and arrangement for the plot (simple cubic alone: the file names, title and
    // legend of before)
    const bool sc_only = lattices.size() == 1 && lattices[0] == "sc";
    std::vector<PlotSeries> series;
    for (const auto& lattice : lattices) {
      std::string lat = "solid_fraction,ratio\n", jit = lat;
      for (const auto& c : cases)
        if (c.status == "ok" && c.lattice == lattice)
          (c.jitter ? jit : lat) += std::to_string(c.phi) + "," + std::to_string(c.k_pfv / c.k_exact) + "\n";
      const std::string prefix = sc_only ? stem + "_" : stem + "_" + lattice + "_";
      write_text_atomic(prefix + "lattice.csv", lat);
      write_text_atomic(prefix + "jittered.csv", jit);
      const std::string name = sc_only ? "" : lattice + " ";
      series.push_back({prefix + "lattice.csv", "solid_fraction", "ratio", name + "lattice (co-spherical)", "linespoints"});
      series.push_back({prefix + "jittered.csv", "solid_fraction", "ratio", name + "centres moved by 1e-6", "points pt 6 ps 2"});
    }
    write_text_atomic(stem + "_exact.csv", sc_only ? "solid_fraction,ratio\n0,1\n0.55,1\n" : "solid_fraction,ratio\n0,1\n0.75,1\n");
    series.push_back({stem + "_exact.csv", "solid_fraction", "ratio", "exact", "lines dt 2 lc rgb '#888888'"});
    plot_png(stem + ".png", {sc_only ? "PFV permeability of simple cubic arrays against the exact Stokes value (Zick & Homsy)"
                                     : "PFV permeability of cubic arrays of spheres against the exact Stokes value",
                             "solid fraction (-)", "k_PFV / k_exact (-)", false, true, series});
  } catch (const Error& e) {
    std::fprintf(stderr, "bench_conductance: %s\n", e.what());
    return static_cast<int>(e.code);
  }
  return 0;
}
