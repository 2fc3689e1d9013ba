// The cubic lattices of the flow benchmarks on ordered arrays (bench_conductance, bench_degenerate):
// the sphere centres of one cubic cell, shifted by a quarter step so that nothing sits on the cell
// boundary, and the radius at which nearest neighbours touch.
#pragma once
#include <cmath>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "csv_table.h"
#include "errors.h"
#include "vec3.h"

namespace suff {

struct CubicLattice {
  std::string name;
  std::vector<Vec3> basis;  // in units of the lattice step
  double touching;          // radius at which nearest neighbours touch, in units of the step
};

inline const std::vector<CubicLattice>& cubic_lattices() {
  static const std::vector<CubicLattice> all = {
      {"sc", {{0.5, 0.5, 0.5}}, 0.5},
      {"bcc", {{0.25, 0.25, 0.25}, {0.75, 0.75, 0.75}}, std::sqrt(3.0) / 4},
      {"fcc", {{0.25, 0.25, 0.25}, {0.75, 0.75, 0.25}, {0.75, 0.25, 0.75}, {0.25, 0.75, 0.75}}, std::sqrt(2.0) / 4},
  };
  return all;
}

// The lattice of that name; InputError naming origin (a table) for any other.
inline const CubicLattice& cubic_lattice(const std::string& name, const std::string& origin) {
  for (const CubicLattice& l : cubic_lattices())
    if (l.name == name) return l;
  throw InputError(origin + ": arrangement must be sc, bcc or fcc, not '" + name + "'");
}

// One row of a table of exact Stokes drags of cubic arrays (data/stokes_sc_arrays.csv,
// data/stokes_cubic_arrays_lbm.csv): F = 6 pi mu a K U per sphere, U superficial.
struct CubicDragRow {
  std::string lattice;  // sc, bcc or fcc (a table without the column `arrangement`: sc)
  double solid_fraction, K;
};

// The rows of such a table, '#' comment lines skipped, rows whose `status` is not "ok" skipped;
// only: the arrangements kept, as ",bcc,fcc," ("" = all).
inline std::vector<CubicDragRow> read_cubic_drag_table(const std::string& path, const std::string& only = "") {
  std::ifstream f(path);
  if (!f) throw InputError(path + ": cannot read");
  std::string line, text;
  while (std::getline(f, line))
    if (!line.empty() && line[0] != '#') text += line + "\n";
  const CsvTable t = CsvTable::parse(text, path);
  std::vector<CubicDragRow> rows;
  for (size_t r = 0; r < t.rows(); ++r) {
    if (t.has("status") && t.text(r, "status") != "ok") continue;
    const std::string lattice = t.has("arrangement") ? t.text(r, "arrangement") : "sc";
    if (!only.empty() && only.find("," + lattice + ",") == std::string::npos) continue;
    cubic_lattice(lattice, path);  // an unknown arrangement is an error naming the table
    rows.push_back({lattice, t.number(r, "solid_fraction"), t.number(r, "K")});
  }
  return rows;
}

// Sphere radius of a cubic array of `spheres_per_cell` spheres per cell of `step` at solid fraction phi.
inline double cubic_array_radius(double step, double phi, size_t spheres_per_cell) {
  return step * std::cbrt(3 * phi / (4 * M_PI * spheres_per_cell));
}

// Its permeability from the drag coefficient K: k = 2 a^2 / (9 phi K).
inline double cubic_array_permeability(double a, double phi, double K) { return 2 * a * a / (9 * phi * K); }

// cells^3 cubic cells of `step` (m) with the basis's spheres of radius a; jitter: every centre
// moved at random (seed 7) by up to 1e-6 of the step, and every radius shrunk by 4e-6 of the step
// so that touching spheres only touch (the same array without the lattice's degeneracy).
inline void cubic_array(const std::vector<Vec3>& basis, int cells, double step, double a, bool jitter,
                        std::vector<Vec3>& x, std::vector<double>& r) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1e-6 * step, 1e-6 * step);
  for (int i = 0; i < cells; ++i)
    for (int j = 0; j < cells; ++j)
      for (int k = 0; k < cells; ++k)
        for (const Vec3& b : basis) {
          Vec3 p((i + b[0]) * step, (j + b[1]) * step, (k + b[2]) * step);
          if (jitter) p += Vec3(u(rng), u(rng), u(rng));
          x.push_back(p);
          r.push_back(jitter ? a - 4e-6 * step : a);
        }
}

}  // namespace suff
