// Particle size distribution (core): a table of diameter (m) vs mass fraction passing, linear
// between rows, read from CSV (`diameter_m,passing`, header line, '#' comments; the columns named
// diameter_m and passing or fraction_finer are used when the header names them, so the output of
// `analyse --set analyse.what=psd` is a valid table). Sampling draws
// diameters by NUMBER so that the sample's mass distribution follows the table.
#pragma once
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace suff {

class Psd {
 public:
  Psd(std::vector<double> diameter, std::vector<double> passing, std::string origin = "psd");
  static Psd read_csv(const std::string& path);
  // Diameter below which the given mass fraction passes (e.g. 0.5 -> D50).
  double diameter_at(double passing) const;
  // Draw one diameter (by number) from u uniform in [0,1).
  double sample_by_number(double u) const;
  double min_diameter() const { return d_.front(); }
  double max_diameter() const { return d_.back(); }

 private:
  std::vector<double> d_, f_;
  std::vector<double> number_cdf_;  // cumulative number weight at each row (unnormalised)
};

// Deterministic uniform double in [0,1) from a 64-bit engine (independent of the standard library).
inline double uniform01(std::mt19937_64& g) { return (g() >> 11) * 0x1.0p-53; }

}  // namespace suff
