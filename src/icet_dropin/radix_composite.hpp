// Radix-k on IceT's own pixels, for what scrim's float32 compositors cannot do as IceT does:
// 8-bit blending with IceT's truncation, and z-buffer compositing (merge_rules.hpp).
//
// comm::RadixSchedule with IceT's factors (k = 8: one round up to 8 ranks, as IceT's radix-kr)
// groups the ranks each round; a group cuts its strip of the tile (all of it at first, as IceT
// does) into k strips, and each member receives its strip from the others — only the rows of
// their rects inside it, behind a header that says which (so no rank waits for a collective to
// learn what the others drew). The k
// pieces of a strip combine as IceT's radix-k combines them, in a binary tree over the group's
// order: (0 1) (2 3) …, then (0–1 2–3) …, a piece without a partner moving up a level. Up to 8
// ranks that is IceT's order of blending for every pixel, so the 8-bit result is IceT's to the bit;
// the closest-depth rule is order-independent anyway. The strips then travel to the display rank.
#pragma once

#include <mpi.h>

#include <cstddef>
#include <vector>

#include "merge_rules.hpp"
#include "scrim/base/aligned_buffer.hpp"
#include "scrim/base/rect.hpp"

namespace scrim::icet {

// Buffers kept from frame to frame: a frame needs buffers of the sizes the last one needed, and
// fresh pages from the kernel (zeroed for us) cost as much as the compositing.
class BufferPool {
 public:
  AlignedBuffer<std::byte> take(std::size_t bytes);
  void give(AlignedBuffer<std::byte> buffer);

 private:
  std::vector<AlignedBuffer<std::byte>> free_;
};

// One rank's pixels of a tile: pixel_bytes a pixel, dense over `rect` (tile coordinates), rows
// one after the other, in a buffer that may be larger.
struct Part {
  Rect rect;
  AlignedBuffer<std::byte> pixels;
  std::byte* at(int x, int y, std::size_t pixel_bytes) {
    return pixels.data() + static_cast<std::size_t>(int64_t{y - rect.y0} * rect.width() + (x - rect.x0)) * pixel_bytes;
  }
  const std::byte* at(int x, int y, std::size_t pixel_bytes) const {
    return pixels.data() + static_cast<std::size_t>(int64_t{y - rect.y0} * rect.width() + (x - rect.x0)) * pixel_bytes;
  }
};
Part make_part(BufferPool& pool, const Rect& rect, std::size_t pixel_bytes);

struct RadixStats {
  long long bytes_sent = 0;
  double merge_seconds = 0;
  double collect_seconds = 0;  // the strips' way to the display
};

// Where the display may have the final strips received in place: rows of `width` pixels (of
// the rule's pixel_bytes), `height` rows — the tile. Null pixels: they come back as parts.
struct TileOut {
  std::byte* pixels = nullptr;
  int width = 0;
};

// Collective over `comm`; `order` lists the ranks front to back (the composite order), `height`
// is the tile's. Returns, on `display`, every participant's final strip (no row of the tile is in
// two; a pixel none of them covers was drawn by nobody) — with `out` given, only their rects,
// their pixels being in `out` already — and nothing elsewhere. Give the parts back to `pool`.
std::vector<Part> radix_composite(MPI_Comm comm, const std::vector<int>& order, Part mine, int height, int display,
                                  const MergeRule& rule, BufferPool& pool, RadixStats& stats, TileOut out = {});

}  // namespace scrim::icet
