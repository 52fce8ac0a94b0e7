// IceT's image accessors (icetImageGet*, icetImageCopy*), with IceT's checks and conversions:
// asking a float image for bytes is an error, and copying converts (ubyte ↔ float by 255, RGB
// float gets alpha 1 and loses it).
#include "image.hpp"

#include <cstring>

#include "diagnostics.hpp"
#include "scrim/base/error.hpp"

namespace scrim::icet {

std::size_t color_bytes(IceTEnum f) {
  switch (f) {
    case ICET_IMAGE_COLOR_RGBA_UBYTE: return 4;
    case ICET_IMAGE_COLOR_RGBA_FLOAT: return 16;
    case ICET_IMAGE_COLOR_RGB_FLOAT: return 12;
    default: return 0;
  }
}

std::size_t depth_bytes(IceTEnum f) { return f == ICET_IMAGE_DEPTH_FLOAT ? 4 : 0; }

void ImageBuffer::reshape(IceTEnum color_format, IceTEnum depth_format, int width, int height) {
  color_format_ = color_format;
  depth_format_ = depth_format;
  width_ = width;
  height_ = height;
  viewing_ = false;
  view_color_ = nullptr;
  view_depth_ = nullptr;
  const auto n = static_cast<std::size_t>(pixels());
  if (color_.size() < n * color_bytes(color_format)) color_ = AlignedBuffer<std::byte>(n * color_bytes(color_format));
  if (depth_.size() < n * depth_bytes(depth_format)) depth_ = AlignedBuffer<std::byte>(n * depth_bytes(depth_format));
}

void ImageBuffer::view(IceTEnum color_format, IceTEnum depth_format, int width, int height, const void* color,
                       const void* depth) {
  color_format_ = color_format;
  depth_format_ = depth_format;
  width_ = width;
  height_ = height;
  viewing_ = true;
  view_color_ = static_cast<const std::byte*>(color);
  view_depth_ = static_cast<const float*>(depth);
}

const ImageBuffer* ImageBuffer::of(IceTImage image) {
  if (image.opaque_internals == nullptr) return nullptr;
  const auto* b = static_cast<const ImageBuffer*>(image.opaque_internals);
  if (b->mark_ != kMark) throw IceTFailure(ICET_SANITY_CHECK_FAIL, "Detected invalid image header.");
  return b;
}

namespace {

IceTEnum color_format_of(IceTImage image) {
  const ImageBuffer* b = ImageBuffer::of(image);
  return b ? b->color_format() : ICET_IMAGE_COLOR_NONE;
}

IceTEnum depth_format_of(IceTImage image) {
  const ImageBuffer* b = ImageBuffer::of(image);
  return b ? b->depth_format() : ICET_IMAGE_DEPTH_NONE;
}

std::string hex(IceTEnum e) { return cat("0x", std::hex, std::uppercase, e); }

const void* color_pixels(IceTImage image, bool want_float) {
  const IceTEnum f = color_format_of(image);
  const bool ok = want_float ? (f == ICET_IMAGE_COLOR_RGBA_FLOAT || f == ICET_IMAGE_COLOR_RGB_FLOAT)
                             : f == ICET_IMAGE_COLOR_RGBA_UBYTE;
  if (!ok)
    throw IceTFailure(ICET_INVALID_OPERATION, cat("Color format ", hex(f), " is not of type ", want_float ? "float." : "ubyte."));
  return ImageBuffer::of(image)->color();
}

const float* depth_pixels(IceTImage image) {
  const IceTEnum f = depth_format_of(image);
  if (f != ICET_IMAGE_DEPTH_FLOAT) throw IceTFailure(ICET_INVALID_OPERATION, cat("Depth format ", hex(f), " is not of type float."));
  return ImageBuffer::of(image)->depth();
}

// The writable pixels of an image; an image that reads the application's buffers is an error
// to write, as in IceT (the pointer is still returned).
template <typename T>
T* writable(IceTImage image, const void* pixels) {
  if (pixels && ImageBuffer::of(image)->read_only())
    raise_error(ICET_SANITY_CHECK_FAIL, "Images of pointers are for reading only.");
  return static_cast<T*>(const_cast<void*>(pixels));
}

}  // namespace

}  // namespace scrim::icet

using namespace scrim::icet;

IceTImage icetImageNull(void) { return IceTImage{nullptr}; }
IceTBoolean icetImageIsNull(const IceTImage image) { return image.opaque_internals == nullptr ? ICET_TRUE : ICET_FALSE; }

IceTEnum icetImageGetColorFormat(const IceTImage image) {
  return guarded(ICET_IMAGE_COLOR_NONE, [&] { return color_format_of(image); });
}
IceTEnum icetImageGetDepthFormat(const IceTImage image) {
  return guarded(ICET_IMAGE_DEPTH_NONE, [&] { return depth_format_of(image); });
}
IceTSizeType icetImageGetWidth(const IceTImage image) {
  return guarded(0, [&] {
    const ImageBuffer* b = ImageBuffer::of(image);
    return b ? b->width() : 0;
  });
}
IceTSizeType icetImageGetHeight(const IceTImage image) {
  return guarded(0, [&] {
    const ImageBuffer* b = ImageBuffer::of(image);
    return b ? b->height() : 0;
  });
}
IceTSizeType icetImageGetNumPixels(const IceTImage image) {
  return guarded(0, [&] {
    const ImageBuffer* b = ImageBuffer::of(image);
    return b ? static_cast<IceTSizeType>(b->pixels()) : 0;
  });
}

