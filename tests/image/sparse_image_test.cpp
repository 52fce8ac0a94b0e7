// The run-length sparse image and half floats: round trips of every kind of run, blending sparse
// images equals blending the dense ones exactly, and f16 rounds as IEEE binary16 does.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "scrim/base/error.hpp"
#include "scrim/image/blend.hpp"
#include "scrim/image/half.hpp"
#include "scrim/image/sparse_image.hpp"

namespace scrim::image {
namespace {

// Random premultiplied pixels inside `rect`, transparent where keep(x, y) is false.
template <typename Keep>
Image pattern(int w, int h, Rect rect, unsigned seed, Keep keep) {
  Image im(w, h, rect);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0, 1);
  for (int y = rect.y0; y < rect.y1; ++y)
    for (int x = rect.x0; x < rect.x1; ++x) {
      if (!keep(x, y)) continue;
      float* p = im.row(y) + 4 * (x - rect.x0);
      const float a = u(rng);
      p[0] = a * u(rng), p[1] = a * u(rng), p[2] = a * u(rng), p[3] = a;
    }
  return im;
}

struct Case {
  const char* name;
  int w, h;
  Rect rect;
  bool (*keep)(int, int);
};
const Case kCases[] = {
    {"empty", 9, 7, Rect{2, 1, 8, 6}, [](int, int) { return false; }},
    {"full", 9, 7, Rect{0, 0, 9, 7}, [](int, int) { return true; }},
    {"single_pixel", 13, 11, Rect{3, 2, 12, 10}, [](int x, int y) { return x == 7 && y == 5; }},
    {"alternating", 17, 5, Rect{0, 0, 17, 5}, [](int x, int y) { return (x + y) % 2 == 0; }},
    {"odd_width_runs", 31, 9, Rect{1, 1, 30, 8}, [](int x, int y) { return (x * 3 + y) % 7 < 3; }},
    {"last_pixel_of_rows", 10, 6, Rect{0, 0, 10, 6}, [](int x, int) { return x == 9; }},
    {"one_column", 5, 9, Rect{2, 0, 3, 9}, [](int, int y) { return y % 3 != 0; }},
};

TEST(SparseImage, RoundTripsEveryKindOfRun) {
  for (const Case& c : kCases) {
    const Image dense = pattern(c.w, c.h, c.rect, 1, c.keep);
    std::optional<SparseImage> s = SparseImage::encode(dense, dense.rect(), PixelFormat::f32);
    ASSERT_TRUE(s) << c.name;
    EXPECT_EQ(s->rect(), dense.rect()) << c.name;
    EXPECT_EQ(max_abs_difference(s->to_dense(), dense), 0.0f) << c.name;
    int64_t active = 0;
    for (int y = c.rect.y0; y < c.rect.y1; ++y)
      for (int x = c.rect.x0; x < c.rect.x1; ++x) active += c.keep(x, y);
    EXPECT_EQ(s->active_pixels(), active) << c.name;
    // Through the words, as a receiver sees them.
    AlignedBuffer<float> words(s->words().size() + 3);
    std::copy(s->words().begin(), s->words().end(), words.data());
    const SparseImage back = SparseImage::from_words(c.w, c.h, dense.rect(), PixelFormat::f32, std::move(words), s->words().size());
    EXPECT_EQ(max_abs_difference(back.to_dense(), dense), 0.0f) << c.name;
  }
}

TEST(SparseImage, APieceOfRowsIsEncodedAlone) {
  const Image dense = pattern(20, 12, Rect{3, 0, 17, 12}, 2, [](int x, int y) { return (x ^ y) % 3 == 0; });
  const Rect piece{3, 4, 17, 9};
  std::optional<SparseImage> s = SparseImage::encode(dense, piece, PixelFormat::f32);
  ASSERT_TRUE(s);
  Image expected(20, 12, piece);
  for (int y = piece.y0; y < piece.y1; ++y) std::copy_n(dense.row(y), 4 * piece.width(), expected.row(y));
  EXPECT_EQ(max_abs_difference(s->to_dense(), expected), 0.0f);
}

TEST(SparseImage, GivesUpWhenRunsWouldNotBeSmaller) {
  const Image full = pattern(16, 4, Rect{0, 0, 16, 4}, 3, [](int, int) { return true; });
  const std::size_t dense_words = 4 * 16 * 4;
  EXPECT_FALSE(SparseImage::encode(full, full.rect(), PixelFormat::f32, dense_words - 1));
  const Image mostly_empty = pattern(16, 4, Rect{0, 0, 16, 4}, 3, [](int x, int) { return x == 3; });
  EXPECT_TRUE(SparseImage::encode(mostly_empty, mostly_empty.rect(), PixelFormat::f32, dense_words - 1));
}

TEST(SparseImage, RefusesRunsThatDoNotCoverTheRows) {
  const Rect rect{0, 0, 4, 2};
  auto words_of = [](std::initializer_list<uint32_t> v) {
    AlignedBuffer<float> b(v.size());
    std::size_t i = 0;
    for (uint32_t x : v) b[i++] = std::bit_cast<float>(x);
    return b;
  };
  EXPECT_THROW(SparseImage::from_words(4, 2, rect, PixelFormat::f32, words_of({4, 0}), 2), InternalError);  // one row short
  EXPECT_THROW(SparseImage::from_words(4, 2, rect, PixelFormat::f32, words_of({5, 0, 4, 0}), 4), InternalError);  // overruns
  EXPECT_THROW(SparseImage::from_words(4, 2, rect, PixelFormat::f32, words_of({4, 0, 4, 0, 9}), 5), InternalError);  // trailing
  EXPECT_NO_THROW(SparseImage::from_words(4, 2, rect, PixelFormat::f32, words_of({4, 0, 4, 0}), 4));
}

// Sparse over dense, dense over sparse and sparse over sparse equal the dense blend exactly.
TEST(SparseImage, BlendsEqualTheDenseBlendExactly) {
  for (const Case& f : kCases)
    for (const Case& b : kCases) {
      if (f.w != b.w || f.h != b.h) continue;
      const Image front = pattern(f.w, f.h, f.rect, 4, f.keep), back = pattern(b.w, b.h, b.rect, 5, b.keep);
      const Image expected = over(front, back);
      const SparseImage sf = *SparseImage::encode(front, front.rect(), PixelFormat::f32);
      const SparseImage sb = *SparseImage::encode(back, back.rect(), PixelFormat::f32);
      EXPECT_EQ(max_abs_difference(over(sf, sb).to_dense(), expected), 0.0f) << f.name << " over " << b.name;
      Image acc(f.w, f.h);  // an accumulator whose rect holds both
      copy_into(acc, front);
      accumulate_under(acc, sb);  // dense over sparse
      EXPECT_EQ(max_abs_difference(acc, expected), 0.0f) << f.name << " over sparse " << b.name;
      Image acc2(f.w, f.h);
      copy_into(acc2, back);
      accumulate_in_front(acc2, sf);  // sparse over dense
      EXPECT_EQ(max_abs_difference(acc2, expected), 0.0f) << "sparse " << f.name << " over " << b.name;
    }
}

TEST(SparseImage, HalfFloatPixelsStayWithinTheirBound) {
  const Image dense = pattern(33, 9, Rect{0, 0, 33, 9}, 6, [](int x, int y) { return (x + 2 * y) % 5 != 0; });
  const SparseImage s = *SparseImage::encode(dense, dense.rect(), PixelFormat::f16);
  EXPECT_EQ(s.format(), PixelFormat::f16);
  const float error = max_abs_difference(s.to_f32().to_dense(), dense);
  EXPECT_GT(error, 0.0f);
  EXPECT_LE(error, std::ldexp(1.0f, -12));  // half an ulp of values below 1
}

// The tight rect is the bounding box of the pixels with alpha > 0, brute force, on random images
// of scattered active pixels, an empty image and one-pixel images; the row counts count them.
TEST(ActiveBounds, IsTheBoundingBoxOfThePixelsWithAlpha) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const int w = 1 + static_cast<int>(rng() % 40), h = 1 + static_cast<int>(rng() % 30);
    const Rect rect{static_cast<int>(rng() % w), static_cast<int>(rng() % h), w, h};
    const unsigned density = trial % 4 == 0 ? 0 : 1 + rng() % 50;  // per mille; 0: empty
    Image im = pattern(w, h, rect, static_cast<unsigned>(trial), [&](int, int) { return rng() % 1000 < density; });
    if (trial % 7 == 1) {  // one pixel
      im = Image(w, h, rect);
      const int x = rect.x0 + static_cast<int>(rng() % rect.width()), y = rect.y0 + static_cast<int>(rng() % rect.height());
      im.row(y)[4 * (x - rect.x0) + 3] = 0.5f;
    }
    Rect expected;
    std::vector<int32_t> counts(static_cast<std::size_t>(rect.height()), 0);
    for (int y = rect.y0; y < rect.y1; ++y)
      for (int x = rect.x0; x < rect.x1; ++x)
        if (im.row(y)[4 * (x - rect.x0) + 3] > 0) {
          expected = bounding(expected, Rect{x, y, x + 1, y + 1});
          ++counts[static_cast<std::size_t>(y - rect.y0)];
        }
    std::vector<int32_t> got(static_cast<std::size_t>(rect.height()), -1);
    EXPECT_EQ(active_bounds(im, rect, got.data()), expected) << "trial " << trial;
    EXPECT_EQ(got, counts) << "trial " << trial;
    if (trial % 4 == 0 && trial % 7 != 1) {
      EXPECT_TRUE(active_bounds(im, rect).empty());
    }
  }
}

