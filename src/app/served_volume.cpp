#include "served_volume.hpp"

#include "scrim/base/strings.hpp"
#include "scrim/base/timer.hpp"
#include "scrim/comm/collective_error.hpp"
#include "volume_loading.hpp"

namespace scrim::app {

ServedVolume::ServedVolume(RenderFlags& flags, const TimeFlags& time, const comm::Communicator& world)
    : world_(world) {
  if (!renders_series(flags, time)) return;
  SeriesChoice choice = choose_series(flags, time, world);
  series_ = std::move(choice.series);
  first_step_ = step_ = choice.steps.front();
  comm::collectively(world, [&] { first_ = series_->open_step(step_); });
  scene::Scene s;
  apply_flags(flags, s);
  spec_ = s.volume;
}

double ServedVolume::show(RenderSession& session, int64_t step) {
  if (step == step_) return 0;
  Stopwatch clock;
  const Box3i region = session.brick_region();
  LoadedVolume brick;
  comm::collectively(world_, [&] {
    if (!series_) throw Error("the server shows a single volume: it has no other time step");
    if (!region.empty()) brick = load_region(*series_->open_step(step), region, spec_);
  });
  if (!region.empty()) session.replace_volume(std::move(brick));
  step_ = step;
  return world_.max(clock.seconds());
}

nlohmann::json ServedVolume::info() const {
  nlohmann::json times = nlohmann::json::array();
  for (int64_t t = 0; series_ && t < series_->size(); ++t)
    times.push_back(series_->step(t).time ? nlohmann::json(*series_->step(t).time) : nlohmann::json(nullptr));
  return {{"steps", steps()}, {"times", times}, {"first_step", first_step_}};
}

std::vector<std::string> ServedVolume::time_options() const {
  if (!series_) return {};
  const volume::SeriesStep& s = series_->step(step_);
  return {"--time", s.time ? precise(*s.time) : cat(step_)};
}

}  // namespace scrim::app
