// A small compressed sample for the unit tests (pack + compress through the library, like the
// tools), made once per (count, seed) in each test binary: compression is the slow part.
#pragma once
#include <map>
#include <utility>

#include "dem.h"
#include "stage_compress.h"
#include "stage_pack.h"

namespace suff::testing {

// The material of the test samples: the default experiment's rolling friction.
inline DemParams test_dem() {
  DemParams d;
  d.rolling_friction = 0.025;
  return d;
}

inline const State& compressed_sample(int64_t count, int64_t seed) {
  static std::map<std::pair<int64_t, int64_t>, State> cache;
  auto key = std::make_pair(count, seed);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  PackParams pk;
  pk.count = count;
  pk.seed = seed;
  pk.psd = "data/psd_default.csv";
  const DemParams dem = test_dem();
  State s = run_pack(pk, dem.density);
  CompressParams cp;
  cp.compaction_friction = 18;
  run_compress(s, dem, ServoParams(), cp, 1);
  return cache.emplace(key, std::move(s)).first->second;
}

}  // namespace suff::testing
