// Each facet of the periodic triangulation once (lib/periodic_facets.h).
#include "periodic_facets.h"

namespace suff {
namespace {

bool lex_positive(const Int3& s) {
  for (int d = 0; d < 3; ++d)
    if (s[d] != 0) return s[d] > 0;
  return false;
}

}  // namespace

bool is_owned_facet(const PeriodicTriangulation& tri, int t, int f) {
  const PeriodicTet& T = tri.tets[t];
  int j = T.neighbour[f];
  return j > t || (j == t && lex_positive(T.neighbour_shift[f]));
}

std::vector<std::pair<int, int>> owned_facets(const PeriodicTriangulation& tri) {
  const int nt = static_cast<int>(tri.tets.size());
  std::vector<std::pair<int, int>> owned;
  owned.reserve(static_cast<size_t>(nt) * 2 + 8);
  for (int t = 0; t < nt; ++t)
    for (int f = 0; f < 4; ++f)
      if (is_owned_facet(tri, t, f)) owned.emplace_back(t, f);
  return owned;
}

}  // namespace suff
