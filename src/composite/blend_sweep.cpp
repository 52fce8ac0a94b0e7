#include "blend_sweep.hpp"

#include <omp.h>

#include <algorithm>
#include <cstring>

#include "scrim/base/error.hpp"
#include "scrim/base/simulation.hpp"
#include "scrim/image/blend.hpp"

namespace scrim::composite {

namespace {

using image::Image;
using Op = Layer::Op;

// A band of the buffer small enough to stay in the second-level cache while every layer is
// blended into it, together with the layers' rows streaming through.
constexpr int64_t kBandBytes = 128 << 10;
// Below this many pixels of work in all, a parallel region costs more than it saves.
constexpr int64_t kMinPixelsPerThread = 1 << 15;

void blend_row(float* a, const float* p, int n, Op op) {
  if (op == Op::behind)
    image::blend_under(a, p, n, 1);
  else
    image::blend_in_front(a, p, n, 1);
}

// Row y of `acc` (full-screen coordinates) after the layer, for one row inside acc's rect.
void apply_row(Image& acc, const Layer& layer, int y) {
  const Rect& a = acc.rect();
  float* row = acc.row(y);
  const Rect& r = layer.rect;
  const bool in = !r.empty() && y >= r.y0 && y < r.y1;
  if (layer.op == Op::start) {
    if (!in) return (void)std::fill_n(row, 4 * a.width(), 0.0f);
    std::fill_n(row, 4 * (r.x0 - a.x0), 0.0f);
    std::fill_n(row + 4 * (r.x1 - a.x0), 4 * (a.x1 - r.x1), 0.0f);
  }
  if (!in) return;
  float* base = row - 4 * a.x0;  // x in screen coordinates
  if (layer.image) {
    const float* src = layer.image->row(y) + 4 * (r.x0 - layer.image->rect().x0);
    if (layer.op == Op::start) return (void)std::memcpy(base + 4 * r.x0, src, sizeof(float) * 4 * r.width());
    return blend_row(base + 4 * r.x0, src, r.width(), layer.op);
  }
  const Piece& piece = *layer.piece;
  if (!piece.is_sparse) {
    const float* src = piece.dense.row(y) + 4 * (r.x0 - piece.dense.rect().x0);
    if (layer.op == Op::start) return (void)std::memcpy(base + 4 * r.x0, src, sizeof(float) * 4 * r.width());
    return blend_row(base + 4 * r.x0, src, r.width(), layer.op);
  }
  if (layer.op == Op::start) std::fill_n(base + 4 * r.x0, 4 * r.width(), 0.0f);
  piece.sparse.for_each_run(y, [&](int, int x0, int count, const float* pixels) {
    if (layer.op == Op::start)
      std::memcpy(base + 4 * x0, pixels, sizeof(float) * 4 * static_cast<std::size_t>(count));
    else
      blend_row(base + 4 * x0, pixels, count, layer.op);
  });
}

// The simulation's charge for the layers, which writes no pixels (shared garbage): what one
// pass a layer charges.
void charge(Image& acc, const Layer& layer, int threads) {
  if (layer.op == Op::start) return;  // a copy: charged nothing
  if (layer.piece) return layer.op == Op::behind ? accumulate_under(acc, *layer.piece, threads)
                                                 : accumulate_in_front(acc, *layer.piece, threads);
  if (!layer.rect.empty()) sim::charge_blend(layer.rect.area());
}

}  // namespace

void blend_sweep(Image& acc, std::span<const Layer> layers, int threads) {
  if (layers.empty()) return;
  if (sim::timing_only()) {
    for (const Layer& layer : layers) charge(acc, layer, threads);
    return;
  }
  const Rect& a = acc.rect();
  int64_t work = 0;
  for (const Layer& layer : layers) {
    SCRIM_CHECK(layer.rect.empty() || intersect(a, layer.rect) == layer.rect);
    SCRIM_CHECK(!layer.image || layer.rect.empty() || intersect(layer.image->rect(), layer.rect) == layer.rect);
    SCRIM_CHECK(!layer.piece || !layer.piece->is_sparse || layer.piece->sparse.format() == image::PixelFormat::f32);
    work += layer.op == Op::start ? a.area() : layer.rect.area();
  }
  if (a.empty()) return;
  const int band_rows = static_cast<int>(std::max<int64_t>(1, kBandBytes / (int64_t{16} * a.width())));
  const int bands = (a.height() + band_rows - 1) / band_rows;
  const int most = threads > 0 ? threads : omp_get_max_threads();
  const int t = static_cast<int>(std::clamp<int64_t>(work / kMinPixelsPerThread, 1, std::min(most, bands)));
#pragma omp parallel for num_threads(t) schedule(static) if (t > 1)
  for (int band = 0; band < bands; ++band) {
    const int y0 = a.y0 + band * band_rows, y1 = std::min(a.y1, y0 + band_rows);
    for (const Layer& layer : layers)
      for (int y = y0; y < y1; ++y) apply_row(acc, layer, y);
  }
}

}  // namespace scrim::composite
