// A sweep (blend_sweep.hpp) leaves the buffer exactly as blending its layers one pass each would:
// dense parts of images and arrived pieces, dense and sparse, as start, behind and in front, in
// rects of odd sizes inside the buffer, across band boundaries and on one or two threads.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <vector>

#include "blend_sweep.hpp"
#include "exchange.hpp"
#include "scrim/image/blend.hpp"

namespace scrim::composite {
namespace {

using image::Image;
using Op = Layer::Op;

// Premultiplied pixels, a third of them transparent (so that runs have gaps) inside `rect`.
Image random_image(int width, int height, const Rect& rect, std::mt19937& rng) {
  Image im(width, height, rect, Image::Uninitialised{});
  std::uniform_real_distribution<float> u(0, 1);
  for (float* p = im.floats().data(), *end = p + im.floats().size(); p < end; p += 4) {
    const float a = u(rng) < 0.33f ? 0.0f : u(rng);
    p[0] = a * u(rng), p[1] = a * u(rng), p[2] = a * u(rng), p[3] = a;
  }
  return im;
}

Rect random_rect_inside(const Rect& r, std::mt19937& rng) {
  auto pick = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  const int x0 = pick(r.x0, r.x1 - 1), y0 = pick(r.y0, r.y1 - 1);
  return Rect{x0, y0, pick(x0 + 1, r.x1), pick(y0 + 1, r.y1)};
}

struct Case {
  std::vector<Image> images;  // each layer's source image
  std::vector<Piece> pieces;  // or its arrived piece
  std::vector<Layer> layers;
};

// `layers` layers over `acc`: the first a start, then behind and in front at random; each a
// random rect inside acc's, from a dense image, a dense piece or a sparse piece; now and then an
// empty one.
Case random_case(const Rect& acc, int width, int height, int layers, std::mt19937& rng) {
  Case c;
  c.images.reserve(static_cast<std::size_t>(layers));
  c.pieces.reserve(static_cast<std::size_t>(layers));
  for (int i = 0; i < layers; ++i) {
    const Op op = i == 0 ? Op::start : (rng() % 2 ? Op::behind : Op::in_front);
    const Rect rect = rng() % 7 == 0 ? Rect{} : random_rect_inside(acc, rng);
    const int kind = static_cast<int>(rng() % 3);
    if (kind == 0) {
      // A dense image wider than the part taken from it.
      c.images.push_back(random_image(width, height, rect.empty() ? Rect{} : bounding(rect, random_rect_inside(acc, rng)), rng));
      c.layers.push_back(Layer::of(c.images.back(), rect, op));
      continue;
    }
    Piece piece;
    Image im = random_image(width, height, rect, rng);
    if (kind == 2 && !rect.empty()) {
      piece.sparse = *image::SparseImage::encode(im, rect, image::PixelFormat::f32);
      piece.is_sparse = true;
    } else {
      piece.dense = std::move(im);
    }
    c.pieces.push_back(std::move(piece));
    c.layers.push_back(Layer::of(c.pieces.back(), op));
  }
  return c;
}

// The same layers, one pass each, as the compositors blended before sweeps.
void one_pass_each(Image& acc, const std::vector<Layer>& layers) {
  for (const Layer& l : layers) {
    if (l.piece) {
      if (l.op == Op::start) start_from(acc, *l.piece);
      if (l.op == Op::behind) accumulate_under(acc, *l.piece, 1);
      if (l.op == Op::in_front) accumulate_in_front(acc, *l.piece, 1);
      continue;
    }
    if (l.op == Op::start) {
      start_from(acc, *l.image, l.rect);
      continue;
    }
    for (int y = l.rect.y0; y < l.rect.y1; ++y) {
      float* a = acc.row(y) + 4 * (l.rect.x0 - acc.rect().x0);
      const float* p = l.image->row(y) + 4 * (l.rect.x0 - l.image->rect().x0);
      l.op == Op::behind ? image::blend_under(a, p, l.rect.width(), 1) : image::blend_in_front(a, p, l.rect.width(), 1);
    }
  }
}

TEST(BlendSweep, EqualsOnePassALayerBitForBit) {
  std::mt19937 rng(30);
  // Widths that make bands of many rows, of a few (2,100 pixels: 33.6 kB a row, three rows to a
  // 128 kB band) and of one (9,000 pixels).
  for (const int width : {7, 333, 2100, 9000})
    for (int trial = 0; trial < 6; ++trial) {
      const int height = 1 + static_cast<int>(rng() % 60);
      const Rect acc_rect = random_rect_inside(Rect{0, 0, width, height}, rng);
      const int layers = 1 + static_cast<int>(rng() % 6);
      const Case c = random_case(acc_rect, width, height, layers, rng);
      Image expected = random_image(width, height, acc_rect, rng);  // what the start overwrites
      Image swept = expected;
      Image swept_two = expected;
      one_pass_each(expected, c.layers);
      blend_sweep(swept, c.layers, 1);
      blend_sweep(swept_two, c.layers, 2);
      ASSERT_EQ(0, std::memcmp(expected.floats().data(), swept.floats().data(), expected.floats().size_bytes()))
          << "width " << width << " trial " << trial << " rect " << acc_rect << " layers " << layers;
      ASSERT_EQ(0, std::memcmp(expected.floats().data(), swept_two.floats().data(), expected.floats().size_bytes()))
          << "two threads: width " << width << " trial " << trial;
    }
}

TEST(BlendSweep, WithoutAStartItBlendsIntoWhatTheBufferHolds) {
  std::mt19937 rng(31);
  const Rect acc_rect{3, 2, 40, 19};
  Case c = random_case(acc_rect, 50, 20, 4, rng);
  c.layers.erase(c.layers.begin());  // behind and in front only
  Image expected = random_image(50, 20, acc_rect, rng), swept = expected;
  one_pass_each(expected, c.layers);
  blend_sweep(swept, c.layers, 2);
  EXPECT_EQ(0, std::memcmp(expected.floats().data(), swept.floats().data(), expected.floats().size_bytes()));
}

}  // namespace
}  // namespace scrim::composite
