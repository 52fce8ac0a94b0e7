// ServedVolume: what `scrim serve` shows — one volume, or a time series (any form `scrim render
// --time` takes) with the step its session holds now. A request for another step reads only this
// rank's brick of it (brick_region, load_region) into the session (replace_volume); the transfer
// function keeps the series' range, so a step served looks as `scrim render SERIES --time T`.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "render_flags.hpp"
#include "render_session.hpp"
#include "time_movie.hpp"
#include "scrim/comm/communicator.hpp"
#include "scrim/volume/volume_series.hpp"

namespace scrim::app {

class ServedVolume {
 public:
  // Collective. A time series when `flags.volume` names one (or --time is given: its step is the
  // first shown); then sets flags.series_range to the series' range unless --range is given.
  ServedVolume(RenderFlags& flags, const TimeFlags& time, const comm::Communicator& world);

  // The first step's reader, for the RenderSession (null for a single volume: it opens its own).
  std::unique_ptr<volume::VolumeSource> take_first_source() { return std::move(first_); }

  bool is_series() const { return series_ != nullptr; }
  int64_t steps() const { return series_ ? series_->size() : 1; }
  int64_t first_step() const { return first_step_; }
  int64_t step() const { return step_; }

  // Collective, every rank the same step: the session holds `step` (read unless it holds it
  // already). Returns the seconds spent reading (the slowest rank's). On an Error (a missing or
  // corrupt step, on any rank) every rank throws it and the session keeps the step it had.
  double show(RenderSession& session, int64_t step);
  // After change_scene re-read the brick (another decomposition, shading's wider margin): the
  // session read it from the source it was opened with, the first step, and holds that one now.
  void session_reloaded() { step_ = first_step_; }

  // For /info: the step count, each step's time (null without times), the step shown first.
  nlohmann::json info() const;
  // The `scrim render` options that pick the current step (--time and its value); none for a
  // single volume.
  std::vector<std::string> time_options() const;

 private:
  std::unique_ptr<volume::VolumeSeries> series_;
  std::unique_ptr<volume::VolumeSource> first_;
  scene::VolumeSpec spec_;
  int64_t first_step_ = 0, step_ = 0;
  const comm::Communicator& world_;
};

}  // namespace scrim::app