TEST(Half, EveryHalfRoundTripsThroughFloat) {
  for (uint32_t h = 0; h < 0x10000u; ++h) {
    const float f = half_to_float(static_cast<uint16_t>(h));
    if (std::isnan(f)) {
      EXPECT_TRUE(std::isnan(half_to_float(float_to_half(f)))) << h;
      continue;
    }
    EXPECT_EQ(float_to_half(f), h) << h;
  }
}

#if defined(__FLT16_MAX__)
// Against the compiler's own binary16 conversion (round to nearest even), on every float class.
TEST(Half, RoundsAsTheCompilersFloat16) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<uint32_t> bits;
  for (int i = 0; i < 2000000; ++i) {
    const float f = std::bit_cast<float>(bits(rng));
    if (std::isnan(f)) continue;
    const _Float16 reference = static_cast<_Float16>(f);
    EXPECT_EQ(float_to_half(f), std::bit_cast<uint16_t>(reference)) << f;
  }
  for (float f : {0.0f, -0.0f, 1.0f, 65504.0f, 65519.0f, 65520.0f, 6.1e-5f, 5.96e-8f, 2.98e-8f, 1e-9f})
    EXPECT_EQ(float_to_half(f), std::bit_cast<uint16_t>(static_cast<_Float16>(f))) << f;
}
#endif

}  // namespace
}  // namespace scrim::image
