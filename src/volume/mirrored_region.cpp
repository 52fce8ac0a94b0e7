#include "mirrored_region.hpp"

#include <cstring>

namespace scrim::volume {

Box3i file_order_box(const Box3i& box, const Vec3i& dims, const AxisFlips& flip) {
  Box3i file_box = box;
  for (int a = 0; a < 3; ++a)
    if (flip[static_cast<std::size_t>(a)] && !box.empty()) {
      file_box.lo[a] = dims[a] - box.hi[a];
      file_box.hi[a] = dims[a] - box.lo[a];
    }
  return file_box;
}

Volume mirrored_region(const Volume& file_data, const Grid& grid, const Box3i& box, const AxisFlips& flip) {
  Volume out(grid, file_data.type(), box);
  const Vec3i n = box.size();
  const std::size_t es = scalar_size(file_data.type());
  for (int64_t k = 0; k < n.z; ++k)
    for (int64_t j = 0; j < n.y; ++j)
      for (int64_t i = 0; i < n.x; ++i) {
        const int64_t si = flip[0] ? n.x - 1 - i : i;
        const int64_t sj = flip[1] ? n.y - 1 - j : j;
        const int64_t sk = flip[2] ? n.z - 1 - k : k;
        std::memcpy(out.bytes().data() + ((k * n.y + j) * n.x + i) * es,
                    file_data.bytes().data() + ((sk * n.y + sj) * n.x + si) * es, es);
      }
  return out;
}

}  // namespace scrim::volume
