// From the scene's volume description to a reader, and loading with the checks users need
// (NaN/Inf voxels reported and replaced).
#pragma once

#include <memory>

#include "scrim/scene/scene.hpp"
#include "scrim/volume/volume_source.hpp"

namespace scrim::app {

std::unique_ptr<volume::VolumeSource> open_scene_volume(const scene::VolumeSpec& spec);
// How a headerless raw file of `spec` reads (--dims, --type, ...): also for each step of a series.
volume::RawOptions raw_options(const scene::VolumeSpec& spec);

struct LoadedVolume {
  volume::Volume volume;
  volume::ValueRange range;  // of the finite voxels
  int64_t non_finite = 0;    // NaN/Inf voxels replaced by spec.nan_value
};

// Reads `box` and replaces non-finite voxels, warning on stderr when there were any.
LoadedVolume load_region(const volume::VolumeSource& source, const Box3i& box, const scene::VolumeSpec& spec);

}  // namespace scrim::app
