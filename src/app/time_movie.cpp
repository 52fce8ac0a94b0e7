#include "time_movie.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "frame.hpp"
#include "movie_output.hpp"
#include "render_session.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/memory.hpp"
#include "scrim/base/strings.hpp"
#include "scrim/base/timer.hpp"
#include "scrim/comm/collective_error.hpp"
#include "scrim/image/image_io.hpp"
#include "step_prefetch.hpp"
#include "volume_loading.hpp"

namespace scrim::app {

namespace {

constexpr int kMaxPrefetch = 16;

// The volume the render names: the command line's, else the --scene file's (with its "time").
scene::VolumeSpec volume_spec(const RenderFlags& f) { return RenderSession::scene_for(f, {}).volume; }

std::string step_label(const volume::VolumeSeries& series, int64_t step) {
  return series.has_times() ? cat("step ", step, ", time ", *series.step(step).time) : cat("step ", step);
}

}  // namespace

bool TimeFlags::given() const {
  return (time_option && time_option->count() > 0) || (times_option && times_option->count() > 0);
}

void add_time_options(CLI::App& cmd, TimeFlags& f) {
  f.time_option = cmd.add_option("--time", f.time,
                                 "A time series' step to render: its time value when the series has times, else its "
                                 "index (default: the first)");
  f.times_option = cmd.add_option("--times", f.times,
                                  "A movie over a time series' steps A..B inclusive, every STEP (A:B[:STEP], indices); "
                                  "-o names a new or empty folder for PNG frames or FILE.mp4");
  cmd.add_option("--prefetch", f.prefetch, "Steps read ahead while one renders (--times; default 1, 0: none)")
      ->capture_default_str();
}

bool renders_series(const RenderFlags& r, const TimeFlags& t) {
  if (t.given()) return true;
  scene::VolumeSpec spec;
  try {
    spec = volume_spec(r);  // the command line's volume, else the scene file's
  } catch (const std::exception&) {
    return false;  // run_render reports it on every rank
  }
  if (!spec.time.empty()) return true;
  if (spec.path.empty()) return false;
  try {
    return volume::open_series(spec.path, raw_options(spec)) != nullptr;
  } catch (const std::exception&) {
    return true;  // run_time_render reports it on every rank
  }
}

volume::ValueRange series_range(const comm::Communicator& world, const volume::VolumeSeries& series,
                                const std::vector<int64_t>& steps, const scene::VolumeSpec& spec) {
  if (series.stored_range()) return *series.stored_range();
  const Vec3i dims = series.info().grid.dims;
  const int P = world.size(), me = world.rank();
  // A slab of whole z planes per rank (none for ranks beyond the planes).
  Box3i slab{{0, 0, dims.z * me / P}, {dims.x, dims.y, dims.z * (me + 1) / P}};
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  comm::collectively(world, [&] {
    for (int64_t step : steps) {
      if (slab.empty()) break;
      const LoadedVolume v = load_region(*series.open_step(step), slab, spec);
      if (v.range.lo <= v.range.hi && v.volume.voxel_count() > 0) {
        lo = std::min(lo, v.range.lo);
        hi = std::max(hi, v.range.hi);
      }
    }
  });
  lo = world.min(lo);
  hi = world.max(hi);
  return std::isfinite(lo) ? volume::ValueRange{lo, hi} : volume::ValueRange{0, 0};
}

void print_series(const volume::VolumeSeries& series, const scene::VolumeSpec& spec) {
  const int64_t n = series.size();
  std::printf("series:   %s (%s, %lld steps)\n", series.name().c_str(), series.format().c_str(), static_cast<long long>(n));
  for (int64_t s = 0; s < n; ++s) {
    if (n > 12 && s == 5) {
      std::printf("  ... %lld more\n", static_cast<long long>(n - 10));
      s = n - 5;
    }
    const volume::SeriesStep& step = series.step(s);
    if (step.time)
      std::printf("  step %-5lld time %-12g %s\n", static_cast<long long>(s), *step.time, step.name.c_str());
    else
      std::printf("  step %-5lld %s\n", static_cast<long long>(s), step.name.c_str());
  }
  std::vector<int64_t> all(static_cast<std::size_t>(n));
  for (std::size_t s = 0; s < all.size(); ++s) all[s] = static_cast<int64_t>(s);
  const volume::ValueRange r = series_range(comm::Communicator::local(), series, all, spec);
  std::printf("series range: %g .. %g (%s; every frame's transfer function spans it unless --range)\n", r.lo, r.hi,
              series.stored_range() ? "stored in the file" : "over every step");
  std::printf("first step:\n");
}

SeriesChoice choose_series(RenderFlags& f, const TimeFlags& t, const comm::Communicator& world) {
  SeriesChoice c;
  c.movie = t.times_option && t.times_option->count() > 0;
  // Every rank must step through the same frames (a rank given other steps would wait for ever).
  const std::string mine = cat(t.time, "|", t.times, "|", t.prefetch);
  comm::agree(world, world.broadcast(mine, kDisplayRank) == mine
                         ? std::string()
                         : "this rank was given other parameters than rank 0 (--time, --times or --prefetch differ); "
                           "every rank must run the same command line");
  scene::VolumeSpec spec;
  comm::collectively(world, [&] {
    spec = volume_spec(f);
    if (t.time_option && t.time_option->count() > 0 && c.movie)
      throw Error("--time picks one step and --times a movie of several; give one of them");
    if (t.prefetch < 0 || t.prefetch > kMaxPrefetch)
      throw Error(cat("--prefetch ", t.prefetch, " must be between 0 and ", kMaxPrefetch,
                      " (each step read ahead holds a brick in memory)"));
    if (spec.path.empty())
      throw Error("--time/--times need a time series as the volume (run_%04d.nrrd, out/*.vti, run.series, run.pvd, "
                  "run.h5:/step_%04d/data, run.nc:VARIABLE)");
    c.series = volume::open_series(spec.path, raw_options(spec));
    if (!c.series)
      throw Error(cat(spec.time.empty() ? "--time/--times" : "the scene's volume \"time\"", ": '", spec.path,
                      "' is a single volume, not a time series; name one as ",
                      "run_%04d.nrrd, 'out/*.vti', run.series, run.pvd, run.h5:/step_%04d/data or run.nc:VARIABLE"));
    // One step: --time, else the scene file's volume "time", else the first.
    const bool one = t.time_option && t.time_option->count() > 0;
    c.steps = c.movie ? volume::parse_step_range(t.times, c.series->size(), "--times")
              : one   ? std::vector<int64_t>{c.series->find_step(t.time, "--time")}
              : !spec.time.empty() ? std::vector<int64_t>{c.series->find_step(spec.time, "the scene's volume \"time\"")}
                                   : std::vector<int64_t>{0};
  });
  // One range for every frame, over every step of the series: a step renders the same alone
  // (--time) and in any movie.
  if (!f.given("--range") && !f.print_scene) {
    std::vector<int64_t> all(static_cast<std::size_t>(c.series->size()));
    for (std::size_t s = 0; s < all.size(); ++s) all[s] = static_cast<int64_t>(s);
    const volume::ValueRange r = series_range(world, *c.series, all, spec);
    f.series_range = std::make_pair(r.lo, r.hi);
  }
  return c;
}

void run_time_render(const RenderFlags& given, const TimeFlags& t) {
  const comm::Communicator world = comm::Communicator::world();
  const bool display = world.rank() == kDisplayRank;
  Stopwatch total;
  RenderFlags f = given;
  SeriesChoice choice = choose_series(f, t, world);
  const volume::VolumeSeries* series = choice.series.get();
  const std::vector<int64_t>& steps = choice.steps;
  const bool movie = choice.movie;
  const scene::VolumeSpec spec = volume_spec(f);
  comm::collectively(world, [&] {
    if (movie) {
      if (image::is_image_extension(f.output))
        throw Error(cat("--times renders a movie: give -o a new or empty folder for PNG frames, or FILE.mp4 (not '",
                        f.output, "')"));
    } else if (!f.print_scene && !image::is_image_extension(f.output)) {
      throw Error(cat("output '", f.output, "': unknown image extension; use .png (8-bit) or .npy (float32 RGBA)"));
    }
    check_outputs({{"output", f.output}}, series->files());
  });
  const MovieTarget target{"--output", f.output, t.fps};
  if (movie) check_movie_target(world, target);
  std::vector<NamedPath> outputs{{"--timings", f.timings}, {"--trace", f.trace}};
  if (!movie || target.mp4()) outputs.push_back({"output", f.output});
  RenderSession session(f, world, outputs, series->open_step(steps.front()));
  if (session.print_only()) return;
  if (!movie) {
    if (display) std::printf("scrim render: %s of %s (%lld steps)\n", step_label(*series, steps[0]).c_str(),
                             series->name().c_str(), static_cast<long long>(series->size()));
    Stopwatch frame_clock;
    image::Image image = render_frame(session, true);
    session.record().frame_s = frame_clock.seconds();
    session.write(f.output, image);
    session.report(f, f.output, total.seconds());
    return;
  }
  MovieOutput out(session, target, static_cast<int>(steps.size()), "scrim render");
  // The session loaded the first step; the others come through the prefetcher.
  StepPrefetcher prefetch(*series, std::vector<int64_t>(steps.begin() + 1, steps.end()), session.brick_region(), spec,
                          t.prefetch);
  Stopwatch frames_clock;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    if (i > 0) {
      LoadedVolume next;
      comm::collectively(world, [&] { next = prefetch.take(i - 1); });
      session.replace_volume(std::move(next));
    }
    prefetch.start_ahead();
    out.add(render_frame(session, true), step_label(*series, steps[i]));
  }
  const double frames_s = frames_clock.seconds();
  const double read_s = world.max(prefetch.read_seconds()), wait_s = world.max(prefetch.wait_seconds());
  const double per_step = static_cast<double>(std::max<std::size_t>(1, steps.size() - 1));
  const double brick = world.max(static_cast<double>(prefetch.brick_bytes())) / per_step;
  const double file = world.max(static_cast<double>(prefetch.file_bytes())) / per_step;
  if (display)
    std::printf("scrim render: %zu steps in %.3f s (%.2f frames/s); reading %.3f s, waited for %.3f s (%.0f%% hidden); "
                "per rank per step (slowest rank) %s read for a brick of %s\n",
                steps.size(), frames_s, static_cast<double>(steps.size()) / frames_s, read_s, wait_s,
                read_s > 0 ? std::max(0.0, 100.0 * (1.0 - wait_s / read_s)) : 100.0,
                format_bytes(static_cast<uint64_t>(file)).c_str(), format_bytes(static_cast<uint64_t>(brick)).c_str());
  session.report(f, out.finish(), total.seconds());
  out.keep();
}

}  // namespace scrim::app
