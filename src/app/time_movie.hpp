// `scrim render SERIES`: one step of a time series (--time T; step 0 when not given), or a movie
// over steps A..B (--times A:B[:STEP], -o DIR|FILE.mp4) through MovieOutput, with the bricks of
// the next steps read while the current one renders and composites (--prefetch N, 1 by default).
// The transfer function spans the series' range — from the format's metadata (NetCDF
// actual_range/valid_range) or one pass over the steps, each rank reading a slab of each — so
// that a step renders the same alone and in the movie; --range sets it.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "render_flags.hpp"
#include "scrim/comm/communicator.hpp"
#include "scrim/volume/volume_series.hpp"

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace scrim::app {

struct TimeFlags {
  std::string time, times;
  int prefetch = 1;
  double fps = 5;
  CLI::Option *time_option = nullptr, *times_option = nullptr;
  bool given() const;  // --time or --times on the command line
};

// Registers --time, --times and --prefetch on `scrim render`.
void add_time_options(CLI::App& cmd, TimeFlags& flags);

// Whether this command renders a time series: --time/--times given, or the volume names one.
bool renders_series(const RenderFlags& render, const TimeFlags& time);

void run_time_render(const RenderFlags& render, const TimeFlags& time);

struct SeriesChoice {
  std::unique_ptr<volume::VolumeSeries> series;
  std::vector<int64_t> steps;  // --times' steps, or the one of --time (step 0 without either)
  bool movie = false;          // --times
};
// Collective: the series `f.volume` names and the steps asked for, their options checked; sets
// f.series_range (the series' range) unless --range is given. Also scrim.render(SERIES, time=T).
SeriesChoice choose_series(RenderFlags& f, const TimeFlags& time, const comm::Communicator& world);

// The range of every step in `steps` (each rank reads 1/P of each step: a slab of z planes),
// or the series' stored range. Collective.
volume::ValueRange series_range(const comm::Communicator& world, const volume::VolumeSeries& series,
                                const std::vector<int64_t>& steps, const scene::VolumeSpec& spec);

// scrim info SERIES: its form, steps (with times) and range, before the first step's description.
void print_series(const volume::VolumeSeries& series, const scene::VolumeSpec& spec);

}  // namespace scrim::app
