// Volume: scalars on a uniform grid. Grid points are nodes (as in VTK): voxel (i,j,k) sits at
// origin + (i,j,k)·spacing, so a dataset of dims n spans [origin, origin + (n−1)·spacing].
//
// A Volume holds the voxels of an index box `region` of its dataset's grid: the whole dataset,
// or one brick plus its ghost layer. Indices are always those of the whole dataset.
#pragma once

#include <cstddef>
#include <span>
#include <string>

#include "scrim/base/aligned_buffer.hpp"
#include "scrim/base/box.hpp"
#include "scrim/volume/scalar_type.hpp"

namespace scrim::volume {

// Geometry of a whole dataset.
struct Grid {
  Vec3i dims{0, 0, 0};
  Vec3d spacing{1, 1, 1};
  Vec3d origin{0, 0, 0};

  int64_t voxel_count() const { return dims.x * dims.y * dims.z; }
  Box3i index_box() const { return {{0, 0, 0}, dims}; }
  // The world box the grid spans: [origin, origin + (dims − 1)·spacing].
  Box3d world_bounds() const;
  Vec3d world(const Vec3d& index) const { return origin + index * spacing; }
  Vec3d index(const Vec3d& world) const { return (world - origin) / spacing; }
};

// Checks dims, spacing and origin; throws Error naming `source` and the bad field.
void validate(const Grid& grid, const std::string& source);

struct ValueRange {
  double lo = 0, hi = 0;
};

class Volume {
 public:
  Volume() = default;
  // Allocates (uninitialised) voxels for `region`, after checking that memory allows it.
  Volume(const Grid& grid, ScalarType type, const Box3i& region);

  const Grid& grid() const { return grid_; }
  ScalarType type() const { return type_; }
  const Box3i& region() const { return region_; }
  Vec3i extent() const { return region_.size(); }
  int64_t voxel_count() const { return voxel_count_of(region_); }
  std::size_t byte_count() const { return byte_count_; }

  std::span<std::byte> bytes() { return {bytes_.data(), byte_count_}; }
  std::span<const std::byte> bytes() const { return {bytes_.data(), byte_count_}; }
  template <typename T>
  T* data() { return reinterpret_cast<T*>(bytes_.data()); }
  template <typename T>
  const T* data() const { return reinterpret_cast<const T*>(bytes_.data()); }

  // The voxel at global index (i, j, k), which must lie in the region. Slow; for tests and tools.
  double value(int64_t i, int64_t j, int64_t k) const;

  // Range of the finite values held (NaN/Inf skipped); {0, 0} when none is finite.
  ValueRange range() const;
  // Replaces NaN and ±Inf by `replacement`; returns how many were replaced (0 for integer types).
  int64_t replace_non_finite(double replacement);

 private:
  static int64_t voxel_count_of(const Box3i& b) { return scrim::voxel_count(b); }
  Grid grid_;
  ScalarType type_ = ScalarType::UInt8;
  Box3i region_;
  AlignedBuffer<std::byte> bytes_;
  std::size_t byte_count_ = 0;
};

// Bytes a region of `type` takes, throwing Error when the count overflows 64 bits.
uint64_t region_bytes(const Box3i& region, ScalarType type);

}  // namespace scrim::volume
