#include "scrim/image/fill.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include "scrim/base/error.hpp"
#include "scrim/base/simulation.hpp"

namespace scrim::image {

namespace {

// n pixels of `value` from p on, four pixels a store (a pixel a store, as std::copy_n of four
// floats compiles, is several times slower).
void fill_pixels(float* p, int64_t n, const float value[4]) {
  float four[16];
  for (int i = 0; i < 16; ++i) four[i] = value[i % 4];
  int64_t i = 0;
  for (; i + 4 <= n; i += 4) std::memcpy(p + 4 * i, four, sizeof four);
  for (; i < n; ++i) std::memcpy(p + 4 * i, four, 4 * sizeof(float));
}

// The same with stores that bypass the caches, for pixels nothing reads soon (a final image's
// background): half the memory traffic of ordinary stores, which read each line before writing
// it. Pixels are 16-byte aligned (rows of 64-byte aligned images). finish_streaming() after.
void stream_pixels(float* p, int64_t n, const float value[4]) {
#if defined(__SSE2__)
  if (reinterpret_cast<std::uintptr_t>(p) % 16 != 0) return fill_pixels(p, n, value);
  const __m128 v = _mm_loadu_ps(value);
  for (int64_t i = 0; i < n; ++i) _mm_stream_ps(p + 4 * i, v);
#else
  fill_pixels(p, n, value);
#endif
}

void finish_streaming() {
#if defined(__SSE2__)
  _mm_sfence();
#endif
}

}  // namespace

void fill_rect(Image& image, const Rect& rect, Rgba value) {
  if (sim::timing_only()) return;  // simulation: shared garbage pixels, nothing to write
  const float v[4] = {value.r, value.g, value.b, value.a};
  for (int y = rect.y0; y < rect.y1; ++y) fill_pixels(image.row(y) + 4 * (rect.x0 - image.rect().x0), rect.width(), v);
}

void zero_outside(Image& image, const Rect& piece) { zero_outside(image, piece, image.rect().y0, image.rect().y1); }

void zero_outside(Image& image, const Rect& piece, int first_row, int end_row) {
  if (sim::timing_only()) return;  // simulation: shared garbage pixels, nothing to write
  const Rect& r = image.rect();
  for (int y = std::max(r.y0, first_row); y < std::min(r.y1, end_row); ++y) {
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
  auto fill = [&](float* from, float* to) { stream_pixels(from, (to - from) / 4, v); };
  std::size_t next = 0;
  for (int y = 0; y < image.height(); ++y) {
    while (next < covered.size() && covered[next].y1 <= y) ++next;
    float* row = image.row(y);
    const bool in = next < covered.size() && covered[next].y0 <= y;
    const int x0 = in ? covered[next].x0 : image.width(), x1 = in ? covered[next].x1 : image.width();
    fill(row, row + 4 * x0);
    fill(row + 4 * x1, row + 4 * image.width());
  }
  finish_streaming();
}

}  // namespace scrim::image
