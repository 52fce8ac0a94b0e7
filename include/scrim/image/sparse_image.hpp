// SparseImage: the pixels of a rect as run lengths of transparent and active pixels, row by row
// (IceT's sparse image, with runs that never cross a row so that a piece of whole rows is cut
// out and blended row-parallel). Only active pixels are stored; a transparent pixel is one whose
// four channels are all zero, so encoding is lossless and blending skips transparent runs.
//
// Layout, one buffer of 32-bit words so that it is sent as it is: for each row of the rect,
// front to back, runs { skip, count, count pixels } whose skip + count add up to the rect's
// width; skip and count are uint32, a pixel is 4 float32 words (f32) or 4 halves in 2 words
// (f16). A row with nothing in it is the one run { width, 0 }.
#pragma once

#include <bit>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "scrim/base/aligned_buffer.hpp"
#include "scrim/image/half.hpp"
#include "scrim/image/image.hpp"

namespace scrim::image {

// Whether a pixel (4 floats) is transparent: every channel +0 or −0. Blending it changes nothing.
inline bool is_transparent(const float* p) {
  return ((std::bit_cast<uint32_t>(p[0]) | std::bit_cast<uint32_t>(p[1]) | std::bit_cast<uint32_t>(p[2]) |
           std::bit_cast<uint32_t>(p[3])) << 1) == 0;
}

// Active (not transparent) pixels among every `row_step`-th row of `rect` (inside the image's
// rect), and the pixels looked at: a sample that says how sparse an image is. In the
// simulation's timing-only mode, whose pixels are garbage, the modelled share
// (sim::active_fraction) of the pixels looked at.
struct ActivePixels {
  int64_t active = 0, seen = 0;
  double modelled = -1;  // timing-only: the modelled share itself
  double fraction() const {
    if (modelled >= 0) return modelled;
    return seen ? static_cast<double>(active) / static_cast<double>(seen) : 0.0;
  }
};
ActivePixels count_active(const Image& image, const Rect& rect, int row_step);

// The bounding box of the pixels of `within` (inside the image's rect) with alpha > 0 — the
// tightest rect a compositor may be given — empty when there is none. With `row_counts`
// (within.height() of them), each row's number of those pixels is stored there too.
Rect active_bounds(const Image& image, const Rect& within, int32_t* row_counts = nullptr);

class SparseImage {
 public:
  SparseImage() = default;

  // The part of `image` inside `piece` (piece ⊆ image.rect()), as runs. Returns nothing when the
  // runs would take more than `max_words` words (then the dense piece is the smaller message).
  static std::optional<SparseImage> encode(const Image& image, const Rect& piece, PixelFormat format,
                                           std::size_t max_words = SIZE_MAX);
  // The first `used` words of `words`, received from another rank, for `rect` of a width × height
  // screen. Checks that the runs cover every row exactly; throws InternalError otherwise.
  static SparseImage from_words(int width, int height, Rect rect, PixelFormat format, AlignedBuffer<float> words,
                                std::size_t used);

  int width() const { return width_; }
  int height() const { return height_; }
  const Rect& rect() const { return rect_; }
  PixelFormat format() const { return format_; }
  int64_t active_pixels() const { return active_; }
  // The encoded words (floats holding the bit patterns of the run lengths and pixels).
  std::span<const float> words() const { return {words_.data(), used_}; }

  // The same runs with float32 pixels (a copy; itself when already f32).
  SparseImage to_f32() const;
  // Dense, over the same rect.
  Image to_dense() const;

  // Calls run(y, x0, count, pixels) for every active run of row y (x0 in screen coordinates,
  // pixels f32 or f16 words as format() says).
  template <typename Run>
  void for_each_run(int y, Run run) const;

 private:
  int width_ = 0, height_ = 0;
  Rect rect_;
  PixelFormat format_ = PixelFormat::f32;
  AlignedBuffer<float> words_;
  std::size_t used_ = 0;
  std::vector<std::size_t> row_start_;  // word index of each row's first run
  int64_t active_ = 0;
  friend SparseImage over(const SparseImage&, const SparseImage&);
  friend class SparseWriter;
};

// Into a dense accumulator whose rect contains the sparse image's (f32 pixels): transparent
// runs cost nothing, active runs use the dense kernels.
void accumulate_under(Image& acc, const SparseImage& back, int threads = 0);   // acc = acc over back
void accumulate_in_front(Image& acc, const SparseImage& front, int threads = 0);  // acc = front over acc
// dst = src inside src's rect (transparent runs become zero).
void copy_into(Image& dst, const SparseImage& src);
// front over back, both sparse (f32), as IceT composites two sparse images: the result is sparse
// over the bounding rect; runs where only one side is active are copied, where neither is,
// nothing is written.
SparseImage over(const SparseImage& front, const SparseImage& back);

template <typename Run>
void SparseImage::for_each_run(int y, Run run) const {
  const int pixel_words = format_ == PixelFormat::f32 ? 4 : 2;
  std::size_t w = row_start_[static_cast<std::size_t>(y - rect_.y0)];
  for (int x = rect_.x0; x < rect_.x1;) {
    const uint32_t skip = std::bit_cast<uint32_t>(words_[w]), count = std::bit_cast<uint32_t>(words_[w + 1]);
    x += static_cast<int>(skip);
    w += 2;
    if (count > 0) run(y, x, static_cast<int>(count), words_.data() + w);
    x += static_cast<int>(count);
    w += static_cast<std::size_t>(count) * pixel_words;
  }
}

}  // namespace scrim::image
