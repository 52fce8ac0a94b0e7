#include "volume_loading.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

#include "scrim/base/error.hpp"

namespace scrim::app {

std::unique_ptr<volume::VolumeSource> open_scene_volume(const scene::VolumeSpec& spec) {
  return volume::open_volume(spec.path, raw_options(spec));
}

volume::RawOptions raw_options(const scene::VolumeSpec& spec) {
  volume::RawOptions raw;
  if (spec.dims) raw.dims = Vec3i{(*spec.dims)[0], (*spec.dims)[1], (*spec.dims)[2]};
  if (!spec.type.empty()) raw.type = volume::scalar_type_from(spec.type, "--type");
  raw.endian = spec.endian;
  if (spec.spacing) raw.spacing = *spec.spacing;
  raw.header_skip = spec.header_skip;
  return raw;
}

LoadedVolume load_region(const volume::VolumeSource& source, const Box3i& box, const scene::VolumeSpec& spec) {
  LoadedVolume out;
  out.volume = source.read_region(box);
  out.range = out.volume.range();
  if (out.volume.type() == volume::ScalarType::Float32 && !(std::fabs(spec.nan_value) <= std::numeric_limits<float>::max()))
    throw Error(cat("--nan-value ", spec.nan_value, " does not fit the float32 voxels of '", source.info().name,
                    "' (at most ±3.4e38)"));
  out.non_finite = out.volume.replace_non_finite(spec.nan_value);
  if (out.non_finite > 0)
    std::fprintf(stderr,
                 "scrim: warning: '%s' holds %lld NaN/Inf voxels; they are rendered as the value %g "
                 "(choose another with --nan-value V)\n",
                 source.info().name.c_str(), static_cast<long long>(out.non_finite), spec.nan_value);
  return out;
}

}  // namespace scrim::app
