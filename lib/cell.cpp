#include "cell.h"

#include <cmath>

namespace suff {

Vec3 Cell::wrap(const Vec3& x, Int3* shift) const {
  Vec3 w;
  Int3 s;
  for (int a = 0; a < 3; ++a) {
    double f = std::floor(x[a] / edges[a]);
    w[a] = x[a] - f * edges[a];
    // Round-off can give w == L exactly; fold it back to 0.
    if (w[a] >= edges[a]) { w[a] -= edges[a]; f += 1; }
    if (w[a] < 0) { w[a] = 0; }
    s[a] = static_cast<int>(f);
  }
  if (shift) *shift = s;
  return w;
}

Vec3 Cell::minimum_image(const Vec3& d, Int3* shift) const {
  Vec3 r;
  Int3 s;
  for (int a = 0; a < 3; ++a) {
    double f = std::round(d[a] / edges[a]);
    r[a] = d[a] - f * edges[a];
    s[a] = -static_cast<int>(f);
  }
  if (shift) *shift = s;
  return r;
}

double Cell::volumetric_strain() const {
  return 1.0 - edges.prod() / reference_edges.prod();
}

}  // namespace suff
