#include "neighbor_list.h"

#include <omp.h>

#include <algorithm>
#include <cmath>

namespace suff {

namespace {

struct AxisVisit {
  int bin;
  int shift;
};

int max_shift(double cutoff, double L) { return 1 + static_cast<int>(std::floor(cutoff / L)); }

}  // namespace

void find_candidate_pairs(const Cell& cell, const std::vector<Vec3>& position,
                          const std::vector<double>& radius, double skin, std::vector<PairKey>& out,
                          int threads) {
  out.clear();
  const size_t n = position.size();
  if (n < 1) return;
  double rmax = 0;
  for (double r : radius) rmax = std::max(rmax, r);
  const double cutoff = 2 * rmax + skin;
  const Vec3 L = cell.edges;

  int nb[3];
  double inv_bin[3];
  for (int a = 0; a < 3; ++a) {
    nb[a] = std::max(1, static_cast<int>(std::floor(L[a] / cutoff)));
    nb[a] = std::min(nb[a], 1 << 10);
    inv_bin[a] = nb[a] / L[a];
  }
  // Per axis, for each bin coordinate, the (bin, shift) combinations to visit.
  std::vector<std::vector<AxisVisit>> visit[3];
  for (int a = 0; a < 3; ++a) {
    visit[a].resize(nb[a]);
    for (int b = 0; b < nb[a]; ++b) {
      auto& v = visit[a][b];
      if (nb[a] >= 3) {
        for (int d = -1; d <= 1; ++d) {
          int bb = b + d, s = 0;
          if (bb < 0) { bb += nb[a]; s = -1; }
          if (bb >= nb[a]) { bb -= nb[a]; s = 1; }
          v.push_back({bb, s});
        }
      } else {
        const int smax = max_shift(cutoff, L[a]);
        for (int k = 0; k < nb[a]; ++k)
          for (int s = -smax; s <= smax; ++s) v.push_back({k, s});
      }
    }
  }
  // Bin the particles (counting sort, CSR).
  const size_t nbins = static_cast<size_t>(nb[0]) * nb[1] * nb[2];
  std::vector<int32_t> bin_of(n);
  std::vector<int32_t> start(nbins + 1, 0);
  std::vector<int> coord(3 * n);
  for (size_t i = 0; i < n; ++i) {
    int c[3];
    for (int a = 0; a < 3; ++a) {
      int b = static_cast<int>(position[i][a] * inv_bin[a]);
      c[a] = std::min(std::max(b, 0), nb[a] - 1);
      coord[3 * i + a] = c[a];
    }
    bin_of[i] = (c[2] * nb[1] + c[1]) * nb[0] + c[0];
    start[bin_of[i] + 1]++;
  }
  for (size_t b = 0; b < nbins; ++b) start[b + 1] += start[b];
  std::vector<int32_t> fill(start.begin(), start.end() - 1), members(n);
  std::vector<Vec3> mpos(n);
  std::vector<double> mrad(n);
  for (size_t i = 0; i < n; ++i) {
    int32_t k = fill[bin_of[i]]++;
    members[k] = static_cast<int32_t>(i);
  }
  for (size_t k = 0; k < n; ++k) { mpos[k] = position[members[k]]; mrad[k] = radius[members[k]]; }

  const int nt = threads > 0 ? threads : omp_get_max_threads();
  std::vector<std::vector<PairKey>> local(nt);
#pragma omp parallel num_threads(nt)
  {
    auto& mine = local[omp_get_thread_num()];
#pragma omp for schedule(static)
    for (long li = 0; li < static_cast<long>(n); ++li) {
      const size_t i = static_cast<size_t>(li);
      const Vec3 xi = position[i];
      const double ri = radius[i] + skin;
      const int* ci = &coord[3 * i];
      for (const AxisVisit& vz : visit[2][ci[2]]) {
        const double oz = vz.shift * L[2] - xi[2];
        for (const AxisVisit& vy : visit[1][ci[1]]) {
          const double oy = vy.shift * L[1] - xi[1];
          for (const AxisVisit& vx : visit[0][ci[0]]) {
            const double ox = vx.shift * L[0] - xi[0];
            const size_t b = (static_cast<size_t>(vz.bin) * nb[1] + vy.bin) * nb[0] + vx.bin;
            for (int32_t k = start[b]; k < start[b + 1]; ++k) {
              const int32_t j = members[k];
              if (j <= static_cast<int32_t>(i)) continue;
              const double dx = mpos[k][0] + ox, dy = mpos[k][1] + oy, dz = mpos[k][2] + oz;
              const double rc = ri + mrad[k];
              if (dx * dx + dy * dy + dz * dz < rc * rc) {
                PairKey p;
                p.i1 = static_cast<int32_t>(i);
                p.i2 = j;
                p.s[0] = static_cast<int8_t>(vx.shift);
                p.s[1] = static_cast<int8_t>(vy.shift);
                p.s[2] = static_cast<int8_t>(vz.shift);
                mine.push_back(p);
              }
            }
          }
        }
      }
    }
  }
  size_t total = 0;
  for (auto& v : local) total += v.size();
  out.reserve(total);
  for (auto& v : local) out.insert(out.end(), v.begin(), v.end());
  std::sort(out.begin(), out.end());
}

void find_candidate_pairs_brute_force(const Cell& cell, const std::vector<Vec3>& position,
                                      const std::vector<double>& radius, double skin,
                                      std::vector<PairKey>& out) {
  out.clear();
  const size_t n = position.size();
  double rmax = 0;
  for (double r : radius) rmax = std::max(rmax, r);
  const double cutoff = 2 * rmax + skin;
  int smax[3];
  for (int a = 0; a < 3; ++a) smax[a] = max_shift(cutoff, cell.edges[a]);
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j)
      for (int sx = -smax[0]; sx <= smax[0]; ++sx)
        for (int sy = -smax[1]; sy <= smax[1]; ++sy)
          for (int sz = -smax[2]; sz <= smax[2]; ++sz) {
            Vec3 d = position[j] - position[i] +
                     Vec3(sx * cell.edges[0], sy * cell.edges[1], sz * cell.edges[2]);
            const double rc = radius[i] + radius[j] + skin;
            if (d.squaredNorm() < rc * rc) {
              PairKey p;
              p.i1 = static_cast<int32_t>(i);
              p.i2 = static_cast<int32_t>(j);
              p.s[0] = static_cast<int8_t>(sx);
              p.s[1] = static_cast<int8_t>(sy);
              p.s[2] = static_cast<int8_t>(sz);
              out.push_back(p);
            }
          }
  std::sort(out.begin(), out.end());
}

}  // namespace suff
