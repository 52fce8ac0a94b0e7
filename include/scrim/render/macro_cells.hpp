// MacroCellGrid: the value range of each block of kCell³ voxels of a brick, for empty-space
// skipping. Cells are aligned to multiples of kCell in global voxel indices; cell c holds the
// samples whose position g has floor(g / kCell) == c, and its range covers every voxel that
// trilinear interpolation at those samples reads. Combined with a ClassificationTable it marks
// the cells whose samples are all transparent.
#pragma once

#include <cstdint>
#include <vector>

#include "scrim/base/box.hpp"
#include "scrim/render/classification.hpp"
#include "scrim/volume/volume.hpp"

namespace scrim::render {

class MacroCellGrid {
 public:
  static constexpr int kCell = 8;

  // Cells covering the sample box `owned` (global voxel coordinates) of `data`.
  MacroCellGrid(const volume::Volume& data, const Box3d& owned);

  // Marks each cell visible or not under `table`; returns how many are visible.
  int64_t classify(const ClassificationTable& table);
  int64_t cell_count() const { return count_.x * count_.y * count_.z; }

  // One int per cell, x fastest: nonzero = visible (ints, so that the SIMD marcher can gather them).
  const int* visibility() const { return visible_.data(); }
  const Vec3i& first() const { return first_; }  // global cell index of cell (0, 0, 0)
  const Vec3i& count() const { return count_; }
  bool visible(int64_t cx, int64_t cy, int64_t cz) const {
    return visible_[static_cast<std::size_t>(((cz - first_.z) * count_.y + (cy - first_.y)) * count_.x +
                                             (cx - first_.x))] != 0;
  }

 private:
  Vec3i first_, count_;
  std::vector<float> lo_, hi_;
  std::vector<int> visible_;
};

}  // namespace scrim::render
