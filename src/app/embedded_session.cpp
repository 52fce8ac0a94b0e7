#include "scrim/app/embedded_session.hpp"

#include <CLI/CLI.hpp>

#include "embedded_flags.hpp"
#include "frame.hpp"
#include "render_session.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/strings.hpp"
#include "scrim/comm/collective_error.hpp"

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
  CLI::App cli{"scrim.Session", "scrim.Session"};
  comm::collectively(world, [&] {
    parse_embedded_flags(cli, f, options.args, from_array_);
    refuse_outputs(f);
  });
  session_ = std::make_unique<RenderSession>(f, world, std::vector<NamedPath>{}, std::move(source));
  session_->set_quiet(!verbose_);
}

EmbeddedSession::~EmbeddedSession() = default;

std::vector<std::string> EmbeddedSession::configure(const std::vector<std::string>& args) {
  scene::Scene next;
  comm::collectively(world_, [&] {
    RenderFlags f;
    CLI::App cli{"scrim.Session", "scrim.Session"};
    parse_embedded_flags(cli, f, args, from_array_);
    refuse_outputs(f);
    next = RenderSession::scene_for(f, from_array_ ? session_->scene().volume.path : std::string());
  });
  return session_->change_scene(next);
}

image::Image EmbeddedSession::render() { return render_frame(*session_, !verbose_); }

void EmbeddedSession::replace_volume(std::unique_ptr<volume::VolumeSource> source) {
  session_->replace_volume(std::move(source));
}

}  // namespace scrim::app
