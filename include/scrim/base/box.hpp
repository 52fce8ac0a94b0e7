// Axis-aligned boxes. Box3<T> is half-open, [lo, hi): a point p is inside when lo <= p < hi on
// every axis. Bricks that share a face therefore never both own a point on it.
#pragma once

#include <ostream>

#include "scrim/base/vec.hpp"

namespace scrim {

template <typename T>
struct Box3 {
  Vec3<T> lo, hi;

  constexpr bool empty() const { return !(lo.x < hi.x && lo.y < hi.y && lo.z < hi.z); }
  constexpr Vec3<T> size() const { return hi - lo; }
  constexpr bool contains(const Vec3<T>& p) const {
    return lo.x <= p.x && p.x < hi.x && lo.y <= p.y && p.y < hi.y && lo.z <= p.z && p.z < hi.z;
  }
  constexpr bool contains(const Box3& b) const {
    return lo.x <= b.lo.x && lo.y <= b.lo.y && lo.z <= b.lo.z && b.hi.x <= hi.x &&
           b.hi.y <= hi.y && b.hi.z <= hi.z;
  }
  constexpr bool operator==(const Box3&) const = default;
  // Corner i: bit 0 picks x from hi, bit 1 y, bit 2 z.
  constexpr Vec3<T> corner(int i) const {
    return {(i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z};
  }
};

template <typename T>
constexpr Box3<T> intersect(const Box3<T>& a, const Box3<T>& b) {
  return {max(a.lo, b.lo), min(a.hi, b.hi)};
}

template <typename T>
std::ostream& operator<<(std::ostream& out, const Box3<T>& b) {
  return out << '[' << b.lo << " .. " << b.hi << ')';
}

using Box3d = Box3<double>;
using Box3i = Box3<int64_t>;

// Voxel count of an index box (0 when empty).
inline int64_t voxel_count(const Box3i& b) {
  return b.empty() ? 0 : (b.hi.x - b.lo.x) * (b.hi.y - b.lo.y) * (b.hi.z - b.lo.z);
}

}  // namespace scrim
