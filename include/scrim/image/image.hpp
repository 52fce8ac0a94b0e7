// Image: premultiplied RGBA float32 pixels of a width × height screen, stored only inside the
// active Rect; every pixel outside it is transparent (0,0,0,0). A full image has the whole
// screen as its rect; a brick's partial image has the rect its brick projects to.
#pragma once

#include <span>

#include "scrim/base/aligned_buffer.hpp"
#include "scrim/base/rect.hpp"

namespace scrim::image {

using scrim::Rect;

struct Rgba {
  float r = 0, g = 0, b = 0, a = 0;
  bool operator==(const Rgba&) const = default;
};

class Image {
 public:
  Image() = default;
  // All pixels of `active` set transparent. `active` is clipped to the screen.
  Image(int width, int height, Rect active);
  Image(int width, int height) : Image(width, height, Rect{0, 0, width, height}) {}

  // Same, pixels left uninitialised for callers that overwrite every one (renderers, blends).
  struct Uninitialised {};
  Image(int width, int height, Rect active, Uninitialised);
  // Over `pixels`, which holds at least 4 floats for every pixel of `active` (a received piece).
  Image(int width, int height, Rect active, AlignedBuffer<float> pixels);

  int width() const { return width_; }
  int height() const { return height_; }
  const Rect& rect() const { return rect_; }
  Rect full_rect() const { return {0, 0, width_, height_}; }

  // The pixel at screen (x, y); transparent outside the rect.
  Rgba at(int x, int y) const;
  // Floats of row y of the rect (4 per pixel, starting at x0); y must lie in the rect.
  float* row(int y) { return pixels_.data() + 4 * int64_t{y - rect_.y0} * rect_.width(); }
  const float* row(int y) const { return pixels_.data() + 4 * int64_t{y - rect_.y0} * rect_.width(); }
  std::span<float> floats() { return pixels_.span(); }
  std::span<const float> floats() const { return pixels_.span(); }
  int64_t pixel_count() const { return rect_.area(); }

  // This image over the whole screen (rect = screen), transparent outside the old rect.
  Image expanded() const;
  // The part of this image inside `rect` (which must lie in its rect), copied by `threads`
  // threads (0: the OpenMP default).
  Image cropped(const Rect& rect, int threads = 0) const;

 private:
  int width_ = 0, height_ = 0;
  Rect rect_;
  AlignedBuffer<float> pixels_;
};

// Largest |a − b| over every channel of every screen pixel; the screens must match in size.
float max_abs_difference(const Image& a, const Image& b);

}  // namespace scrim::image
