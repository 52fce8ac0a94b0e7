#include <filesystem>

#include "scrim/base/strings.hpp"
#include "volume_sources.hpp"

namespace scrim::volume {

std::unique_ptr<VolumeSource> open_volume(const std::string& spec, const RawOptions& raw) {
  if (spec.rfind("synthetic:", 0) == 0) return open_synthetic(spec.substr(10));
  namespace fs = std::filesystem;
  fs::path path(spec);
  std::error_code ec;
  if (!fs::exists(path, ec))
    throw Error(cat("volume '", spec, "' does not exist; give a .nrrd, .nhdr, .raw or .raw.gz file, ",
                    "or synthetic:box|sphere|marschner-lobb|combustion[:N]"));
  if (fs::is_directory(path, ec))
    throw Error(cat("volume '", spec, "' is a directory; give a volume file inside it"));
  std::string lower = to_lower(spec);
  auto ends = [&](const char* s) {
    std::string_view e(s);
    return lower.size() >= e.size() && lower.compare(lower.size() - e.size(), e.size(), e) == 0;
  };
  if (ends(".nrrd") || ends(".nhdr")) return open_nrrd(path);
  if (ends(".raw") || ends(".raw.gz") || ends(".bin") || ends(".dat") || raw.dims)
    return open_raw(path, raw);
  throw Error(cat("volume '", spec, "': unknown file type; scrim reads .nrrd, .nhdr, .raw and .raw.gz ",
                  "(for any other headerless file, give --dims and --type)"));
}

}  // namespace scrim::volume
