// VolumeSource: where voxels come from — a file (raw, NRRD) or a generator (synthetic:…).
// It knows the dataset's grid and type without reading voxels, and reads any sub-box
// (read_region) — the whole volume for one process, one brick plus ghost layer per MPI rank.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "scrim/volume/volume.hpp"

namespace scrim::volume {

struct VolumeInfo {
  Grid grid;
  ScalarType type = ScalarType::UInt8;
  std::string name;     // as given by the user: a path or synthetic:NAME
  std::string format;   // "raw", "nrrd", "synthetic"
};

class VolumeSource {
 public:
  virtual ~VolumeSource() = default;
  virtual const VolumeInfo& info() const = 0;
  // Voxels of `box` (clipped to the grid). Reads only the bytes of that box where the encoding
  // allows it (raw, detached raw); compressed data is decompressed up to the box's last byte.
  virtual Volume read_region(const Box3i& box) const = 0;
  Volume read() const { return read_region(info().grid.index_box()); }
  // Files this source reads (so that outputs never overwrite them).
  virtual std::vector<std::filesystem::path> files() const { return {}; }
};

// How to read a headerless .raw / .raw.gz file: the command line's --dims, --type, ... flags.
struct RawOptions {
  std::optional<Vec3i> dims;
  std::optional<ScalarType> type;
  std::string endian = "little";  // little | big
  Vec3d spacing{1, 1, 1};
  Vec3d origin{0, 0, 0};
  int64_t header_skip = 0;
};

// Opens `spec`: a .nrrd/.nhdr file, a .raw/.raw.gz file (with `raw` options), or
// synthetic:NAME[:N | :XxYxZ]. Throws Error naming the problem and the fix.
std::unique_ptr<VolumeSource> open_volume(const std::string& spec, const RawOptions& raw = {});

}  // namespace scrim::volume
