// The ordered accumulator's start in bands of rows, with the caller's hook between them (a
// serial direct send lets MPI move the messages in flight there): the same start as in one
// pass, every pixel outside the rank's own piece transparent, and the hook run once a band.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "exchange.hpp"
#include "scrim/image/image.hpp"

namespace scrim::composite {
namespace {

using image::Image;

Image random_piece(int width, int height, const Rect& piece, unsigned seed) {
  Image im(width, height, piece);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int y = piece.y0; y < piece.y1; ++y)
    for (int i = 0; i < 4 * piece.width(); ++i) im.row(y)[i] = u(rng);
  return im;
}

TEST(OrderedAccumulator, StartInBandsEqualsTheStartInOnePass) {
  const int width = 1500, height = 2100;  // 699 rows a band: three bands and a short fourth
  const Rect screen{0, 0, width, height};
  for (const Rect& piece : {Rect{100, 650, 1400, 1500}, Rect{0, 0, width, height}, Rect{7, 2000, 9, 2099}, Rect{}}) {
    const Image mine = random_piece(width, height, piece, 3);
    int calls = 0;
    OrderedAccumulator banded(mine, piece, screen, 0, 1, 1, [&] { ++calls; });
    OrderedAccumulator whole(mine, piece, screen, 0, 1, 1);
    EXPECT_EQ(calls, 4) << piece;
    const Image a = banded.take(), b = whole.take();
    ASSERT_EQ(a.rect(), screen);
    EXPECT_EQ(image::max_abs_difference(a, b), 0.0f) << piece;
    float worst = 0;  // own pixels as given, every other one transparent
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x)
        for (int c = 0; c < 4; ++c) {
          const float want = piece.contains(x, y) ? mine.row(y)[4 * (x - piece.x0) + c] : 0.0f;
          worst = std::max(worst, std::abs(a.row(y)[4 * x + c] - want));
        }
    EXPECT_EQ(worst, 0.0f) << piece;
  }
}

}  // namespace
}  // namespace scrim::composite
