// The random arrays of equal spheres of the conductance benchmarks (bench_random_arrays,
// explore_conductance): random sequential addition at the given solid fractions, then the pack at
// 0.3 compressed to the servo's goal at contact frictions of 0, 5, 10, 20 and 30 degrees, moments
// off during compaction (touching spheres at phi 0.56-0.64).
#pragma once
#include <cmath>
#include <cstdint>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "dem.h"
#include "errors.h"
#include "stage_compress.h"
#include "stage_pack.h"
#include "state.h"

namespace suff {

// The lattice-Boltzmann fit of van der Hoef, Beetstra & Kuipers (2005) for random arrays of equal
// spheres: the drag F(phi), and the permeability k = (1 - phi) d^2 / (18 phi F) it gives.
inline double vdh_drag(double phi) {
  return 10 * phi / ((1 - phi) * (1 - phi)) + (1 - phi) * (1 - phi) * (1 + 1.5 * std::sqrt(phi));
}
inline double vdh_permeability(double phi, double d) { return (1 - phi) * d * d / (18 * phi * vdh_drag(phi)); }

// A PSD file of one diameter d (to 1e-9), for run_pack.
inline void write_monosized_psd(const std::string& path, double d) {
  std::ofstream f(path);
  f << "diameter_m,passing\n" << d << ",0\n" << d * (1 + 1e-9) << ",1\n";
  if (!f) throw InputError(path + ": cannot write");
}

// each(kind, setting, state): kind "rsa" with its solid fraction, or "compressed" with its friction.
inline void random_arrays(int64_t n, int64_t seed, const std::string& psd, const std::vector<double>& rsa_fractions,
                          const std::function<void(const std::string&, double, const State&)>& each) {
  PackParams pp;
  pp.count = n;
  pp.seed = seed;
  pp.psd = psd;
  pp.max_attempts = 1000000;
  DemParams dem;
  for (double sf : rsa_fractions) {
    pp.solid_fraction = sf;
    each("rsa", sf, run_pack(pp, dem.density));
  }
  pp.solid_fraction = 0.3;
  const State loose = run_pack(pp, dem.density);
  ServoParams servo;
  CompressParams cp;
  cp.compaction_moments = false;
  for (double cf : {0.0, 5.0, 10.0, 20.0, 30.0}) {
    State s = loose;
    cp.compaction_friction = cf;
    run_compress(s, dem, servo, cp, 1);
    each("compressed", cf, s);
  }
}

}  // namespace suff
