// Between IceT's pixels and scrim's: a rank's part of a tile becomes a scrim image (premultiplied
// RGBA float32, only its active rect stored), and the composited tile becomes IceT's image again.
//
// IceT blends 8-bit colour in integers, truncating at every blend:
//   out = ⌊back · (255 − α_front) / 255⌋ + front
// scrim composites exactly in float (ubyte v as v/255) and then takes ⌊255·x + 1/512⌋ once. Where
// two layers meet, IceT's single truncation is exactly that floor, so the bytes are IceT's to the
// bit; with three layers they differ by at most 1; with more, IceT's truncations add up (its
// image gets darker than the exact composite by up to about one unit per layer beyond two).
#pragma once

#include <IceT.h>

#include <algorithm>
#include <optional>

#include "compositing.hpp"
#include "scrim/image/image.hpp"

namespace scrim::icet {

// The part as a scrim image of the tile's size (width × height). Pixels whose alpha is 0 count
// as empty, as IceT drops them when it compresses. The rect is the bounding rect of the active
// pixels, or `fixed` when given (it must hold the part's target).
image::Image to_scrim_image(const TilePart& part, IceTEnum color_format, int width, int height,
                            const std::optional<Rect>& fixed = std::nullopt);

// The composited tile into `out` (reshaped to the tile in `color_format` / `depth_format`; a
// depth buffer in blend mode holds 1, IceT's "meaningless" depth). With `background`, the
// composite is put over it first, as ICET_CORRECT_COLORED_BACKGROUND does.
void from_scrim_image(const image::Image& composited, ImageBuffer& out, IceTEnum color_format, IceTEnum depth_format,
                      const float* background);

// ⌊255·x + 1/512⌋, clamped to a byte: the quantisation above.
inline IceTUByte to_byte(float x) {
  const float v = std::min(std::max(x * 255.0f + (1.0f / 512.0f), 0.0f), 255.0f);  // vectorises
  return static_cast<IceTUByte>(static_cast<int>(v));
}

}  // namespace scrim::icet
