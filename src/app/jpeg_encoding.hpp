// JPEG through libjpeg-turbo, into memory: `scrim serve`'s reduced frames while the user drags
// (a fraction of a PNG's bytes and encode time; a still frame stays the exact PNG). Built only
// when CMake finds libjpeg (SCRIM_HAVE_JPEG); without it the drag frames are PNGs.
#pragma once

#include <string>

#include "scrim/image/image.hpp"

namespace scrim::app {

// Whether this build encodes JPEG.
bool jpeg_available();

// `image` over the opaque `background` as a baseline JPEG of `quality` (1..100, 4:2:0). Throws
// Error when libjpeg fails or this build has no JPEG.
std::string jpeg_bytes(const image::Image& image, image::Rgba background, int quality);

}  // namespace scrim::app
