// The pixels behind an IceTImage handle: width × height pixels of one colour format (RGBA
// ubyte, RGBA float, RGB float or none) and one depth format (float or none), rows from the
// bottom as in OpenGL. An image owns its pixels, or — for icetCompositeImage — reads the
// application's buffers in place (such images are for reading only, as in IceT).
#pragma once

#include <IceT.h>

#include <cstddef>
#include <cstdint>

#include "scrim/base/aligned_buffer.hpp"

namespace scrim::icet {

std::size_t color_bytes(IceTEnum color_format);  // per pixel: 4, 16, 12 or 0
std::size_t depth_bytes(IceTEnum depth_format);  // per pixel: 4 or 0

class ImageBuffer {
 public:
  ImageBuffer() = default;
  ImageBuffer(const ImageBuffer&) = delete;
  ImageBuffer& operator=(const ImageBuffer&) = delete;

  // Owns its pixels from here on (their values are left as they were or undefined).
  void reshape(IceTEnum color_format, IceTEnum depth_format, int width, int height);
  // Reads `color` and `depth` (either may be null when its format is none) in place.
  void view(IceTEnum color_format, IceTEnum depth_format, int width, int height, const void* color, const void* depth);

  IceTEnum color_format() const { return color_format_; }
  IceTEnum depth_format() const { return depth_format_; }
  int width() const { return width_; }
  int height() const { return height_; }
  int64_t pixels() const { return int64_t{width_} * height_; }
  bool read_only() const { return viewing_; }

  // Null where the format is none (and, for writing, in an image that reads the application's).
  std::byte* color() { return read_only() || !color_bytes(color_format_) ? nullptr : color_.data(); }
  const std::byte* color() const {
    if (!color_bytes(color_format_)) return nullptr;
    return read_only() ? view_color_ : color_.data();
  }
  float* depth() { return read_only() || !depth_bytes(depth_format_) ? nullptr : reinterpret_cast<float*>(depth_.data()); }
  const float* depth() const {
    if (!depth_bytes(depth_format_)) return nullptr;
    return read_only() ? view_depth_ : reinterpret_cast<const float*>(depth_.data());
  }

  IceTImage handle() const { return IceTImage{const_cast<ImageBuffer*>(this)}; }
  // The buffer behind a handle; null for a null image; throws IceTFailure for a handle that is
  // not an image.
  static const ImageBuffer* of(IceTImage image);

 private:
  static constexpr uint32_t kMark = 0x5C121CE6;
  uint32_t mark_ = kMark;
  IceTEnum color_format_ = ICET_IMAGE_COLOR_NONE, depth_format_ = ICET_IMAGE_DEPTH_NONE;
  int width_ = 0, height_ = 0;
  AlignedBuffer<std::byte> color_, depth_;
  bool viewing_ = false;
  const std::byte* view_color_ = nullptr;
  const float* view_depth_ = nullptr;
};

}  // namespace scrim::icet
