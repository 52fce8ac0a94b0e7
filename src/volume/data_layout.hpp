// DataLayout: where the voxels of a raw-like dataset lie in files — the part that headerless raw
// and NRRD share. The voxels, x fastest, form one logical stream cut into consecutive pieces of
// `elements_per_file` voxels, piece f in files[f] (one file for most data; one per slice for
// NRRD's "data file: quarter.%d 1 93 1").
#pragma once

#include <bit>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "scrim/volume/volume.hpp"

namespace scrim::volume {

enum class Encoding { Raw, Gzip, Ascii };

struct DataLayout {
  std::vector<std::filesystem::path> files;
  Encoding encoding = Encoding::Raw;
  std::endian endian = std::endian::little;
  ScalarType type = ScalarType::UInt8;
  Vec3i dims;
  int64_t elements_per_file = 0;
  int64_t start_offset = 0;  // where the data part of files[0] begins (after an attached header)
  int64_t line_skip = 0;     // text lines skipped at the start of each file's data part
  int64_t byte_skip = 0;     // bytes skipped after those lines; -1: the data ends the file (raw)
  std::string source;        // for messages: the header or raw file the user named
  std::string byte_skip_name = "'byte skip:'";  // for messages: what set byte_skip (--header-skip for raw files)
};

// Checks that every file exists and holds exactly the bytes the layout needs (raw encoding;
// compressed and text data are checked while reading, here only for room: gzip inflates at most
// 1032-fold, text holds at most a value per two bytes). Throws Error with the sizes.
void check_layout(const DataLayout& layout);

// Reads the voxels of `box` (inside the grid) into a Volume of `grid`, in native byte order.
Volume read_layout_region(const DataLayout& layout, const Grid& grid, const Box3i& box);

}  // namespace scrim::volume
