// A rank's part of a tile in IceT's own pixel formats, for radix_composite (8-bit blending and
// z-buffer compositing), and the composited tile back into IceT's image.
#pragma once

#include <IceT.h>

#include <cstddef>
#include <span>
#include <vector>

#include "compositing.hpp"
#include "radix_composite.hpp"

namespace scrim::icet {

// RGBA bytes over the bounding rect of the pixels whose alpha is not 0; pixels of alpha 0 become
// transparent black (IceT drops them when it compresses).
Part ubyte_part(const TilePart& part, BufferPool& pool);
// Colour (color_bytes) then depth a pixel, over the bounding rect of the pixels drawn (depth < 1).
Part depth_part(const TilePart& part, std::size_t color_bytes, BufferPool& pool);

// `out` shaped for the blended tile (RGBA bytes, width × height), for radix_composite to receive
// the final strips into in place.
TileOut ubyte_tile(ImageBuffer& out, int width, int height, IceTEnum depth_format);
// The blended tile, its final strips (`strips`: their rects) in `out` already: transparent black
// where none reaches; with `background`, the true background goes under it all in IceT's 8-bit
// arithmetic. A depth buffer, if asked for, holds 1.
void finish_ubyte_tile(const std::vector<Part>& strips, ImageBuffer& out, const float* background);
// The z-buffer tile from its final strips into `out` (already shaped): the colour and depth of
// every pixel drawn, and `background` (colour bytes) with depth 1 where nobody drew.
void depth_tile_to_image(const std::vector<Part>& strips, std::size_t color_bytes, std::span<const std::byte> background,
                         ImageBuffer& out);

}  // namespace scrim::icet
