// Copying a box of voxels between buffers that hold other boxes of one grid (x fastest).
#pragma once

#include <cstddef>
#include <cstring>

#include "scrim/base/box.hpp"

namespace scrim::app {

// Copies the voxels of `box` from a buffer holding `from` into one holding `to`.
inline void copy_box(const std::byte* src, const Box3i& from, std::byte* dst, const Box3i& to, const Box3i& box,
                     std::size_t voxel_bytes) {
  if (box.empty()) return;
  const Vec3i fs = from.size(), ts = to.size();
  const std::size_t row = static_cast<std::size_t>(box.hi.x - box.lo.x) * voxel_bytes;
  for (int64_t z = box.lo.z; z < box.hi.z; ++z)
    for (int64_t y = box.lo.y; y < box.hi.y; ++y) {
      const int64_t s = ((z - from.lo.z) * fs.y + (y - from.lo.y)) * fs.x + (box.lo.x - from.lo.x);
      const int64_t d = ((z - to.lo.z) * ts.y + (y - to.lo.y)) * ts.x + (box.lo.x - to.lo.x);
      std::memcpy(dst + static_cast<std::size_t>(d) * voxel_bytes, src + static_cast<std::size_t>(s) * voxel_bytes,
                  row);
    }
}

}  // namespace scrim::app
