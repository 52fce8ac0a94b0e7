// Rect: a half-open pixel rectangle [x0, x1) × [y0, y1) in image coordinates (row 0 = top).
#pragma once

#include <algorithm>
#include <cstdint>
#include <ostream>

namespace scrim {

struct Rect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;

  constexpr int width() const { return x1 > x0 ? x1 - x0 : 0; }
  constexpr int height() const { return y1 > y0 ? y1 - y0 : 0; }
  constexpr bool empty() const { return width() == 0 || height() == 0; }
  constexpr int64_t area() const { return int64_t{width()} * height(); }
  constexpr bool contains(int x, int y) const { return x0 <= x && x < x1 && y0 <= y && y < y1; }
  constexpr bool operator==(const Rect&) const = default;
};

constexpr Rect intersect(const Rect& a, const Rect& b) {
  Rect r{std::max(a.x0, b.x0), std::max(a.y0, b.y0), std::min(a.x1, b.x1), std::min(a.y1, b.y1)};
  return r.empty() ? Rect{} : r;
}

// Smallest rect holding both (an empty rect holds nothing).
constexpr Rect bounding(const Rect& a, const Rect& b) {
  if (a.empty()) return b.empty() ? Rect{} : b;
  if (b.empty()) return a;
  return {std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1), std::max(a.y1, b.y1)};
}

inline std::ostream& operator<<(std::ostream& out, const Rect& r) {
  return out << '[' << r.x0 << ',' << r.x1 << ")x[" << r.y0 << ',' << r.y1 << ')';
}

}  // namespace scrim
