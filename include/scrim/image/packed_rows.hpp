// Pixels packed `channels` floats a pixel (3: colour over an opaque background, alpha dropped; 4:
// RGBA) and their place in a full RGBA image: what a finished region looks like on its way to the
// display rank, whose final image is the receive buffer (a strided datatype lands RGB or RGBA in
// place there).
#pragma once

#include <cstdint>

#include "scrim/base/rect.hpp"
#include "scrim/image/image.hpp"

namespace scrim::image {

// The rows of `rect` of `out` (which must cover it) from `packed`: rect.area() pixels of
// `channels` floats, row after row. With 3 channels, alpha is left as it is.
void unpack_rows(const float* packed, int channels, const Rect& rect, Image& out);

// The first `words` floats of what a receive laid out as `channels` floats a pixel over the rows
// of `rect` of `image` (an RGBA image whose rect covers it), packed into `to`: a message shorter
// than the rect's pixels, read back out of the place it landed in.
void gather_words(const Image& image, const Rect& rect, int channels, int64_t words, float* to);

}  // namespace scrim::image
