// Output format by file extension.
#include "scrim/image/image_io.hpp"

#include "scrim/base/error.hpp"
#include "scrim/base/files.hpp"

namespace scrim::image {

bool is_image_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  return ext == ".png" || ext == ".npy";
}

bool is_png(const std::filesystem::path& path) { return path.extension() == ".png"; }

namespace {

void refuse_unknown_extension(const std::filesystem::path& path) {
  if (!is_image_extension(path))
    throw Error(cat("cannot write '", path.string(), "': unknown image extension '", path.extension().string(),
                    "'; use .png (8-bit) or .npy (float32 RGBA)"));
}

}  // namespace

void write_image(const std::filesystem::path& path, const Image& image, const PngOptions& options) {
  refuse_unknown_extension(path);
  AtomicFile file(path);
  write_image(file, image, options);
  file.commit();
}

void write_image(AtomicFile& file, const Image& image, const PngOptions& options) {
  refuse_unknown_extension(file.path());
  if (is_png(file.path())) return write_png(file, image, options);
  write_npy(file, image);
}

}  // namespace scrim::image
