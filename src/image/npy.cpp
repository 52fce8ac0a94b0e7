// NumPy .npy (format version 1.0): float32, shape (H, W, 4), C order, little endian.
#include <bit>
#include <cstring>
#include <fstream>
#include <regex>
#include <string>

#include "scrim/base/error.hpp"
#include "scrim/base/files.hpp"
#include "scrim/image/image_io.hpp"

namespace scrim::image {

static_assert(std::endian::native == std::endian::little, "the .npy writer assumes little endian");

void write_npy(const std::filesystem::path& path, const Image& image) {
  AtomicFile file(path);
  write_npy(file, image);
  file.commit();
}

void write_npy(AtomicFile& file, const Image& image) {
  std::string header = cat("{'descr': '<f4', 'fortran_order': False, 'shape': (", image.height(),
                           ", ", image.width(), ", 4), }");
  // Magic (6) + version (2) + header length (2) + header, padded with spaces to a multiple of
  // 64 bytes and ended by a newline.
  std::size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header.push_back('\n');
  std::string prefix("\x93NUMPY\x01\x00", 8);
  uint16_t len = static_cast<uint16_t>(header.size());
  prefix.push_back(static_cast<char>(len & 0xff));
  prefix.push_back(static_cast<char>(len >> 8));

  file.write(prefix.data(), prefix.size());
  file.write(header.data(), header.size());
  Image full = image.rect() == image.full_rect() ? Image() : image.expanded();
  const Image& src = full.width() ? full : image;
  file.write(src.floats().data(), src.floats().size() * sizeof(float));
}

Image read_npy(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(cat("cannot open image '", path.string(), "'"));
  char magic[10];
  if (!in.read(magic, 10) || std::memcmp(magic, "\x93NUMPY", 6) != 0)
    throw Error(cat("'", path.string(), "' is not a .npy file"));
  std::size_t header_len = 0;
  if (magic[6] == 1) {
    header_len = static_cast<uint8_t>(magic[8]) | (static_cast<uint8_t>(magic[9]) << 8);
  } else {
    char more[2];
    if (!in.read(more, 2)) throw Error(cat("'", path.string(), "': truncated .npy header"));
    header_len = static_cast<uint8_t>(magic[8]) | (static_cast<uint8_t>(magic[9]) << 8) |
                 (static_cast<uint8_t>(more[0]) << 16) | (static_cast<std::size_t>(static_cast<uint8_t>(more[1])) << 24);
  }
  std::string header(header_len, '\0');
  if (!in.read(header.data(), static_cast<std::streamsize>(header_len)))
    throw Error(cat("'", path.string(), "': truncated .npy header"));
  std::smatch m;
  if (!std::regex_search(header, m, std::regex("'descr':\\s*'<f4'")) ||
      std::regex_search(header, m, std::regex("'fortran_order':\\s*True")))
    throw Error(cat("'", path.string(), "': scrim reads only little-endian float32 C-order .npy"));
  if (!std::regex_search(header, m, std::regex("'shape':\\s*\\((\\d+),\\s*(\\d+),\\s*4\\s*,?\\)")))
    throw Error(cat("'", path.string(), "': expected shape (H, W, 4), header is ", header));
  int h = std::stoi(m[1]), w = std::stoi(m[2]);
  Image image(w, h, Rect{0, 0, w, h}, Image::Uninitialised{});
  auto bytes = static_cast<std::streamsize>(image.floats().size() * sizeof(float));
  if (!in.read(reinterpret_cast<char*>(image.floats().data()), bytes))
    throw Error(cat("'", path.string(), "': holds fewer pixels than its shape ", h, "x", w));
  return image;
}

}  // namespace scrim::image
