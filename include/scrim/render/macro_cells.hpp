// MacroCellGrid: the value range of each block of kCell³ voxels of a brick, for empty-space
// skipping. Cells are aligned to multiples of kCell in global voxel indices; cell c holds the
// samples whose position g has floor(g / kCell) == c, and its range covers every voxel that
// trilinear interpolation at those samples reads. The ranges depend only on the voxels (built
// once per brick); classify() turns them, for one transfer function, into the visibility of
// each cell: invisible cells' samples all classify to exactly zero opacity.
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

  // One int per cell, x fastest: nonzero where some sample of the cell can be visible under
  // `table` (ints, so that the SIMD marcher can gather them).
  std::vector<int> classify(const ClassificationTable& table) const;
  int64_t cell_count() const { return count_.x * count_.y * count_.z; }

  const Vec3i& first() const { return first_; }  // global cell index of cell (0, 0, 0)
  const Vec3i& count() const { return count_; }

 private:
  Vec3i first_, count_;
  std::vector<float> lo_, hi_;
};

}  // namespace scrim::render
