// Writing pixels that no blend produces: filling with one value, zeroing what a piece does not
// reach, copying a rect. Like the blend kernels, they write nothing in the simulation's
// timing-only mode, whose pixels are shared garbage.
#pragma once

#include <vector>

#include "scrim/base/rect.hpp"
#include "scrim/image/image.hpp"

namespace scrim::image {

// Every pixel of `image` inside `rect` (within the image's rect) set to `value`.
void fill_rect(Image& image, const Rect& rect, Rgba value);
// Every pixel of `image` outside `piece` transparent.
void zero_outside(Image& image, const Rect& piece);
// The same for the image's rows [first_row, end_row) only.
void zero_outside(Image& image, const Rect& piece, int first_row, int end_row);
// The pixels of `src` inside `rect` into `dst` (both rects must hold it).
void copy_rect(Image& dst, const Image& src, const Rect& rect);
// Every pixel of the full-screen `image` that no rect of `covered` reaches set to `value`. The
// rects must not share rows (final strips, or rects inside them); throws InternalError if they do.
void fill_uncovered(Image& image, std::vector<Rect> covered, Rgba value);

}  // namespace scrim::image
