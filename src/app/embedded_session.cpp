#include "scrim/app/embedded_session.hpp"

#include <algorithm>

#include <CLI/CLI.hpp>

#include "embedded_flags.hpp"
#include "frame.hpp"
#include "render_session.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/strings.hpp"
#include "scrim/comm/collective_error.hpp"
#include "time_movie.hpp"
#include "volume_loading.hpp"

namespace scrim::app {

namespace {

void refuse_outputs(const RenderFlags& f) {
  for (const char* option : {"--output", "--timings", "--trace"})
    if (f.given(option))
      throw Error(cat(option, ": a session hands its frames back and writes no files; write the array yourself (or "
                      "use scrim.render for a one-off render)"));
}

}  // namespace

EmbeddedSession::EmbeddedSession(const EmbeddedOptions& options, std::unique_ptr<volume::VolumeSource> source,
                                 const comm::Communicator& world)
    : world_(world), verbose_(options.verbose), from_array_(source != nullptr) {
  RenderFlags f;
  TimeFlags time;
  CLI::App cli{"scrim.Session", "scrim.Session"};
  comm::collectively(world, [&] {
    parse_embedded_flags(cli, f, options.args, from_array_, &time);
    refuse_outputs(f);
  });
  if (!source && renders_series(f, time)) {  // a time series: one step at a time, over its range
    SeriesChoice choice = choose_series(f, time, world);
    comm::collectively(world, [&] {
      if (choice.movie) throw Error("times=: a session renders one step at a time; use set_time(t) for each");
      source = choice.series->open_step(choice.steps.front());
    });
    series_ = std::move(choice.series);
    series_range_ = *f.series_range;
    step_ = opened_step_ = choice.steps.front();
  }
  session_ = std::make_unique<RenderSession>(f, world, std::vector<NamedPath>{}, std::move(source));
  session_->set_quiet(!verbose_);
}

EmbeddedSession::~EmbeddedSession() = default;

std::vector<std::string> EmbeddedSession::configure(const std::vector<std::string>& args) {
  scene::Scene next;
  int64_t step = step_;
  comm::collectively(world_, [&] {
    RenderFlags f;
    TimeFlags time;
    CLI::App cli{"scrim.Session", "scrim.Session"};
    parse_embedded_flags(cli, f, args, from_array_, &time);
    refuse_outputs(f);
    if (time.given() && !series_) throw Error("time=: the session's volume is not a time series");
    if (!time.times.empty()) throw Error("times=: a session renders one step at a time; use set_time(t) for each");
    if (series_) {
      f.series_range = series_range_;
      step = time.given() ? series_->find_step(time.time, "time=") : 0;
    }
    // An array, or a series whose step the session was opened on: the name it opened.
    next = RenderSession::scene_for(f, from_array_ || series_ ? session_->scene().volume.path : std::string());
  });
  std::vector<std::string> done = session_->change_scene(next);
  // A change that re-read the brick (another decomposition, shading's wider margin) read it from
  // the source the session was opened with: it holds that step again.
  if (std::find(done.begin(), done.end(), "brick") != done.end()) step_ = opened_step_;
  if (step != step_) {
    comm::collectively(world_, [&] {
      const Box3i region = session_->brick_region();
      if (!region.empty()) session_->replace_volume(load_region(*series_->open_step(step), region, next.volume));
    });
    step_ = step;
    done.push_back("time step");
  }
  return done;
}

image::Image EmbeddedSession::render() { return render_frame(*session_, !verbose_); }

void EmbeddedSession::replace_volume(std::unique_ptr<volume::VolumeSource> source) {
  session_->replace_volume(std::move(source));
}

}  // namespace scrim::app
