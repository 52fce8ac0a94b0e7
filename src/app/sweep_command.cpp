// scrim sweep VOLUME [render options] --frames N --out DIR|FILE.mp4: the focal-plane sweep of
// ch. 3's dynamic stimuli. Depth-of-field frames (slice-based, or the thin-lens reference with
// --dof-reference) with the focal plane moving from the front of the volume to the back and
// back to the front; PNG frames in DIR (frame_0000.png, ...), or an MP4 made by ffmpeg. A
// progress bar on the terminal while it renders. Works under mpirun like `scrim render`.
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>

#include "commands.hpp"
#include "render_flags.hpp"
#include "render_session.hpp"
#include "frame.hpp"
#include "movie_output.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/files.hpp"
#include "scrim/base/strings.hpp"
#include "scrim/base/timer.hpp"
#include "scrim/comm/collective_error.hpp"

namespace scrim::app {

namespace {

constexpr int kMaxFrames = 10000;

struct SweepFlags {
  RenderFlags render;
  int frames = 85;
  double fps = 5;  // 85 frames at 5 per second: the study's 17 s
  std::string out;
};

// The focal plane's place in frame i of n, from 0 (front) to 1 (back) and back to 0: a
// triangle wave that reaches the back at frame n / 2 (two frames: front, back).
double sweep_position(int i, int n) {
  const int back = n / 2;
  return i <= back ? static_cast<double>(i) / back : static_cast<double>(n - 1 - i) / std::max(1, n - 1 - back);
}

void run_sweep(SweepFlags& f) {
  const comm::Communicator world = comm::Communicator::world();
  const bool display = world.rank() == kDisplayRank;
  RenderFlags& r = f.render;
  Stopwatch total;
  const MovieTarget target{"--out", f.out, f.fps};
  // Every rank renders the same frames (a rank given other --frames would wait for ever).
  const std::string mine = cat(f.frames, "|", f.fps, "|", f.out);
  comm::agree(world, world.broadcast(mine, kDisplayRank) == mine
                         ? std::string()
                         : "this rank was given other parameters than rank 0 (--frames, --fps or --out differ); every "
                           "rank must run the same command line");
  comm::collectively(world, [&] {
    if (f.frames < 2 || f.frames > kMaxFrames)
      throw Error(cat("--frames ", f.frames, " must be between 2 (front and back) and ", kMaxFrames,
                      " (each frame is a depth-of-field render; the study's sweep has 85)"));
  });
  check_movie_target(world, target);
  r.dof_implied = true;
  std::vector<NamedPath> outputs{{"--timings", r.timings}, {"--trace", r.trace}};
  if (target.mp4()) outputs.push_back({"--out", f.out});
  RenderSession session(r, world, outputs);
  if (session.print_only()) return;
  const scene::DepthOfFieldSpec& d = session.scene().depth_of_field;
  comm::collectively(world, [&] {
    if (d.focus_depth || d.focus_point || d.focus_pixel || d.flip)
      throw Error("scrim sweep moves the focal plane itself; drop --focus-depth/--focus-point/--focus-pixel/--flip");
  });
  const scene::Camera& camera = session.camera();
  MovieOutput movie(session, target, f.frames, "scrim sweep");
  auto [near, far] = session.focus().depth_range(camera);
  if (!camera.orthographic()) near = std::max(near, 1e-6 * far);
  const double aperture = d.aperture ? *d.aperture : session.focus().default_aperture(camera, 0.5 * (near + far));
  if (display)
    std::printf("scrim sweep: %d frames, focal depth %.4g → %.4g → %.4g, aperture %.4g%s\n", f.frames, near, far, near,
                aperture, d.aperture ? "" : " (default)");
  std::fflush(stdout);
  for (int i = 0; i < f.frames; ++i) {
    const render::Lens lens{aperture, near + (far - near) * sweep_position(i, f.frames)};
    const image::Image frame = d.thin_lens() ? session.render_thin_lens(camera, lens, *d.reference_samples)
                                             : session.render_depth_of_field(camera, lens, slab_blur(d, camera.height()));
    char status[48];
    std::snprintf(status, sizeof status, "focal depth %.4g", lens.focal_depth);
    movie.add(frame, status);
  }
  session.report(r, movie.finish(), total.seconds());
  movie.keep();
}

}  // namespace

Action add_sweep_command(CLI::App& app) {
  auto f = std::make_shared<SweepFlags>();
  CLI::App* cmd = app.add_subcommand(
      "sweep", "Focal-plane sweep: depth-of-field frames, the focal plane front → back → front (PNG frames or MP4)");
  add_render_options(*cmd, f->render);
  // The frames go to --out: render's -o/--output would be ignored here, so -o means --out.
  cmd->remove_option(f->render.opts.at("--output"));
  f->render.opts.erase("--output");
  cmd->add_option("--frames", f->frames, "Frames in the sweep")->capture_default_str();
  cmd->add_option("--fps", f->fps, "Frames per second of the MP4 (85 frames at 5 fps: the study's 17 s)")
      ->capture_default_str();
  cmd->add_option("-o,--out", f->out, "A new or empty directory for PNG frames, or FILE.mp4 (needs ffmpeg)")->required();
  return [f] { run_sweep(*f); };
}

}  // namespace scrim::app
