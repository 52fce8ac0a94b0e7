#include "scrim/volume/volume.hpp"

#include <cmath>
#include <limits>

#include "scrim/base/memory.hpp"

namespace scrim::volume {

Box3d Grid::world_bounds() const {
  Vec3d span = Vec3d(dims - Vec3i{1, 1, 1}) * spacing;
  return {origin, origin + span};
}

void validate(const Grid& grid, const std::string& source) {
  for (int a = 0; a < 3; ++a)
    if (grid.dims[a] <= 0)
      throw Error(cat(source, ": size ", grid.dims, " has a zero or negative axis; every size must be ",
                      "at least 1 (give X,Y,Z voxel counts)"));
  // Byte offsets are int64: the voxel count times the widest type (8 bytes) must fit.
  int64_t bytes = 8;
  for (int a = 0; a < 3; ++a)
    if (__builtin_mul_overflow(bytes, grid.dims[a], &bytes))
      throw Error(cat(source, ": size ", grid.dims, " has too many voxels to address with 64-bit ",
                      "offsets; check the sizes"));
  for (int a = 0; a < 3; ++a)
    if (!(grid.spacing[a] > 0) || !std::isfinite(grid.spacing[a]))
      throw Error(cat(source, ": spacing ", grid.spacing, " must be positive and finite on every axis"));
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(grid.origin[a]))
      throw Error(cat(source, ": origin ", grid.origin, " must be finite"));
}

uint64_t region_bytes(const Box3i& region, ScalarType type) {
  if (region.empty()) return 0;
  Vec3i n = region.size();
  uint64_t bytes = scalar_size(type);
  for (int a = 0; a < 3; ++a)
    if (__builtin_mul_overflow(bytes, static_cast<uint64_t>(n[a]), &bytes))
      throw Error(cat("a ", n.x, "×", n.y, "×", n.z, " volume does not fit in 64-bit memory"));
  return bytes;
}

Volume::Volume(const Grid& grid, ScalarType type, const Box3i& region)
    : grid_(grid), type_(type), region_(region) {
  uint64_t bytes = region_bytes(region, type);
  Vec3i n = region.size();
  require_memory(bytes, cat("a ", n.x, "×", n.y, "×", n.z, " ", scalar_name(type), " volume"),
                 "render it distributed (mpirun -np N scrim render ...: each rank loads only its brick)");
  // 16 bytes of padding: the SIMD marcher gathers 8-bit voxels 4 bytes at a time, reading up to
  // 3 bytes past the last voxel.
  bytes_ = AlignedBuffer<std::byte>(bytes + 16);
  byte_count_ = bytes;
}

double Volume::value(int64_t i, int64_t j, int64_t k) const {
  SCRIM_CHECK(region_.contains(Vec3i{i, j, k}));
  Vec3i n = extent();
  int64_t index = ((k - region_.lo.z) * n.y + (j - region_.lo.y)) * n.x + (i - region_.lo.x);
  return dispatch(type_, [&](auto t) { return static_cast<double>(data<decltype(t)>()[index]); });
}

ValueRange Volume::range() const {
  return dispatch(type_, [&](auto t) {
    using T = decltype(t);
    const T* v = data<T>();
    int64_t n = voxel_count();
    T lo = std::numeric_limits<T>::max(), hi = std::numeric_limits<T>::lowest();
    bool any = false;
    for (int64_t i = 0; i < n; ++i) {
      if constexpr (std::is_floating_point_v<T>)
        if (!std::isfinite(v[i])) continue;
      lo = v[i] < lo ? v[i] : lo;
      hi = v[i] > hi ? v[i] : hi;
      any = true;
    }
    return any ? ValueRange{static_cast<double>(lo), static_cast<double>(hi)} : ValueRange{};
  });
}

int64_t Volume::replace_non_finite(double replacement) {
  return dispatch(type_, [&](auto t) -> int64_t {
    using T = decltype(t);
    if constexpr (!std::is_floating_point_v<T>) {
      return 0;
    } else {
      T* v = data<T>();
      int64_t n = voxel_count(), count = 0;
      for (int64_t i = 0; i < n; ++i)
        if (!std::isfinite(v[i])) {
          v[i] = static_cast<T>(replacement);
          ++count;
        }
      return count;
    }
  });
}

}  // namespace scrim::volume
