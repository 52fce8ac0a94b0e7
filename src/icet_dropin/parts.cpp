#include "parts.hpp"

#include <algorithm>
#include <cstring>

namespace scrim::icet {

namespace {

// Row y of the part's target in its source image, from the target's first column.
const std::byte* source_row(const TilePart& p, int y, std::size_t bytes) {
  return p.image->color() + static_cast<std::size_t>(int64_t{p.screen[1] + y} * p.image->width() + p.screen[0]) * bytes;
}
const float* source_depth_row(const TilePart& p, int y) {
  return p.image->depth() + int64_t{p.screen[1] + y} * p.image->width() + p.screen[0];
}

}  // namespace

Part ubyte_part(const TilePart& part, BufferPool& pool) {
  if (part.empty()) return {};
  const Rect r = drawn_rect(
      part, [&](int y) { return reinterpret_cast<const uint8_t*>(source_row(part, y, 4)); },
      [](const uint8_t* row, int x) { return row[4 * x + 3] != 0; });
  Part out = make_part(pool, r, 4);
  for (int y = r.y0; y < r.y1; ++y) {
    const auto* in = reinterpret_cast<const uint8_t*>(source_row(part, y - part.target[1], 4)) + 4 * (r.x0 - part.target[0]);
    auto* px = reinterpret_cast<uint8_t*>(out.pixels.data()) + static_cast<std::size_t>(int64_t{y - r.y0} * r.width()) * 4;
    for (int x = 0; x < r.width(); ++x) {
      uint32_t w;
      std::memcpy(&w, in + 4 * x, 4);
      w = (w >> 24) ? w : 0u;
      std::memcpy(px + 4 * x, &w, 4);
    }
  }
  return out;
}

namespace {

// One row of colour (kBytes a pixel; 0: `cb`) and depth, interleaved into `px`.
template <std::size_t kBytes>
void interleave(std::byte* px, const std::byte* color, const float* depth, int n, std::size_t cb) {
  const std::size_t c = kBytes ? kBytes : cb, b = c + 4;
  for (int x = 0; x < n; ++x) {
    if (c) std::memcpy(px + static_cast<std::size_t>(x) * b, color + static_cast<std::size_t>(x) * c, c);
    std::memcpy(px + static_cast<std::size_t>(x) * b + c, depth + x, 4);
  }
}

}  // namespace

Part depth_part(const TilePart& part, std::size_t cb, BufferPool& pool) {
  if (part.empty()) return {};
  const Rect r = drawn_rect(
      part, [&](int y) { return source_depth_row(part, y); }, [](const float* row, int x) { return row[x] < 1.0f; });
  const std::size_t b = cb + 4;
  Part out = make_part(pool, r, b);
  for (int y = r.y0; y < r.y1; ++y) {
    const int ty = y - part.target[1], tx0 = r.x0 - part.target[0];
    const std::byte* color = cb ? source_row(part, ty, cb) + static_cast<std::size_t>(tx0) * cb : nullptr;
    const float* depth = source_depth_row(part, ty) + tx0;
    std::byte* px = out.at(r.x0, y, b);
    switch (cb) {
      case 0: interleave<0>(px, color, depth, r.width(), 0); break;
      case 4: interleave<4>(px, color, depth, r.width(), 4); break;
      case 16: interleave<16>(px, color, depth, r.width(), 16); break;
      default: interleave<0>(px, color, depth, r.width(), cb);
    }
  }
  return out;
}

namespace {

// The strip covering each row of a tile, or null: the final strips are row ranges of one
// bounding rect, so no row has two.
std::vector<const Part*> strip_of_rows(const std::vector<Part>& strips, int height) {
  std::vector<const Part*> of(static_cast<std::size_t>(height), nullptr);
  for (const Part& p : strips)
    for (int y = p.rect.y0; y < p.rect.y1; ++y) of[static_cast<std::size_t>(y)] = &p;
  return of;
}

// Sets n pixels of `pixel_bytes` each to `value`.
void fill(std::byte* dst, int64_t n, const std::byte* value, std::size_t pixel_bytes) {
  if (n <= 0) return;
  bool zero = true;
  for (std::size_t i = 0; i < pixel_bytes; ++i) zero = zero && value[i] == std::byte{0};
  if (zero) {
    std::memset(dst, 0, static_cast<std::size_t>(n) * pixel_bytes);
    return;
  }
  for (int64_t i = 0; i < n; ++i) std::memcpy(dst + static_cast<std::size_t>(i) * pixel_bytes, value, pixel_bytes);
}

}  // namespace

TileOut ubyte_tile(ImageBuffer& out, int width, int height, IceTEnum depth_format) {
  out.reshape(ICET_IMAGE_COLOR_RGBA_UBYTE, depth_format, width, height);
  return {out.color(), width};
}

void finish_ubyte_tile(const std::vector<Part>& strips, ImageBuffer& out, const float* background) {
  const int width = out.width(), height = out.height();
  std::byte* color = out.color();
  uint8_t bg[4] = {0, 0, 0, 0};
  if (background)
    for (int c = 0; c < 4; ++c) bg[c] = static_cast<uint8_t>(255 * background[c]);
  uint32_t word;
  std::memcpy(&word, bg, 4);
  const std::byte* bg_pixel = reinterpret_cast<const std::byte*>(bg);
  const std::vector<const Part*> of = strip_of_rows(strips, height);
  for (int y = 0; y < height; ++y) {
    std::byte* row = color + 4 * int64_t{y} * width;
    const Part* p = of[static_cast<std::size_t>(y)];
    const int x0 = p ? p->rect.x0 : width, x1 = p ? p->rect.x1 : width;
    fill(row, x0, bg_pixel, 4);
    fill(row + 4 * x1, width - x1, bg_pixel, 4);
    if (word == 0) continue;  // under transparent black nothing changes
    for (int x = x0; x < x1; ++x) {
      uint32_t f;
      std::memcpy(&f, row + 4 * x, 4);
      f = over_ubyte_pixel(f, word);
      std::memcpy(row + 4 * x, &f, 4);
    }
  }
  if (out.depth_format() == ICET_IMAGE_DEPTH_FLOAT) std::fill_n(out.depth(), out.pixels(), 1.0f);
}

namespace {

// One row of the z-buffer tile: the strip's pixels where drawn, the background elsewhere.
template <std::size_t kBytes>
void deinterleave(std::byte* color, float* depth, const std::byte* src, int n, const std::byte* bg, std::size_t cb) {
  const std::size_t c = kBytes ? kBytes : cb, b = c + 4;
  for (int x = 0; x < n; ++x) {
    float d;
    std::memcpy(&d, src + static_cast<std::size_t>(x) * b + c, 4);
    const bool drawn = d < 1.0f;  // else nobody drew here: the background
    if (color && c) std::memcpy(color + static_cast<std::size_t>(x) * c, drawn ? src + static_cast<std::size_t>(x) * b : bg, c);
    if (depth) depth[x] = drawn ? d : 1.0f;
  }
}

}  // namespace

void depth_tile_to_image(const std::vector<Part>& strips, std::size_t cb, std::span<const std::byte> background,
                         ImageBuffer& out) {
  const int width = out.width(), height = out.height();
  std::byte* color = out.color();
  float* depth = out.depth();
  const std::byte* bg = background.data();
  const std::size_t b = cb + 4;
  const std::vector<const Part*> of = strip_of_rows(strips, height);
  for (int y = 0; y < height; ++y) {
    const int64_t row = int64_t{y} * width;
    const Part* p = of[static_cast<std::size_t>(y)];
    const int x0 = p ? p->rect.x0 : width, x1 = p ? p->rect.x1 : width;
    if (color) {
      fill(color + static_cast<std::size_t>(row) * cb, x0, bg, cb);
      fill(color + static_cast<std::size_t>(row + x1) * cb, width - x1, bg, cb);
    }
    if (depth) {
      std::fill_n(depth + row, x0, 1.0f);
      std::fill_n(depth + row + x1, width - x1, 1.0f);
    }
    if (!p) continue;
    std::byte* c = color ? color + static_cast<std::size_t>(row + x0) * cb : nullptr;
    float* d = depth ? depth + row + x0 : nullptr;
    const std::byte* src = p->at(x0, y, b);
    switch (cb) {
      case 0: deinterleave<0>(c, d, src, x1 - x0, bg, 0); break;
      case 4: deinterleave<4>(c, d, src, x1 - x0, bg, 4); break;
      case 16: deinterleave<16>(c, d, src, x1 - x0, bg, 16); break;
      default: deinterleave<0>(c, d, src, x1 - x0, bg, cb);
    }
  }
}

}  // namespace scrim::icet
