// Accuracy of the pore-conductance model on random arrays of equal spheres (issue 10 item 4, second
// part): the PFV permeability against the lattice-Boltzmann fit of van der Hoef, Beetstra & Kuipers
// (J. Fluid Mech. 528, 2005, 233-254) for random monodisperse arrays,
//   F(phi) = 10 phi / (1 - phi)^2 + (1 - phi)^2 (1 + 1.5 sqrt(phi)),
// F the drag on a sphere (without the part of the mean pressure gradient, -V_p grad p) over
// 3 pi mu d U, U the superficial velocity. The force balance of the fluid, n F_d = (1 - phi) |grad p|,
// with Darcy's |grad p| = mu U / k, gives
//   k = (1 - phi) d^2 / (18 phi F(phi))
// (the Carman-Kozeny k = d^2 (1 - phi)^3 / (180 phi^2) where the first term dominates, and the
// isolated sphere, k = d^2 / (18 phi), where phi -> 0).
//
// Two kinds of random arrays, N spheres of one diameter in a periodic cube:
//  - random sequential addition (`pack`) at solid fractions 0.10-0.35 (no contacts; RSA jams at 0.38);
//  - the same packs compressed to 100 kPa (`compress`, moments off) at several compaction frictions:
//    touching spheres at phi 0.57-0.64, the range of the experiments' soils.
// The fit was made on hard-sphere configurations at phi <= 0.6 (the paper's range); the compressed
// arrays are frictional packings, so above 0.6 the row compares with an extrapolation of the fit.
//
// Usage: bench_random_arrays [--n 1000] [--seed 1] [--orifice beta] [--model m] [--out random_arrays.csv]
//   (--orifice: flow.orifice_weight, the conductance model; 0 by default, the paper's; --model:
//   flow.conductance_model, hydraulic_radius (default), orifice (needs --orifice > 0) or constriction)
//   writes one row per array and <out stem>.png (k_PFV / k_fit against the solid fraction).
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "analyse_registry.h"  // csv_safe
#include "dem.h"
#include "errors.h"
#include "flow_solver.h"
#include "plot.h"
#include "random_arrays.h"
#include "stage_compress.h"
#include "stage_pack.h"
#include "tool.h"

using namespace suff;

namespace {


struct Row {
  std::string kind;
  double setting = 0, phi = 0, k_pfv = 0, k_fit = 0, seconds = 0;
  std::string status = "ok";
};

}  // namespace

int main(int argc, char** argv) {
  int64_t n = 1000, seed = 1;
  double orifice = 0;
  std::string model = "hydraulic_radius";
  std::string out = "random_arrays.csv";
  for (int i = 1; i < argc; ++i) {
    const std::string s = argv[i];
    if (s == "--n" && i + 1 < argc) n = std::atoll(argv[++i]);
    else if (s == "--seed" && i + 1 < argc) seed = std::atoll(argv[++i]);
    else if (s == "--out" && i + 1 < argc) out = argv[++i];
    else if (s == "--orifice" && i + 1 < argc) orifice = std::atof(argv[++i]);
    else if (s == "--model" && i + 1 < argc) model = argv[++i];
    else {
      std::fprintf(stderr, "usage: bench_random_arrays [--n N] [--seed s] [--orifice beta] [--model m] [--out CSV]\n");
      return 2;
    }
  }
  if (n < 200) {
    std::fprintf(stderr, "bench_random_arrays: --n must be at least 200\n");
    return 2;
  }
  const double d = 1e-3;  // sphere diameter (m)
  const std::string psd =
      (std::filesystem::temp_directory_path() / ("suff_mono_psd_" + std::to_string(::getpid()) + ".csv")).string();
  write_monosized_psd(psd, d);  // one diameter, to 1e-9

  try {
    std::vector<Row> rows;
    auto measure = [&](Row r, const State& s) {
      r.phi = 1 - s.compute_porosity();
      r.k_fit = vdh_permeability(r.phi, d);
      FlowParams fp;
      fp.gradient = 1;
      fp.orifice_weight = orifice;
      fp.conductance_model = model;
      const auto t0 = std::chrono::steady_clock::now();
      try {
        r.k_pfv = solve_flow(s.particles.position, s.particles.radius, s.cell.edges, fp).permeability;
      } catch (const Error& e) {
        r.status = std::string("failed: ") + e.what();
      }
      r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::fprintf(stderr, "%s %g: phi %.4f, k_pfv / k_fit %.3f (%.2f s)\n", r.kind.c_str(), r.setting, r.phi,
                   r.k_pfv / r.k_fit, r.seconds);
      rows.push_back(r);
    };
    random_arrays(n, seed, psd, {0.10, 0.20, 0.30, 0.35}, [&](const std::string& kind, double setting, const State& s) {
      Row r;
      r.kind = kind;
      r.setting = setting;
      measure(r, s);
    });
    std::filesystem::remove(psd);
    std::ostringstream o;
    o.precision(10);
    o << "arrangement,setting,solid_fraction,porosity,F_vdh,k_fit_m2,k_pfv_m2,ratio,seconds,status\n";
    std::string rsa = "solid_fraction,ratio\n", comp = rsa, band = "solid_fraction,ratio\n";
    for (const auto& r : rows) {
      o << r.kind << "," << r.setting << "," << r.phi << "," << 1 - r.phi << "," << vdh_drag(r.phi) << "," << r.k_fit << ",";
      if (r.status == "ok") o << r.k_pfv << "," << r.k_pfv / r.k_fit;
      else o << ",";
      o << "," << r.seconds << "," << csv_safe(r.status) << "\n";
      if (r.status == "ok") (r.kind == "rsa" ? rsa : comp) += std::to_string(r.phi) + "," + std::to_string(r.k_pfv / r.k_fit) + "\n";
    }
    write_text_atomic(out, o.str());
    std::printf("%s", o.str().c_str());
    const std::string stem = stem_of(out);
    write_text_atomic(stem + "_rsa.csv", rsa);
    write_text_atomic(stem + "_compressed.csv", comp);
    write_text_atomic(stem + "_lo.csv", "solid_fraction,ratio\n0.05,0.9\n0.66,0.9\n");
    write_text_atomic(stem + "_hi.csv", "solid_fraction,ratio\n0.05,1.1\n0.66,1.1\n");
    plot_png(stem + ".png",
             {"PFV permeability of random arrays of equal spheres against the fit of van der Hoef et al. (2005)",
              "solid fraction (-)", "k_PFV / k_fit (-)", false, true,
              {{stem + "_rsa.csv", "solid_fraction", "ratio", "random sequential addition (no contacts)", "linespoints"},
               {stem + "_compressed.csv", "solid_fraction", "ratio", "compressed to 100 kPa (touching)", "linespoints"},
               {stem + "_lo.csv", "solid_fraction", "ratio", "fit -10 %", "lines dt 2 lc rgb '#888888'"},
               {stem + "_hi.csv", "solid_fraction", "ratio", "fit +10 %", "lines dt 2 lc rgb '#888888'"}}});
  } catch (const Error& e) {
    std::filesystem::remove(psd);
    std::fprintf(stderr, "bench_random_arrays: %s\n", e.what());
    return static_cast<int>(e.code);
  }
  return 0;
}
