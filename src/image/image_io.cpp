// Output format by file extension.
#include "scrim/image/image_io.hpp"

#include "scrim/base/error.hpp"

namespace scrim::image {

bool is_image_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  return ext == ".png" || ext == ".npy";
}

bool is_png(const std::filesystem::path& path) { return path.extension() == ".png"; }

void write_image(const std::filesystem::path& path, const Image& image, const PngOptions& options) {
  std::string ext = path.extension().string();
  if (ext == ".png") return write_png(path, image, options);
  if (ext == ".npy") return write_npy(path, image);
  throw Error(cat("cannot write '", path.string(), "': unknown image extension '", ext,
                  "'; use .png (8-bit) or .npy (float32 RGBA)"));
}

}  // namespace scrim::image
