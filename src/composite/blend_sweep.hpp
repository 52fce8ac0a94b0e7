// Several pieces blended into one buffer in one sweep over memory (composite-internal).
//
// Blending pieces one after another reads and writes the whole buffer once a piece: with the
// buffer far larger than the caches, each pass goes to memory. A sweep walks the buffer band by
// band of rows and blends every piece into a band while the band is in cache, so the buffer
// crosses memory once and each piece once. Every pixel sees the same operations in the same
// order as with one pass a piece, so the result is the same bit for bit.
#pragma once

#include <span>

#include "wire.hpp"

namespace scrim::composite {

// One step of a sweep: the part of a dense image inside `rect`, or a piece that arrived.
struct Layer {
  enum class Op {
    start,     // acc = the layer, transparent wherever it does not reach (start_from)
    behind,    // acc = acc over the layer (accumulate_under)
    in_front,  // acc = the layer over acc (accumulate_in_front)
  };
  Op op;
  const image::Image* image = nullptr;  // dense: the part of *image inside rect
  Rect rect;
  const Piece* piece = nullptr;  // or an arrived piece, dense or sparse

  static Layer of(const image::Image& image, const Rect& rect, Op op) { return {op, &image, rect, nullptr}; }
  static Layer of(const Piece& piece, Op op) { return {op, nullptr, piece.rect(), &piece}; }
};

// Applies the layers to `acc` in order, as one call of start_from, accumulate_under or
// accumulate_in_front each would; each layer's rect lies inside acc's. On up to `threads`
// OpenMP threads, a band each.
void blend_sweep(image::Image& acc, std::span<const Layer> layers, int threads);

}  // namespace scrim::composite
