// scrim render [VOLUME] [options]: one volume, one image — in one process, or sort-last under
// mpirun: every rank builds the same k-d decomposition, loads only its brick plus ghost layer,
// renders it on the global sample lattice, and the ranks composite; rank 0 (the display rank)
// writes the image.
//
// Failures: each phase (set-up, load, render, write) ends with a collective agreement, so a
// failure on any rank stops every rank with that rank's message and a non-zero exit; a failure
// inside compositing, where other ranks may be waiting for messages, aborts the job.
//
// A compositor that overlaps compositing with rendering (DSRB) gets its context from the
// bricks' expected screen rects before anyone renders, and each rank starts compositing the
// moment its own render ends: there is no agreement after rendering (a render failure aborts
// the job). The others start once every rank has rendered. A rank the compositor sets aside
// (DSRB's dedicated scheduler) gets no brick: the volume is cut into P − 1.
//
// Depth of field (--dof: slice-based, Schott et al.; --dof-reference N: thin lens) renders one
// composite per slab or lens sample; see RenderSession and render/depth_of_field.hpp.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "frame.hpp"
#include "orbit_movie.hpp"  // --frames: a movie
#include "render_flags.hpp"
#include "render_session.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/fault.hpp"
#include "scrim/base/files.hpp"
#include "scrim/base/strings.hpp"
#include "scrim/base/timer.hpp"
#include "scrim/base/trace.hpp"
#include "scrim/comm/collective_error.hpp"
#include "scrim/comm/schedule.hpp"
#include "scrim/composite/compositor.hpp"
#include "scrim/image/image_io.hpp"
#include "scrim/partition/kd_tree.hpp"
#include "scrim/render/ray_caster.hpp"
#include "scrim/scene/presets.hpp"
#include "time_movie.hpp"  // time series
#include "volume_loading.hpp"

namespace scrim::app {

namespace {

// The scene with its file names absolute: --print-scene's output is saved anywhere, and a
// scene file's relative names are read relative to its own folder.
scene::Scene portable(scene::Scene s) {
  namespace fs = std::filesystem;
  auto absolute = [](const std::string& name) { return name.empty() ? name : fs::absolute(name).lexically_normal().string(); };
  if (!s.volume.path.empty() && s.volume.path.rfind("synthetic:", 0) != 0) s.volume.path = absolute(s.volume.path);
  scene::TransferFunctionSpec& t = s.transfer_function;
  if (!t.inline_function && !scene::builtin_preset(t.preset)) {
    const auto pos = to_lower(t.preset).rfind(".json:");
    t.preset = pos == std::string::npos ? absolute(t.preset) : absolute(t.preset.substr(0, pos + 5)) + t.preset.substr(pos + 5);
  }
  if (auto p = s.compositing.options.find("params"); p != s.compositing.options.end()) p->second = absolute(p->second);
  return s;
}

void list_compositors() {
  for (const composite::CompositorInfo& c : composite::registry())
    std::printf("%-20s %s  [%s]\n", c.name.c_str(), c.description.c_str(), c.source.c_str());
}

void run_render(const RenderFlags& f) {
  const comm::Communicator world = comm::Communicator::world();
  const bool display = world.rank() == kDisplayRank;
  // A rank that listed and left alone would leave the others waiting in their first collective.
  const std::string lists = cat(f.list_presets, f.list_compositors);
  comm::agree(world, world.broadcast(lists, kDisplayRank) == lists
                         ? std::string()
                         : "this rank was given other parameters than rank 0 (--list-presets, --list-compositors); "
                           "every rank must run the same command line");
  if (f.list_presets || f.list_compositors) {
    if (display && f.list_presets)
      for (const std::string& name : scene::builtin_preset_names()) std::cout << name << "\n";
    if (display && f.list_compositors) list_compositors();
    return;
  }
  Stopwatch total;
  comm::collectively(world, [&] {
    if (f.print_scene) return;
    if (!image::is_image_extension(f.output))
      throw Error(cat("output '", f.output, "': unknown image extension; use .png (8-bit) or .npy (float32 RGBA)"));
  });
  RenderSession session(f, world, {{"output", f.output}, {"--timings", f.timings}, {"--trace", f.trace}});
  if (session.print_only()) {
    if (display) std::cout << scene::to_json(portable(session.scene())).dump(2) << "\n";
    return;
  }
  Stopwatch frame_clock;
  image::Image image = render_frame(session);
  session.record().frame_s = frame_clock.seconds();
  session.write(f.output, image);
  session.report(f, f.output, total.seconds());
}

}  // namespace

Action add_render_command(CLI::App& app) {
  auto f = std::make_shared<RenderFlags>();
  CLI::App* cmd = app.add_subcommand("render", "Render a volume to an image (PNG or float .npy), alone or under mpirun");
  add_render_options(*cmd, *f);
  // Time series (issue 36): --time T, or a movie over --times A:B (time_movie.hpp).
  auto time = std::make_shared<TimeFlags>();
  add_time_options(*cmd, *time);
  // --frames N --orbit DEG | --camera-path FILE: a movie from one warm session (orbit_movie.cpp).
  auto movie = std::make_shared<OrbitMovieFlags>();
  add_orbit_movie_options(*cmd, *movie);
  return [f, time, movie, cmd] {
    if (movie_requested(*cmd)) {
      if (time->given())
        throw Error("--frames/--orbit/--camera-path move the camera and --time/--times step through time: give one of them");
      return run_orbit_movie(*f, *movie, *cmd);
    }
    time->fps = movie->fps;  // --fps is the orbit's option, and the time movie's too
    renders_series(*f, *time) ? run_time_render(*f, *time) : run_render(*f);
  };
}

}  // namespace scrim::app