const IceTUByte* icetImageGetColorcub(const IceTImage image) {
  return guarded<const IceTUByte*>(nullptr, [&] { return static_cast<const IceTUByte*>(color_pixels(image, false)); });
}
IceTUByte* icetImageGetColorub(IceTImage image) {
  return guarded<IceTUByte*>(nullptr, [&] { return writable<IceTUByte>(image, color_pixels(image, false)); });
}
const IceTUInt* icetImageGetColorcui(const IceTImage image) {
  return reinterpret_cast<const IceTUInt*>(icetImageGetColorcub(image));
}
IceTUInt* icetImageGetColorui(IceTImage image) { return reinterpret_cast<IceTUInt*>(icetImageGetColorub(image)); }
const IceTFloat* icetImageGetColorcf(const IceTImage image) {
  return guarded<const IceTFloat*>(nullptr, [&] { return static_cast<const IceTFloat*>(color_pixels(image, true)); });
}
IceTFloat* icetImageGetColorf(IceTImage image) {
  return guarded<IceTFloat*>(nullptr, [&] { return writable<IceTFloat>(image, color_pixels(image, true)); });
}
const IceTFloat* icetImageGetDepthcf(const IceTImage image) {
  return guarded<const IceTFloat*>(nullptr, [&] { return depth_pixels(image); });
}
IceTFloat* icetImageGetDepthf(IceTImage image) {
  return guarded<IceTFloat*>(nullptr, [&] { return writable<IceTFloat>(image, depth_pixels(image)); });
}

void icetImageCopyColorub(const IceTImage image, IceTUByte* out, IceTEnum out_format) {
  guarded([&] {
    const IceTEnum in_format = color_format_of(image);
    if (out_format != ICET_IMAGE_COLOR_RGBA_UBYTE)
      throw IceTFailure(ICET_INVALID_ENUM, scrim::cat("Color format ", hex(in_format), " is not of type ubyte."));
    if (in_format == ICET_IMAGE_COLOR_NONE) throw IceTFailure(ICET_INVALID_OPERATION, "Input image has no color data.");
    const ImageBuffer& b = *ImageBuffer::of(image);
    const int64_t n = b.pixels();
    if (in_format == ICET_IMAGE_COLOR_RGBA_UBYTE) {
      std::memcpy(out, b.color(), static_cast<std::size_t>(4 * n));
      return;
    }
    // Float to bytes truncates, as IceT's (IceTUByte)(255*c).
    const auto* in = reinterpret_cast<const float*>(b.color());
    const int channels = in_format == ICET_IMAGE_COLOR_RGBA_FLOAT ? 4 : 3;
    for (int64_t i = 0; i < n; ++i) {
      for (int c = 0; c < channels; ++c) out[4 * i + c] = static_cast<IceTUByte>(255 * in[channels * i + c]);
      if (channels == 3) out[4 * i + 3] = 255;
    }
  });
}

void icetImageCopyColorf(const IceTImage image, IceTFloat* out, IceTEnum out_format) {
  guarded([&] {
    const IceTEnum in_format = color_format_of(image);
    if (out_format != ICET_IMAGE_COLOR_RGBA_FLOAT && out_format != ICET_IMAGE_COLOR_RGB_FLOAT)
      throw IceTFailure(ICET_INVALID_ENUM, scrim::cat("Color format ", hex(out_format), " is not of type float."));
    if (in_format == ICET_IMAGE_COLOR_NONE) throw IceTFailure(ICET_INVALID_OPERATION, "Input image has no color data.");
    const ImageBuffer& b = *ImageBuffer::of(image);
    const int64_t n = b.pixels();
    if (in_format == out_format) {
      std::memcpy(out, b.color(), static_cast<std::size_t>(n) * color_bytes(in_format));
      return;
    }
    const int out_channels = out_format == ICET_IMAGE_COLOR_RGBA_FLOAT ? 4 : 3;
    if (in_format == ICET_IMAGE_COLOR_RGBA_UBYTE) {
      const auto* in = reinterpret_cast<const IceTUByte*>(b.color());
      for (int64_t i = 0; i < n; ++i)
        for (int c = 0; c < out_channels; ++c) out[out_channels * i + c] = static_cast<IceTFloat>(in[4 * i + c]) / 255.0f;
      return;
    }
    const auto* in = reinterpret_cast<const float*>(b.color());
    const int in_channels = in_format == ICET_IMAGE_COLOR_RGBA_FLOAT ? 4 : 3;
    for (int64_t i = 0; i < n; ++i) {
      for (int c = 0; c < 3; ++c) out[out_channels * i + c] = in[in_channels * i + c];
      if (out_channels == 4) out[4 * i + 3] = 1.0f;
    }
  });
}

void icetImageCopyDepthf(const IceTImage image, IceTFloat* out, IceTEnum out_format) {
  guarded([&] {
    if (out_format != ICET_IMAGE_DEPTH_FLOAT)
      throw IceTFailure(ICET_INVALID_ENUM, scrim::cat("Depth format ", hex(out_format), " is not of type float."));
    if (depth_format_of(image) == ICET_IMAGE_DEPTH_NONE) throw IceTFailure(ICET_INVALID_OPERATION, "Input image has no depth data.");
    const ImageBuffer& b = *ImageBuffer::of(image);
    std::memcpy(out, b.depth(), static_cast<std::size_t>(b.pixels()) * sizeof(float));
  });
}
