// How two images' pixels combine, one image in front of the other, with IceT's arithmetic:
//
//   8-bit over (ICET_COMPOSITE_MODE_BLEND, RGBA_UBYTE), IceT's integer blend, truncating:
//       out = ⌊back · (255 − α_front) / 255⌋ + front        (each of r, g, b, a)
//   closest depth (ICET_COMPOSITE_MODE_Z_BUFFER): the back pixel wins when it was drawn
//       (depth < 1) and lies no farther than the front one — on equal depths the back one, as IceT.
//
// A pixel is colour bytes (4, 16 or 12, or none) then, for depth, one float.
#pragma once

#include <cstddef>
#include <cstdint>

namespace scrim::icet {

struct MergeRule {
  std::size_t pixel_bytes = 0;
  // Pixels nobody drew: transparent black, or (for depth) depth 1.
  void (*clear)(std::byte* pixels, int64_t n, std::size_t pixel_bytes) = nullptr;
  // front[i] = front[i] ⊕ back[i], for n pixels (the result where the front image is stored).
  void (*into_front)(std::byte* front, const std::byte* back, int64_t n, std::size_t pixel_bytes) = nullptr;
  // back[i] = front[i] ⊕ back[i] (the result where the back image is stored).
  void (*into_back)(const std::byte* front, std::byte* back, int64_t n, std::size_t pixel_bytes) = nullptr;
};

MergeRule over_ubyte();
// The 8-bit blend of one RGBA pixel (r in the low byte of the word), for tests and callers.
uint32_t over_ubyte_pixel(uint32_t front, uint32_t back);
MergeRule closest_depth(std::size_t color_bytes);

}  // namespace scrim::icet
