// Writing and reading images. Output format follows the extension:
//   .png  8-bit, composited over the background, or RGBA with straight alpha when transparent;
//   .npy  float32 H×W×4 premultiplied RGBA, row 0 = top (the exact format for comparisons).
#pragma once

#include <filesystem>
#include <string>

#include "scrim/image/image.hpp"

namespace scrim {
class AtomicFile;
}

namespace scrim::image {

struct PngOptions {
  Rgba background{0, 0, 0, 1};
  bool transparent = false;  // write alpha instead of compositing over the background
  // zlib level 2 and the Up filter instead of libpng's defaults: the same pixels, encoded ~5x
  // faster into ~25% more bytes (scrim serve's still frames; BENCHMARKS.md, issue 35).
  bool fast = false;
};

void write_png(const std::filesystem::path& path, const Image& image, const PngOptions& options);
void write_npy(const std::filesystem::path& path, const Image& image);
// Reads a float32 H×W×4 .npy (C order) as a full-screen image.
Image read_npy(const std::filesystem::path& path);

// Picks the writer by extension; throws Error for extensions it does not know.
void write_image(const std::filesystem::path& path, const Image& image, const PngOptions& options);
// The same into an open output file (by its path's extension), left uncommitted: a command that
// writes several files commits them together, once all are written.
void write_image(AtomicFile& file, const Image& image, const PngOptions& options);
void write_png(AtomicFile& file, const Image& image, const PngOptions& options);
void write_npy(AtomicFile& file, const Image& image);
// The bytes write_png would write (a served frame).
std::string png_bytes(const Image& image, const PngOptions& options);
// True when write_image knows the extension of `path`.
bool is_image_extension(const std::filesystem::path& path);
bool is_png(const std::filesystem::path& path);

}  // namespace scrim::image
