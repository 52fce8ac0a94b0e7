// The concrete VolumeSource kinds that open_volume chooses between.
#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include "scrim/volume/volume_source.hpp"

namespace scrim::volume {

std::unique_ptr<VolumeSource> open_nrrd(const std::filesystem::path& path);
std::unique_ptr<VolumeSource> open_raw(const std::filesystem::path& path, const RawOptions& options);
// `spec` is what follows "synthetic:", e.g. "combustion:128" or "sphere:64x64x32".
std::unique_ptr<VolumeSource> open_synthetic(const std::string& spec);

}  // namespace scrim::volume
