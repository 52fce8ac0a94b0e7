// Blend kernels compute premultiplied front-to-back *over* exactly as defined, are associative
// within float rounding, agree with each other and with any thread count, and image-level
// compositing respects active rects (transparent outside).
#include <gtest/gtest.h>

#include <random>

#include "scrim/image/blend.hpp"

namespace scrim {
namespace {

using image::Image;
using image::Rgba;

std::vector<float> random_pixels(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0, 1);
  std::vector<float> px(4 * n);
  for (std::size_t i = 0; i < n; ++i) {
    float a = u(rng);
    for (int c = 0; c < 3; ++c) px[4 * i + c] = a * u(rng);  // premultiplied: colour ≤ alpha
    px[4 * i + 3] = a;
  }
  return px;
}

TEST(Blend, OverFollowsTheDefinition) {
  float front[4] = {0.5f, 0.0f, 0.1f, 0.5f}, back[4] = {0.0f, 0.4f, 0.2f, 0.4f}, out[4];
  image::blend_over(front, back, out, 1);
  EXPECT_FLOAT_EQ(out[0], 0.5f);
  EXPECT_FLOAT_EQ(out[1], 0.2f);
  EXPECT_FLOAT_EQ(out[2], 0.2f);
  EXPECT_FLOAT_EQ(out[3], 0.7f);
}

TEST(Blend, OverIsAssociativeWithinRounding) {
  const std::size_t n = 10000;
  auto a = random_pixels(n, 1), b = random_pixels(n, 2), c = random_pixels(n, 3);
  std::vector<float> ab(4 * n), ab_c(4 * n), bc(4 * n), a_bc(4 * n);
  image::blend_over(a.data(), b.data(), ab.data(), n);
  image::blend_over(ab.data(), c.data(), ab_c.data(), n);
  image::blend_over(b.data(), c.data(), bc.data(), n);
  image::blend_over(a.data(), bc.data(), a_bc.data(), n);
  for (std::size_t i = 0; i < 4 * n; ++i) ASSERT_NEAR(ab_c[i], a_bc[i], 1e-6f) << i;
}

TEST(Blend, AccumulatingKernelsAgreeWithOver) {
  const std::size_t n = 5000;
  auto f = random_pixels(n, 4), b = random_pixels(n, 5);
  std::vector<float> out(4 * n);
  image::blend_over(f.data(), b.data(), out.data(), n);
  std::vector<float> under = f;
  image::blend_under(under.data(), b.data(), n);
  std::vector<float> in_front = b;
  image::blend_in_front(in_front.data(), f.data(), n);
  std::vector<float> aliased = f;
  image::blend_over(aliased.data(), b.data(), aliased.data(), n);
  EXPECT_EQ(under, out);
  EXPECT_EQ(in_front, out);
  EXPECT_EQ(aliased, out);
}

// The kernels work on four pixels at a time with a scalar tail: every length and start (so
// that each pixel falls in every lane and in the tail) gives what the definition, pixel by
// pixel, gives, to the bit.
TEST(Blend, EveryKernelIsTheDefinitionPixelByPixelAtEveryLengthAndStart) {
  const std::size_t most = 23;
  const auto f = random_pixels(most + 3, 8), b = random_pixels(most + 3, 9);
  const Rgba bg{0.25f, 0.5f, 0.75f, 1.0f};
  const float colour[4] = {bg.r, bg.g, bg.b, bg.a};
  for (std::size_t start = 0; start < 3; ++start)
    for (std::size_t n = 0; n <= most; ++n) {
      const float* fp = f.data() + 4 * start;
      const float* bp = b.data() + 4 * start;
      std::vector<float> over(4 * n), in_front(bp, bp + 4 * n), background(fp, fp + 4 * n);
      std::vector<float> want_over(4 * n), want_background(4 * n), rgb(3 * n), want_rgb(3 * n);
      for (std::size_t i = 0; i < n; ++i) {
        const float t = 1.0f - fp[4 * i + 3];
        for (int c = 0; c < 4; ++c) want_over[4 * i + c] = fp[4 * i + c] + t * bp[4 * i + c];
        for (int c = 0; c < 4; ++c) want_background[4 * i + c] = fp[4 * i + c] + t * colour[c];
        for (int c = 0; c < 3; ++c) want_rgb[3 * i + c] = fp[4 * i + c] + t * colour[c];
      }
      std::vector<float> under(fp, fp + 4 * n);
      image::blend_over(fp, bp, over.data(), static_cast<int64_t>(n), 1);
      image::blend_under(under.data(), bp, static_cast<int64_t>(n), 1);
      image::blend_in_front(in_front.data(), fp, static_cast<int64_t>(n), 1);
      image::blend_background(background.data(), static_cast<int64_t>(n), bg, 1);
      image::strip_alpha(fp, rgb.data(), static_cast<int64_t>(n), bg, 1);
      ASSERT_EQ(over, want_over) << "over, " << n << " pixels from " << start;
      ASSERT_EQ(under, want_over) << "under, " << n << " pixels from " << start;
      ASSERT_EQ(in_front, want_over) << "in front, " << n << " pixels from " << start;
      ASSERT_EQ(background, want_background) << "background, " << n << " pixels from " << start;
      ASSERT_EQ(rgb, want_rgb) << "strip alpha, " << n << " pixels from " << start;
    }
}

TEST(Blend, ThreadCountDoesNotChangeResults) {
  const std::size_t n = 300000;  // large enough to run on several threads
  auto f = random_pixels(n, 6), b = random_pixels(n, 7);
  std::vector<float> one(4 * n), two(4 * n);
  image::blend_over(f.data(), b.data(), one.data(), n, 1);
  image::blend_over(f.data(), b.data(), two.data(), n, 2);
  EXPECT_EQ(one, two);
}

TEST(Blend, BackgroundMakesPixelsOpaque) {
  float px[8] = {0.2f, 0.1f, 0.0f, 0.25f, 0, 0, 0, 0};
  image::blend_background(px, 2, Rgba{1.0f, 0.5f, 0.0f, 1.0f});
  EXPECT_FLOAT_EQ(px[0], 0.2f + 0.75f);
  EXPECT_FLOAT_EQ(px[1], 0.1f + 0.375f);
  EXPECT_FLOAT_EQ(px[3], 1.0f);
  EXPECT_FLOAT_EQ(px[4], 1.0f);
  EXPECT_FLOAT_EQ(px[5], 0.5f);
}

TEST(ImageOver, RespectsActiveRects) {
  Image front(10, 8, Rect{1, 1, 4, 3}), back(10, 8, Rect{3, 2, 9, 7});
  for (float& v : front.floats()) v = 0.5f;
  for (float& v : back.floats()) v = 0.25f;
  Image out = image::over(front, back);
  EXPECT_EQ(out.rect(), (Rect{1, 1, 9, 7}));
  EXPECT_EQ(out.at(0, 0), Rgba{});                          // outside both
  EXPECT_EQ(out.at(1, 1), (Rgba{0.5f, 0.5f, 0.5f, 0.5f}));  // front only
  EXPECT_EQ(out.at(8, 6), (Rgba{0.25f, 0.25f, 0.25f, 0.25f}));
  EXPECT_FLOAT_EQ(out.at(3, 2).a, 0.5f + 0.5f * 0.25f);     // both
  EXPECT_EQ(out.at(1, 5), Rgba{});                          // inside the bounding rect only
}

TEST(ImageOver, PartsOfImagesBlendInOnePassAsPixelByPixel) {
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> coord(0, 300);
  std::uniform_real_distribution<float> u(0, 1);
  auto random_rect = [&] {
    int x0 = coord(rng), x1 = coord(rng), y0 = coord(rng) % 200, y1 = coord(rng) % 200;
    return Rect{std::min(x0, x1), std::min(y0, y1), std::max(x0, x1) + 1, std::max(y0, y1) + 1};
  };
  for (int trial = 0; trial < 40; ++trial) {
    Image front(301, 201, random_rect()), back(301, 201, random_rect());
    for (Image* im : {&front, &back})
      for (std::size_t i = 0; i < im->floats().size(); i += 4) {
        const float a = u(rng) * 0.8f;
        im->floats()[i] = a * u(rng);
        im->floats()[i + 1] = a * u(rng);
        im->floats()[i + 2] = a * u(rng);
        im->floats()[i + 3] = a;
      }
    // Parts: a sub-rect of each image's rect (sometimes all of it, sometimes nothing).
    auto part = [&](const Rect& r) { return trial % 5 == 0 ? r : trial % 7 == 0 ? Rect{} : intersect(r, random_rect()); };
    const Rect fr = part(front.rect()), br = part(back.rect());
    for (int threads : {1, 2}) {
      Image out = image::over_parts(front, fr, back, br, threads);
      ASSERT_EQ(out.rect(), bounding(fr, br));
      for (int y = out.rect().y0; y < out.rect().y1; ++y)
        for (int x = out.rect().x0; x < out.rect().x1; ++x) {
          const Rgba f = fr.contains(x, y) ? front.at(x, y) : Rgba{}, b = br.contains(x, y) ? back.at(x, y) : Rgba{};
          const Rgba got = out.at(x, y);
          const float t = 1 - f.a;
          ASSERT_NEAR(got.r, f.r + t * b.r, 1e-6f) << x << "," << y;
          ASSERT_NEAR(got.a, f.a + t * b.a, 1e-6f) << x << "," << y;
        }
    }
  }
}

TEST(ImageOver, EmptyImagesAreTransparent) {
  Image empty(6, 6, Rect{}), full(6, 6);
  for (float& v : full.floats()) v = 0.3f;
  EXPECT_EQ(image::max_abs_difference(image::over(empty, full), full), 0.0f);
  EXPECT_EQ(image::max_abs_difference(image::over(full, empty), full), 0.0f);
  EXPECT_TRUE(image::over(empty, empty).rect().empty());
}

}  // namespace
}  // namespace scrim
