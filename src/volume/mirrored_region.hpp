// Readers whose files store an axis in descending order (NRRD's negative space directions,
// NetCDF's descending coordinates such as latitude from north to south) present it ascending:
// grid index i on a flipped axis is the file's index n − 1 − i. A region is read as its mirror
// image in the file's order, then mirrored back.
#pragma once

#include <array>

#include "scrim/volume/volume.hpp"

namespace scrim::volume {

using AxisFlips = std::array<bool, 3>;

// `box` (grid indices) in the file's own index order, on a grid of `dims`.
Box3i file_order_box(const Box3i& box, const Vec3i& dims, const AxisFlips& flip);

// `file_data`, read for file_order_box(box), as the region `box` of `grid` in grid order.
Volume mirrored_region(const Volume& file_data, const Grid& grid, const Box3i& box, const AxisFlips& flip);

}  // namespace scrim::volume
