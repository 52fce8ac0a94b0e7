// Brute-force visibility for the partition tests: where a camera ray enters a box.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "scrim/base/box.hpp"
#include "scrim/scene/camera.hpp"

namespace scrim::testing {

// Where the ray enters `b` (a world box), or +∞ when it misses it. Touching a box in a single
// point or along a face it only grazes says nothing about order.
inline double ray_entry(const scene::Ray& r, const Box3d& b) {
  double lo = r.t_min, hi = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (std::fabs(r.direction[a]) < 1e-15) {
      if (r.origin[a] < b.lo[a] || r.origin[a] > b.hi[a]) return INFINITY;
      continue;
    }
    double t1 = (b.lo[a] - r.origin[a]) / r.direction[a], t2 = (b.hi[a] - r.origin[a]) / r.direction[a];
    if (t1 > t2) std::swap(t1, t2);
    lo = std::max(lo, t1);
    hi = std::min(hi, t2);
  }
  return hi - lo > 1e-6 ? lo : INFINITY;
}

}  // namespace scrim::testing
