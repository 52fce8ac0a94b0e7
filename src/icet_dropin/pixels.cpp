#include "pixels.hpp"

#include <algorithm>
#include <cstring>

#include "scrim/base/error.hpp"

namespace scrim::icet {

namespace {

// Row `y` (of the part's screen viewport) of the source image, from its first screen column.
const std::byte* source_row(const TilePart& p, int y, std::size_t pixel_bytes) {
  const int64_t index = int64_t{p.screen[1] + y} * p.image->width() + p.screen[0];
  return p.image->color() + static_cast<std::size_t>(index) * pixel_bytes;
}

// The bounding rect of the part's pixels whose alpha is not 0.
Rect active_bounds(const TilePart& p, IceTEnum format) {
  const std::size_t bytes = color_bytes(format);
  if (format == ICET_IMAGE_COLOR_RGBA_UBYTE)
    return drawn_rect(
        p, [&](int y) { return reinterpret_cast<const IceTUByte*>(source_row(p, y, bytes)); },
        [](const IceTUByte* row, int x) { return row[4 * x + 3] != 0; });
  return drawn_rect(
      p, [&](int y) { return reinterpret_cast<const float*>(source_row(p, y, bytes)); },
      [](const float* row, int x) { return row[4 * x + 3] != 0.0f; });
}

}  // namespace

image::Image to_scrim_image(const TilePart& part, IceTEnum format, int width, int height, const std::optional<Rect>& fixed) {
  if (part.empty()) return image::Image(width, height, fixed.value_or(Rect{}));
  const Rect target{part.target[0], part.target[1], part.target[0] + part.target[2], part.target[1] + part.target[3]};
  const Rect rect = fixed ? *fixed : active_bounds(part, format);
  if (rect.empty()) return image::Image(width, height, Rect{});
  // With a fixed rect, what lies outside the target is transparent.
  image::Image out = fixed ? image::Image(width, height, rect) : image::Image(width, height, rect, image::Image::Uninitialised{});
  const Rect copy = intersect(rect, target);
  const std::size_t bytes = color_bytes(format);
  for (int y = copy.y0; y < copy.y1; ++y) {
    const std::byte* src = source_row(part, y - target.y0, bytes) + static_cast<std::size_t>(copy.x0 - target.x0) * bytes;
    float* dst = out.row(y) + 4 * (copy.x0 - rect.x0);
    const int n = copy.width();
    if (format == ICET_IMAGE_COLOR_RGBA_UBYTE) {
      const auto* px = reinterpret_cast<const IceTUByte*>(src);
      for (int x = 0; x < n; ++x) {
        const float keep = px[4 * x + 3] != 0 ? 1.0f / 255.0f : 0.0f;
        for (int c = 0; c < 4; ++c) dst[4 * x + c] = static_cast<float>(px[4 * x + c]) * keep;
      }
    } else {
      const auto* px = reinterpret_cast<const float*>(src);
      for (int x = 0; x < n; ++x) {
        const bool keep = px[4 * x + 3] != 0.0f;
        for (int c = 0; c < 4; ++c) dst[4 * x + c] = keep ? px[4 * x + c] : 0.0f;
      }
    }
  }
  return out;
}

void from_scrim_image(const image::Image& composited, ImageBuffer& out, IceTEnum color_format, IceTEnum depth_format,
                      const float* background) {
  const int w = composited.width(), h = composited.height();
  out.reshape(color_format, depth_format, w, h);
  const int64_t n = out.pixels();
  SCRIM_CHECK(composited.rect() == composited.full_rect());
  const float* in = composited.floats().data();
  // A transparent black background changes nothing (⌊0·x⌋ + f = f): the plain conversion then.
  if (background && background[0] == 0 && background[1] == 0 && background[2] == 0 && background[3] == 0)
    background = nullptr;
  if (color_format == ICET_IMAGE_COLOR_RGBA_UBYTE) {
    auto* px = reinterpret_cast<IceTUByte*>(out.color());
    if (background) {
      // The background under the composite, in IceT's 8-bit arithmetic on the bytes it would hold.
      IceTUByte bg[4];
      for (int c = 0; c < 4; ++c) bg[c] = static_cast<IceTUByte>(255 * background[c]);
      for (int64_t i = 0; i < n; ++i) {
        IceTUByte f[4];
        for (int c = 0; c < 4; ++c) f[c] = to_byte(in[4 * i + c]);
        const unsigned behind = 255u - f[3];
        for (int c = 0; c < 4; ++c) px[4 * i + c] = static_cast<IceTUByte>((bg[c] * behind) / 255u + f[c]);
      }
    } else {
      for (int64_t i = 0; i < 4 * n; ++i) px[i] = to_byte(in[i]);
    }
  } else {
    auto* px = reinterpret_cast<float*>(out.color());
    if (background) {
      for (int64_t i = 0; i < n; ++i) {
        const float behind = 1.0f - in[4 * i + 3];
        for (int c = 0; c < 4; ++c) px[4 * i + c] = background[c] * behind + in[4 * i + c];
      }
    } else {
      std::memcpy(px, in, static_cast<std::size_t>(n) * 4 * sizeof(float));
    }
  }
  if (depth_format == ICET_IMAGE_DEPTH_FLOAT) std::fill_n(out.depth(), n, 1.0f);
}

}  // namespace scrim::icet
