// Verlet candidate pairs in a periodic orthorhombic cell (dem layer). Binning with bins at least
// one cutoff wide, visiting every periodic image that can lie within the cutoff: with >= 3 bins
// along an axis the neighbouring bins (with their image shift); with fewer, every bin of that axis
// with every image shift in [-smax, smax]. Each pair (i < j, shift) is produced exactly once.
// O(N) for a fixed density. Positions must be wrapped in [0, L).
#pragma once
#include <cstdint>
#include <vector>

#include "cell.h"
#include "vec3.h"

namespace suff {

// A candidate pair: slots i1 < i2 and the image shift of 2 seen from 1 (branch = x2 + s L - x1).
struct PairKey {
  int32_t i1, i2;
  int8_t s[3];
  bool operator<(const PairKey& o) const {
    if (i1 != o.i1) return i1 < o.i1;
    if (i2 != o.i2) return i2 < o.i2;
    if (s[0] != o.s[0]) return s[0] < o.s[0];
    if (s[1] != o.s[1]) return s[1] < o.s[1];
    return s[2] < o.s[2];
  }
  bool operator==(const PairKey& o) const {
    return i1 == o.i1 && i2 == o.i2 && s[0] == o.s[0] && s[1] == o.s[1] && s[2] == o.s[2];
  }
};

// All pairs with |x2 + s L - x1| < R1 + R2 + skin (absolute skin, m), i1 < i2, sorted by PairKey.
// Self-images (i1 == i2) are never produced. `threads` <= 0: OpenMP default.
void find_candidate_pairs(const Cell& cell, const std::vector<Vec3>& position,
                          const std::vector<double>& radius, double skin, std::vector<PairKey>& out,
                          int threads = 1);

// Reference O(N^2) version (all images with |s| <= smax), for tests.
void find_candidate_pairs_brute_force(const Cell& cell, const std::vector<Vec3>& position,
                                      const std::vector<double>& radius, double skin,
                                      std::vector<PairKey>& out);

}  // namespace suff
