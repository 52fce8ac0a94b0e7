#include <filesystem>

#include "scrim/base/strings.hpp"
#include "scrim/volume/volume_series.hpp"
#include "volume_sources.hpp"

namespace scrim::volume {

std::unique_ptr<VolumeSource> open_volume(const std::string& spec, const RawOptions& raw) {
  if (spec.rfind("synthetic:", 0) == 0) return open_synthetic(spec.substr(10));
  // A time series (volume_series.hpp) stands for its first step here; `scrim render --time`
  // and the movie over --times pick others.
  if (std::unique_ptr<VolumeSeries> series = open_series(spec, raw)) return series->open_step(0);
  namespace fs = std::filesystem;
  std::string lower_spec = to_lower(spec);
  // FILE.h5:/path/to/dataset (also .hdf5, .he5, .nc4); FILE.vti:ARRAY names a point-data array;
  // FILE.nc:VARIABLE a NetCDF variable.
  for (const char* ext : {".h5:", ".hdf5:", ".he5:", ".nc4:", ".vti:", ".nc:"}) {
    std::size_t at = lower_spec.rfind(ext);
    if (at == std::string::npos) continue;
    std::size_t colon = at + std::string_view(ext).size() - 1;
    fs::path file(spec.substr(0, colon));
    std::string inner = spec.substr(colon + 1);
    std::error_code ec;
    if (!fs::exists(file, ec))
      throw Error(cat("volume '", spec, "': the file '", file.string(), "' does not exist"));
    if (std::string_view(ext) == ".vti:") return open_vti(file, inner);
    if (std::string_view(ext) == ".nc:") return open_netcdf(file, inner);
    return open_hdf5(file, inner);
  }
  fs::path path(spec);
  std::error_code ec;
  if (!fs::exists(path, ec))
    throw Error(cat("volume '", spec, "' does not exist; give a .nrrd, .nhdr, .vti, .h5[:/dataset], .nc[:VARIABLE], .raw or .raw.gz file, ",
                    "or synthetic:box|sphere|marschner-lobb|combustion[:N]"));
  if (fs::is_directory(path, ec))
    throw Error(cat("volume '", spec, "' is a directory; give a volume file inside it"));
  std::string lower = to_lower(spec);
  auto ends = [&](const char* s) {
    std::string_view e(s);
    return lower.size() >= e.size() && lower.compare(lower.size() - e.size(), e.size(), e) == 0;
  };
  if (ends(".nrrd") || ends(".nhdr")) return open_nrrd(path);
  if (ends(".vti")) return open_vti(path);
  if (ends(".nc")) return open_netcdf(path, "");
  if (ends(".h5") || ends(".hdf5") || ends(".he5") || ends(".nc4")) return open_hdf5(path, "");
  if (ends(".raw") || ends(".raw.gz") || ends(".bin") || ends(".dat") || raw.dims)
    return open_raw(path, raw);
  throw Error(cat("volume '", spec, "': unknown file type; scrim reads .nrrd, .nhdr, .vti, .h5 (.hdf5), .raw and .raw.gz ",
                  "(for any other headerless file, give --dims and --type)"));
}

}  // namespace scrim::volume
