#include "scrim/image/packed_rows.hpp"

#include <algorithm>

#include "scrim/base/simulation.hpp"

namespace scrim::image {

void unpack_rows(const float* packed, int channels, const Rect& rect, Image& out) {
  for (int y = rect.y0; y < rect.y1; ++y) {
    float* row = out.row(y) + 4 * (rect.x0 - out.rect().x0);
    const float* in = packed + int64_t{channels} * rect.width() * (y - rect.y0);
    if (channels == 4) {
      std::copy_n(in, 4 * rect.width(), row);
      continue;
    }
    for (int x = 0; x < rect.width(); ++x) std::copy_n(in + 3 * x, 3, row + 4 * x);
  }
}

void gather_words(const Image& image, const Rect& rect, int channels, int64_t words, float* to) {
  if (sim::timing_only()) return;  // simulation: shared garbage pixels, nothing to read
  const int64_t per_row = int64_t{channels} * rect.width();
  for (int y = rect.y0; words > 0; ++y) {
    const float* row = image.row(y) + 4 * (rect.x0 - image.rect().x0);
    const int64_t n = std::min(words, per_row);
    for (int64_t w = 0; w < n; ++w) to[w] = row[4 * (w / channels) + w % channels];
    to += n;
    words -= n;
  }
}

}  // namespace scrim::image
