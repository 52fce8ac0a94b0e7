// PNG output through libpng, written atomically (no partial file on failure).
#include <png.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <cmath>
#include <csetjmp>
#include <string>
#include <vector>

#include "scrim/base/error.hpp"
#include "scrim/base/files.hpp"
#include "scrim/image/image_io.hpp"

namespace scrim::image {

namespace {

uint8_t to_byte(float v) {
  v = std::clamp(v, 0.0f, 1.0f);
  return static_cast<uint8_t>(std::lround(v * 255.0f));
}

}  // namespace

void write_png(const std::filesystem::path& path, const Image& image, const PngOptions& options) {
  AtomicFile file(path);
  write_png(file, image, options);
  file.commit();
}

namespace {

void append_bytes(png_structp png, png_bytep data, png_size_t n) {
  static_cast<std::string*>(png_get_io_ptr(png))->append(reinterpret_cast<const char*>(data), n);
}

// Into `stream`, or (null) appended to `memory`; `what` names the target in messages.
void encode(const Image& image, const PngOptions& options, FILE* stream, std::string* memory, const std::string& what) {
  const int w = image.width(), h = image.height();
  if (w <= 0 || h <= 0) throw Error(cat("cannot write an empty image (", w, "x", h, ") to PNG"));
  const int channels = options.transparent ? 4 : 3;
  std::vector<uint8_t> bytes(static_cast<std::size_t>(w) * h * channels);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      Rgba p = image.at(x, y);
      uint8_t* out = bytes.data() + (static_cast<std::size_t>(y) * w + x) * channels;
      if (options.transparent) {
        // PNG stores straight (not premultiplied) colour.
        float inv = p.a > 0 ? 1.0f / p.a : 0.0f;
        out[0] = to_byte(p.r * inv);
        out[1] = to_byte(p.g * inv);
        out[2] = to_byte(p.b * inv);
        out[3] = to_byte(p.a);
      } else {
        float t = 1.0f - p.a;
        out[0] = to_byte(p.r + t * options.background.r);
        out[1] = to_byte(p.g + t * options.background.g);
        out[2] = to_byte(p.b + t * options.background.b);
      }
    }

  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_write_struct(&png, &info);
    throw Error("libpng could not start (out of memory?)");
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    const int error = errno;  // a failed fwrite's (ENOSPC, EFBIG), when libpng gave up on one
    throw Error(cat("writing PNG ", what, " failed", error ? cat(": ", std::strerror(error)) : std::string()));
  }
  errno = 0;
  if (stream) png_init_io(png, stream);
  else png_set_write_fn(png, memory, append_bytes, nullptr);
  if (options.fast) {
    png_set_compression_level(png, 2);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_UP);
  }
  png_set_IHDR(png, info, static_cast<png_uint_32>(w), static_cast<png_uint_32>(h), 8,
               options.transparent ? PNG_COLOR_TYPE_RGBA : PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < h; ++y)
    png_write_row(png, bytes.data() + static_cast<std::size_t>(y) * w * channels);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
}

}  // namespace

void write_png(AtomicFile& file, const Image& image, const PngOptions& options) {
  encode(image, options, file.stream(), nullptr, cat("'", file.path().string(), "'"));
}

std::string png_bytes(const Image& image, const PngOptions& options) {
  std::string out;
  encode(image, options, nullptr, &out, "into memory");
  return out;
}

}  // namespace scrim::image
