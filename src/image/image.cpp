#include "scrim/image/image.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "scrim/base/error.hpp"
#include "scrim/base/simulation.hpp"

namespace scrim::image {

Image::Image(int width, int height, Rect active, Uninitialised)
    : width_(width), height_(height), rect_(intersect(active, Rect{0, 0, width, height})) {
  if (width < 0 || height < 0)
    throw Error(cat("image size ", width, "x", height, " is negative; give a positive size"));
  pixels_ = AlignedBuffer<float>(static_cast<std::size_t>(4 * rect_.area()), AlignedBuffer<float>::Pixels{});
}

Image::Image(int width, int height, Rect active, AlignedBuffer<float> pixels)
    : width_(width), height_(height), rect_(intersect(active, Rect{0, 0, width, height})), pixels_(std::move(pixels)) {
  SCRIM_CHECK(rect_ == active && pixels_.size() >= static_cast<std::size_t>(4 * rect_.area()));
}

Image::Image(int width, int height, Rect active)
    : Image(width, height, active, Uninitialised{}) {
  // Simulation: every rank's pixels share one block of memory whose values mean nothing, and
  // writing gigabytes of it (8192² images) cost most of a simulation's wall time.
  if (!sim::timing_only()) pixels_.fill(0.0f);
}

Rgba Image::at(int x, int y) const {
  if (!rect_.contains(x, y)) return {};
  const float* p = row(y) + 4 * (x - rect_.x0);
  return {p[0], p[1], p[2], p[3]};
}

Image Image::expanded() const {
  Image full(width_, height_);
  for (int y = rect_.y0; y < rect_.y1; ++y)
    std::memcpy(full.row(y) + 4 * rect_.x0, row(y), sizeof(float) * 4 * rect_.width());
  return full;
}

Image Image::cropped(const Rect& r, int threads) const {
  SCRIM_CHECK(intersect(r, rect_) == r);
  Image out(width_, height_, r, Uninitialised{});
  const int t = threads > 0 ? threads : omp_get_max_threads();
#pragma omp parallel for num_threads(t) schedule(static) if (r.area() > (1 << 16))
  for (int y = r.y0; y < r.y1; ++y)
    std::memcpy(out.row(y), row(y) + 4 * (r.x0 - rect_.x0), sizeof(float) * 4 * r.width());
  return out;
}

float max_abs_difference(const Image& a, const Image& b) {
  SCRIM_CHECK_EQ(a.width(), b.width());
  SCRIM_CHECK_EQ(a.height(), b.height());
  Rect r = bounding(a.rect(), b.rect());
  float worst = 0;
  for (int y = r.y0; y < r.y1; ++y)
    for (int x = r.x0; x < r.x1; ++x) {
      Rgba p = a.at(x, y), q = b.at(x, y);
      float d = std::max({std::fabs(p.r - q.r), std::fabs(p.g - q.g), std::fabs(p.b - q.b),
                          std::fabs(p.a - q.a)});
      if (!(d <= worst)) worst = d;  // NaN counts as the worst difference
    }
  return worst;
}

}  // namespace scrim::image
