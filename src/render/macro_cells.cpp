#include "scrim/render/macro_cells.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace scrim::render {

namespace {

int64_t floor_div(int64_t a, int64_t b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

}  // namespace

MacroCellGrid::MacroCellGrid(const volume::Volume& data, const Box3d& owned) {
  const Box3i& region = data.region();
  Vec3i last;
  for (int a = 0; a < 3; ++a) {
    // Samples of the owned box lie in cells floor(lo / kCell) .. floor(nextafter(hi) / kCell).
    first_[a] = floor_div(static_cast<int64_t>(std::floor(owned.lo[a])), kCell);
    last[a] = floor_div(static_cast<int64_t>(std::ceil(owned.hi[a])), kCell);
    count_[a] = std::max<int64_t>(0, last[a] - first_[a] + 1);
  }
  const std::size_t cells = static_cast<std::size_t>(count_.x * count_.y * count_.z);
  lo_.assign(cells, std::numeric_limits<float>::infinity());
  hi_.assign(cells, -std::numeric_limits<float>::infinity());
  if (cells == 0 || region.empty()) return;
  volume::dispatch(data.type(), [&](auto t) {
    using T = decltype(t);
    const T* v = data.data<T>();
    const Vec3i n = region.size();
    for (int64_t cz = 0; cz < count_.z; ++cz)
      for (int64_t cy = 0; cy < count_.y; ++cy)
        for (int64_t cx = 0; cx < count_.x; ++cx) {
          // Voxels [c·kCell, (c+1)·kCell] (inclusive: interpolation reads one past the cell).
          Vec3i c{cx + first_.x, cy + first_.y, cz + first_.z};
          Vec3i lo = max(c * int64_t{kCell}, region.lo);
          Vec3i hi = min((c + Vec3i{1, 1, 1}) * int64_t{kCell} + Vec3i{1, 1, 1}, region.hi);
          float mn = std::numeric_limits<float>::infinity(), mx = -mn;
          for (int64_t k = lo.z; k < hi.z; ++k)
            for (int64_t j = lo.y; j < hi.y; ++j) {
              const T* row = v + ((k - region.lo.z) * n.y + (j - region.lo.y)) * n.x - region.lo.x;
              for (int64_t i = lo.x; i < hi.x; ++i) {
                float s = static_cast<float>(row[i]);
                mn = std::min(mn, s);
                mx = std::max(mx, s);
              }
            }
          std::size_t index = static_cast<std::size_t>((cz * count_.y + cy) * count_.x + cx);
          lo_[index] = mn;
          hi_[index] = mx;
        }
  });
}

std::vector<int> MacroCellGrid::classify(const ClassificationTable& table) const {
  std::vector<int> visible(lo_.size());
  for (std::size_t i = 0; i < visible.size(); ++i) visible[i] = lo_[i] <= hi_[i] && table.visible(lo_[i], hi_[i]);
  return visible;
}

}  // namespace scrim::render
