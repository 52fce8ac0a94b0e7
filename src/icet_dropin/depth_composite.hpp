// Z-buffer compositing (ICET_COMPOSITE_MODE_Z_BUFFER): every pixel keeps the colour of the
// closest depth any rank drew there; a pixel with depth ≥ 1 was not drawn. On equal depths the
// rank latest in the composite order wins, as in IceT's radix-k. The choice is a minimum over
// (depth, position), which is order-independent, so it is exact whatever the grouping.
//
// Radix-k over horizontal strips of what the ranks cover: comm::RadixSchedule (IceT's factors,
// k = 8) groups the ranks each round; a group cuts its strip into k strips, each member receives
// its strip from the others — only the rows of their rects inside it — and keeps, pixel by
// pixel, the closest. The strips then travel to the display rank.
#pragma once

#include <mpi.h>

#include <cstddef>
#include <span>
#include <vector>

#include "image.hpp"
#include "scrim/base/rect.hpp"

namespace scrim::icet {

// One rank's pixels: dense over `rect` (tile coordinates), `color_bytes` of colour and one float
// of depth a pixel, rows of the rect one after the other.
struct DepthPart {
  Rect rect;
  std::size_t color_bytes = 0;
  std::vector<std::byte> color;
  std::vector<float> depth;
};

struct DepthStats {
  long long bytes_sent = 0;
  double merge_seconds = 0;
};

// Collective over `comm`. `order` lists the ranks (the composite order). On `display`, `out`
// (already shaped width × height in the right formats, colour and depth or either) receives the
// tile: the closest colour and its depth, and `background` (color_bytes bytes) with depth 1 where
// nobody drew. `out` is not touched elsewhere.
void depth_composite(MPI_Comm comm, const std::vector<int>& order, DepthPart mine, int width, int height, int display,
                     std::span<const std::byte> background, ImageBuffer* out, DepthStats& stats);

}  // namespace scrim::icet
