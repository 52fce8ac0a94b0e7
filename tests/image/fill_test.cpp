// The fills a final image is made with: fill_uncovered writes the value into exactly the pixels
// that no rect reaches, fill_rect into exactly the rect's, for odd widths and any value (zero
// bytes, negative zero, colours).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "scrim/image/fill.hpp"

namespace scrim {
namespace {

using image::Image;
using image::Rgba;

Image marked(int width, int height) {
  Image im(width, height);
  for (std::size_t i = 0; i < im.floats().size(); ++i) im.floats()[i] = 7.0f + static_cast<float>(i);
  return im;
}

bool inside(const std::vector<Rect>& rects, int x, int y) {
  for (const Rect& r : rects)
    if (x >= r.x0 && x < r.x1 && y >= r.y0 && y < r.y1) return true;
  return false;
}

TEST(Fill, UncoveredIsEveryPixelNoRectReachesAndNothingElse) {
  const std::vector<Rect> rects = {Rect{3, 1, 20, 4}, Rect{0, 6, 1, 7}, Rect{5, 8, 23, 11}};
  for (const Rgba value : {Rgba{0, 0, 0, 0}, Rgba{-0.0f, 0, 0, 0}, Rgba{0.25f, 0.5f, 0.75f, 1}})
    for (const int width : {23, 24, 29}) {
      Image im = marked(width, 13);
      const Image before = im;
      image::fill_uncovered(im, rects, value);
      for (int y = 0; y < 13; ++y)
        for (int x = 0; x < width; ++x) {
          const float* p = im.row(y) + 4 * x;
          const float* was = before.row(y) + 4 * x;
          const float want[4] = {value.r, value.g, value.b, value.a};
          for (int c = 0; c < 4; ++c) {
            const float expected = inside(rects, x, y) ? was[c] : want[c];
            ASSERT_EQ(std::signbit(p[c]), std::signbit(expected)) << x << "," << y;
            ASSERT_EQ(p[c], expected) << "pixel " << x << "," << y << " channel " << c << " width " << width;
          }
        }
    }
}

TEST(Fill, RectIsTheRectsPixelsOnly) {
  Image im = marked(17, 9);
  const Image before = im;
  const Rect r{2, 3, 15, 8};
  image::fill_rect(im, r, Rgba{0.1f, 0.2f, 0.3f, 0.4f});
  for (int y = 0; y < 9; ++y)
    for (int x = 0; x < 17; ++x)
      for (int c = 0; c < 4; ++c) {
        const float want[4] = {0.1f, 0.2f, 0.3f, 0.4f};
        ASSERT_EQ(im.row(y)[4 * x + c], inside({r}, x, y) ? want[c] : before.row(y)[4 * x + c]) << x << "," << y;
      }
}

}  // namespace
}  // namespace scrim
