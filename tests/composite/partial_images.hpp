// Partial images for the compositor tests: scenarios made the same way on every rank from a
// seed, and the error of one compositor against the serial reference on them.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "scrim/comm/communicator.hpp"
#include "scrim/composite/compositor.hpp"

namespace scrim::testing {

using image::Image;

struct Scenario {
  const char* name;
  int width, height;
  unsigned seed;
  enum Rects { Random, SomeEmpty, SinglePixels, Disjoint, Full } rects;
  bool shuffle_order;
  int display;  // −1: the last rank
  image::Rgba background;
};

// Partial images of every rank, made the same way on every rank from the seed.
inline std::vector<Image> make_images(const Scenario& s, int P) {
  std::mt19937 rng(s.seed * 7919u + static_cast<unsigned>(P));
  std::uniform_real_distribution<float> u(0, 1);
  std::vector<Image> images;
  for (int r = 0; r < P; ++r) {
    Rect rect;
    switch (s.rects) {
      case Scenario::Random: {
        int x0 = static_cast<int>(u(rng) * s.width), y0 = static_cast<int>(u(rng) * s.height);
        rect = {x0, y0, x0 + 1 + static_cast<int>(u(rng) * (s.width - x0)), y0 + 1 + static_cast<int>(u(rng) * (s.height - y0))};
        rect = intersect(rect, Rect{0, 0, s.width, s.height});
        break;
      }
      case Scenario::SomeEmpty:
        rect = r % 3 == 1 ? Rect{} : Rect{r % 5, r % 7, s.width - r % 4, s.height - r % 3};
        break;
      case Scenario::SinglePixels: {
        int x = static_cast<int>(u(rng) * s.width) % s.width, y = static_cast<int>(u(rng) * s.height) % s.height;
        rect = {x, y, x + 1, y + 1};
        break;
      }
      case Scenario::Disjoint: {  // a column each: nothing overlaps
        int w = std::max(1, s.width / P);
        rect = intersect(Rect{r * w, 0, (r + 1) * w, s.height}, Rect{0, 0, s.width, s.height});
        break;
      }
      case Scenario::Full:
        rect = {0, 0, s.width, s.height};
        break;
    }
    Image im(s.width, s.height, rect);
    for (int y = im.rect().y0; y < im.rect().y1; ++y)
      for (int x = 0; x < im.rect().width(); ++x) {
        float* p = im.row(y) + 4 * x;
        float a = u(rng) * 0.6f;
        p[0] = a * u(rng);
        p[1] = a * u(rng);
        p[2] = a * u(rng);
        p[3] = a;
      }
    images.push_back(std::move(im));
  }
  return images;
}

inline std::vector<int> make_order(const Scenario& s, int P) {
  std::vector<int> order(static_cast<std::size_t>(P));
  for (int i = 0; i < P; ++i) order[static_cast<std::size_t>(i)] = i;
  if (s.shuffle_order) std::shuffle(order.begin(), order.end(), std::mt19937(s.seed + 1));
  return order;
}

inline const Scenario kScenarios[] = {
    {"random_rects_shuffled", 257, 131, 1, Scenario::Random, true, 0, {0.2f, 0.3f, 0.4f, 1.0f}},
    {"some_empty_ranks", 64, 48, 2, Scenario::SomeEmpty, true, -1, {0, 0, 0, 0}},
    {"single_pixels", 37, 29, 3, Scenario::SinglePixels, true, 0, {1.0f, 0.5f, 0.25f, 1.0f}},
    {"disjoint", 91, 17, 4, Scenario::Disjoint, false, -1, {0, 0, 0, 0}},
    {"dense_rank_order", 50, 40, 5, Scenario::Full, false, 0, {0.1f, 0.1f, 0.1f, 1.0f}},
    {"dense_shuffled_display_last", 33, 70, 6, Scenario::Full, true, -1, {0, 0, 0, 0}},
};

// Transparent holes inside every active rect, as real renders have: whole transparent rows,
// runs of several pixels, single pixels, so that sparse encodings have every kind of run.
inline void punch_holes(std::vector<Image>& images) {
  for (Image& im : images)
    for (int y = im.rect().y0; y < im.rect().y1; ++y)
      for (int x = im.rect().x0; x < im.rect().x1; ++x)
        if (y % 5 == 2 || (x * 7 + y * 3) % 11 < 4 || (x + y) % 13 == 0) std::fill_n(im.row(y) + 4 * (x - im.rect().x0), 4, 0.0f);
}

// `encoded`: this rank's image also as runs, made beforehand as the renderer makes them
// (Context::encoded), which compositors send slices of.
inline float compose_error(composite::Compositor& c, const Scenario& s, const composite::Options& options,
                           const comm::Communicator& world, bool holes = false, bool encoded = false) {
  const int P = world.size(), me = world.rank();
  std::vector<Image> images = make_images(s, P);
  if (holes) punch_holes(images);
  // A rank the compositor sets aside (DSRB's dedicated scheduler) holds no image.
  const int reserved = c.reserved_rank(P, options);
  if (reserved >= 0) images[static_cast<std::size_t>(reserved)] = Image(s.width, s.height, Rect{});
  std::vector<int> order = make_order(s, P);
  const int display = s.display < 0 ? P - 1 : s.display;
  composite::Context ctx = composite::make_context(world, order, images[static_cast<std::size_t>(me)].rect(), s.width,
                                                   s.height, s.background, display, options, 1);
  c.validate(ctx);
  std::optional<image::SparseImage> runs;
  if (encoded) {
    const Image& mine = images[static_cast<std::size_t>(me)];
    runs = image::SparseImage::encode(mine, mine.rect(), image::PixelFormat::f32, SIZE_MAX, 2);
    ctx.encoded = {&mine, &*runs};
  }
  composite::Stats stats;
  c.prepare(images[static_cast<std::size_t>(me)], ctx);
  Image result = c.compose(images[static_cast<std::size_t>(me)], ctx, stats);
  float error = 0;
  if (me == display) {
    std::vector<Image> in_order;
    for (int r : order) in_order.push_back(images[static_cast<std::size_t>(r)]);
    Image reference = composite::serial_reference(in_order, s.background);
    EXPECT_EQ(result.rect(), result.full_rect());
    error = result.rect() == result.full_rect() ? image::max_abs_difference(result, reference) : 1.0f;
  } else {
    EXPECT_TRUE(result.rect().empty()) << "only the display rank gets the image";
  }
  return static_cast<float>(world.max(error));
}

}  // namespace scrim::testing
