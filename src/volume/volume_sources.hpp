// The concrete VolumeSource kinds that open_volume chooses between.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <vector>
#include <string>

#include "scrim/volume/volume_source.hpp"

namespace scrim::volume {

std::unique_ptr<VolumeSource> open_nrrd(const std::filesystem::path& path);
std::unique_ptr<VolumeSource> open_raw(const std::filesystem::path& path, const RawOptions& options);
// `spec` is what follows "synthetic:", e.g. "combustion:128" or "sphere:64x64x32".
std::unique_ptr<VolumeSource> open_synthetic(const std::string& spec);
// VTK XML ImageData (.vti): point data; ascii, binary (base64) or appended (raw or base64);
// zlib-compressed or not. `array`: the point-data array to read (empty: the active scalars, or
// the first array).
std::unique_ptr<VolumeSource> open_vti(const std::filesystem::path& path, const std::string& array = "");
// An HDF5 dataset (`dataset` like "/path/to/data"; empty: the file's only 3-D dataset). Each
// read_region is a hyperslab read of just that box.
std::unique_ptr<VolumeSource> open_hdf5(const std::filesystem::path& path, const std::string& dataset);
// Whether this build reads HDF5 (libhdf5 found at configure time).
bool hdf5_available();

// Time series (volume_series.cpp). One time step of a (time, Z, Y, X) HDF5 dataset; every
// dataset's path in an HDF5 file; the time steps of `dataset` when it is 4-D with time first,
// else 0.
std::unique_ptr<VolumeSource> open_hdf5_step(const std::filesystem::path& path, const std::string& dataset,
                                             int64_t step);
std::vector<std::string> hdf5_dataset_paths(const std::filesystem::path& path);
int64_t hdf5_time_steps(const std::filesystem::path& path, const std::string& dataset);

// A NetCDF variable (netcdf_source.cpp): `variable` empty names the file's only volume.
struct NetcdfVariable {
  std::string name;           // FILE.nc:VARIABLE
  int64_t steps = 0;          // time steps; 0: a plain (z, y, x) volume
  std::vector<double> times;  // the time coordinate's values, when it has one
  std::optional<ValueRange> stored_range;  // actual_range or valid_range
};
NetcdfVariable inspect_netcdf(const std::filesystem::path& path, const std::string& variable);
// `step`: required for a variable with a time dimension, refused for one without.
std::unique_ptr<VolumeSource> open_netcdf(const std::filesystem::path& path, const std::string& variable,
                                          std::optional<int64_t> step = std::nullopt);
bool netcdf_available();

}  // namespace scrim::volume
