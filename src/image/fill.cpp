#include "scrim/image/fill.hpp"

#include <algorithm>

#include "scrim/base/error.hpp"
#include "scrim/base/simulation.hpp"

namespace scrim::image {

void fill_rect(Image& image, const Rect& rect, Rgba value) {
  if (sim::timing_only()) return;  // simulation: shared garbage pixels, nothing to write
  const float v[4] = {value.r, value.g, value.b, value.a};
  for (int y = rect.y0; y < rect.y1; ++y)
    for (float *p = image.row(y) + 4 * (rect.x0 - image.rect().x0), *end = p + 4 * rect.width(); p < end; p += 4)
      std::copy_n(v, 4, p);
}

void zero_outside(Image& image, const Rect& piece) {
  if (sim::timing_only()) return;  // simulation: shared garbage pixels, nothing to write
  const Rect& r = image.rect();
  for (int y = r.y0; y < r.y1; ++y) {
    float* row = image.row(y);
    if (y < piece.y0 || y >= piece.y1 || piece.empty()) {
      std::fill_n(row, 4 * r.width(), 0.0f);
      continue;
    }
    std::fill_n(row, 4 * (piece.x0 - r.x0), 0.0f);
    std::fill_n(row + 4 * (piece.x1 - r.x0), 4 * (r.x1 - piece.x1), 0.0f);
  }
}

void copy_rect(Image& dst, const Image& src, const Rect& rect) {
  if (sim::timing_only()) return;  // simulation: shared garbage pixels, nothing to write
  for (int y = rect.y0; y < rect.y1; ++y)
    std::copy_n(src.row(y) + 4 * (rect.x0 - src.rect().x0), 4 * rect.width(), dst.row(y) + 4 * (rect.x0 - dst.rect().x0));
}

void fill_uncovered(Image& image, std::vector<Rect> covered, Rgba value) {
  std::erase_if(covered, [](const Rect& r) { return r.empty(); });
  std::sort(covered.begin(), covered.end(), [](const Rect& a, const Rect& b) { return a.y0 < b.y0; });
  for (std::size_t i = 1; i < covered.size(); ++i)
    if (covered[i].y0 < covered[i - 1].y1)
      throw InternalError(cat("fill_uncovered: rects ", covered[i - 1], " and ", covered[i], " share rows"));
  if (sim::timing_only()) return;  // simulation: shared garbage pixels, nothing to write
  const float v[4] = {value.r, value.g, value.b, value.a};
  auto fill = [&](float* from, float* to) {
    for (float* p = from; p < to; p += 4) std::copy_n(v, 4, p);
  };
  std::size_t next = 0;
  for (int y = 0; y < image.height(); ++y) {
    while (next < covered.size() && covered[next].y1 <= y) ++next;
    float* row = image.row(y);
    const bool in = next < covered.size() && covered[next].y0 <= y;
    const int x0 = in ? covered[next].x0 : image.width(), x1 = in ? covered[next].x1 : image.width();
    fill(row, row + 4 * x0);
    fill(row + 4 * x1, row + 4 * image.width());
  }
}

}  // namespace scrim::image
