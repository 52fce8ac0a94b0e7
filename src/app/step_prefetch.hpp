// StepPrefetcher: the bricks of a series' next steps read in the background (a thread per step
// in flight, at most `depth` ahead) while the current step renders and composites. Each read is
// this rank's region only, through the step's ordinary reader, with load_region's checks.
//
// Readers that are not thread-safe (HDF5, NetCDF) hold their own lock, so a read in flight never
// races another; nothing else reads while a movie renders.
#pragma once

#include <cstdint>
#include <deque>
#include <future>
#include <vector>

#include "scrim/base/box.hpp"
#include "scrim/scene/scene.hpp"
#include "scrim/volume/volume_series.hpp"
#include "volume_loading.hpp"

namespace scrim::app {

class StepPrefetcher {
 public:
  // `steps`: the order they are taken in; `region`: this rank's (empty: nothing is read).
  StepPrefetcher(const volume::VolumeSeries& series, std::vector<int64_t> steps, Box3i region,
                 const scene::VolumeSpec& spec, int depth);
  ~StepPrefetcher();
  StepPrefetcher(const StepPrefetcher&) = delete;
  StepPrefetcher& operator=(const StepPrefetcher&) = delete;

  // Starts reading up to `depth` steps after the last one taken (call when rendering begins).
  void start_ahead();
  // Step `steps[index]`'s brick: waits for its read, or reads it now when none was started.
  // Rethrows the read's Error (naming the step).
  LoadedVolume take(std::size_t index);

  double read_seconds() const { return read_s_; }  // spent reading, in the background or not
  double wait_seconds() const { return wait_s_; }  // of which the caller waited for
  int64_t brick_bytes() const { return bytes_; }      // of the bricks taken (with ghost layers)
  int64_t file_bytes() const { return file_bytes_; }  // read from their files (Linux; else 0)

 private:
  struct Read {
    LoadedVolume loaded;
    double seconds = 0;
    int64_t file_bytes = 0;
  };
  Read read(int64_t step) const;

  const volume::VolumeSeries& series_;
  std::vector<int64_t> steps_;
  Box3i region_;
  scene::VolumeSpec spec_;
  int depth_;
  std::size_t next_ = 0;  // the next index to start reading
  std::deque<std::future<Read>> in_flight_;  // indices next_ - size() .. next_ - 1
  double read_s_ = 0, wait_s_ = 0;
  int64_t bytes_ = 0, file_bytes_ = 0;
};

}  // namespace scrim::app
