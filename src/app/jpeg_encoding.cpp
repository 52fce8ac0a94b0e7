#include "jpeg_encoding.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "scrim/base/error.hpp"
#include "scrim/base/strings.hpp"

#ifdef SCRIM_HAVE_JPEG
#include <csetjmp>

#include <jpeglib.h>
#endif

namespace scrim::app {

#ifndef SCRIM_HAVE_JPEG

bool jpeg_available() { return false; }

std::string jpeg_bytes(const image::Image&, image::Rgba, int) {
  throw Error("this scrim was built without libjpeg (install libjpeg62-turbo-dev and build again)");
}

#else

bool jpeg_available() { return true; }

namespace {

// libjpeg's default error handler calls exit(): ours jumps back out instead.
struct ErrorJump {
  jpeg_error_mgr manager;
  std::jmp_buf back;
  char message[JMSG_LENGTH_MAX] = {};
};

[[noreturn]] void jump_out(j_common_ptr info) {
  auto* e = reinterpret_cast<ErrorJump*>(info->err);
  (*info->err->format_message)(info, e->message);
  std::longjmp(e->back, 1);
}

uint8_t to_byte(float v) { return static_cast<uint8_t>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)); }

// The pixels over the background as 8-bit RGB rows (what libjpeg reads).
std::vector<uint8_t> opaque_rgb(const image::Image& image, image::Rgba bg) {
  const int w = image.width(), h = image.height();
  std::vector<uint8_t> rgb(static_cast<std::size_t>(w) * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const image::Rgba p = image.at(x, y);
      const float t = 1.0f - p.a;
      uint8_t* out = rgb.data() + (static_cast<std::size_t>(y) * w + x) * 3;
      out[0] = to_byte(p.r + t * bg.r);
      out[1] = to_byte(p.g + t * bg.g);
      out[2] = to_byte(p.b + t * bg.b);
    }
  return rgb;
}

}  // namespace

std::string jpeg_bytes(const image::Image& image, image::Rgba background, int quality) {
  const int w = image.width(), h = image.height();
  if (w <= 0 || h <= 0) throw Error(cat("cannot encode an empty image (", w, "x", h, ") as JPEG"));
  const std::vector<uint8_t> rgb = opaque_rgb(image, background);
  jpeg_compress_struct info{};
  ErrorJump error;
  info.err = jpeg_std_error(&error.manager);
  error.manager.error_exit = jump_out;
  unsigned char* buffer = nullptr;  // libjpeg's, grown as it writes; freed below
  unsigned long size = 0;
  if (setjmp(error.back)) {
    jpeg_destroy_compress(&info);
    std::free(buffer);
    throw Error(cat("JPEG encoding failed: ", error.message));
  }
  jpeg_create_compress(&info);
  jpeg_mem_dest(&info, &buffer, &size);
  info.image_width = static_cast<JDIMENSION>(w);
  info.image_height = static_cast<JDIMENSION>(h);
  info.input_components = 3;
  info.in_color_space = JCS_RGB;
  jpeg_set_defaults(&info);
  jpeg_set_quality(&info, std::clamp(quality, 1, 100), TRUE);
  info.dct_method = JDCT_ISLOW;
  jpeg_start_compress(&info, TRUE);
  while (info.next_scanline < info.image_height) {
    JSAMPROW row = const_cast<JSAMPROW>(rgb.data() + static_cast<std::size_t>(info.next_scanline) * w * 3);
    jpeg_write_scanlines(&info, &row, 1);
  }
  jpeg_finish_compress(&info);
  std::string out(reinterpret_cast<const char*>(buffer), size);
  jpeg_destroy_compress(&info);
  std::free(buffer);
  return out;
}

#endif

}  // namespace scrim::app
