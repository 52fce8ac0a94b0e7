// VolumeSeries: the time steps of a simulation run, each a volume of the same grid and type.
// Named like a volume (docs/time-series.md):
//   run_%04d.nrrd, out/*.vti           files by a printf pattern or a glob, in numeric order
//   run.vti.series, run.pvd            ParaView's .series JSON and .pvd collections (with times)
//   run.h5:/step_%04d/density          one HDF5 dataset per step
//   run.h5:/density                    a 4-D HDF5 dataset, time first: (T, Z, Y, X)
//   run.nc:VARIABLE                    a NetCDF variable with a time dimension (time, z, y, x)
// A step opens as an ordinary VolumeSource, so each rank reads only its brick of each step.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "scrim/volume/volume_source.hpp"

namespace scrim::volume {

struct SeriesStep {
  std::string name;            // what messages call it: a file, FILE:/dataset, FILE.nc:VAR (step 3)
  std::optional<double> time;  // from a .series/.pvd collection or a time coordinate
};

class VolumeSeries {
 public:
  using Opener = std::function<std::unique_ptr<VolumeSource>(int64_t step)>;
  // Opens step 0 (its header) to learn the series' grid and type.
  VolumeSeries(std::string name, std::string format, std::vector<SeriesStep> steps, Opener open,
               std::vector<std::filesystem::path> files, std::optional<ValueRange> stored_range = std::nullopt);

  const std::string& name() const { return name_; }
  const std::string& format() const { return format_; }  // "file pattern", "ParaView .series", ...
  int64_t size() const { return static_cast<int64_t>(steps_.size()); }
  const SeriesStep& step(int64_t t) const { return steps_.at(static_cast<std::size_t>(t)); }
  bool has_times() const { return steps_.front().time.has_value(); }
  // Step 0's grid and type, which every step shares.
  const VolumeInfo& info() const { return first_; }
  // The value range the format stores for the whole variable (NetCDF actual_range/valid_range).
  const std::optional<ValueRange>& stored_range() const { return stored_range_; }
  // Every file the series reads (so that outputs never overwrite them).
  const std::vector<std::filesystem::path>& files() const { return files_; }

  // Step t's reader (its header read, no voxels). Throws Error naming the step when its grid or
  // type differs from step 0's, or it cannot be opened.
  std::unique_ptr<VolumeSource> open_step(int64_t t) const;
  // The step `text` names for `option`: with times a time value (to within 1e-9 of the span),
  // else a step index.
  int64_t find_step(const std::string& text, const std::string& option) const;

 private:
  std::string name_, format_;
  std::vector<SeriesStep> steps_;
  Opener open_;
  std::vector<std::filesystem::path> files_;
  std::optional<ValueRange> stored_range_;
  VolumeInfo first_;
};

// The series `spec` names, or nullptr when it names a single volume. Throws Error naming the
// problem (no file matches, a step missing, a collection that cannot be read).
std::unique_ptr<VolumeSeries> open_series(const std::string& spec, const RawOptions& raw = {});

// Steps A..B inclusive every STEP, from --times "A:B[:STEP]" (indices) on a series of n steps.
std::vector<int64_t> parse_step_range(const std::string& text, int64_t n, const std::string& option);

}  // namespace scrim::volume
