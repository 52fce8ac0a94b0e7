// scrim sweep VOLUME [render options] --frames N --out DIR|FILE.mp4: the focal-plane sweep of
// ch. 3's dynamic stimuli. Depth-of-field frames (slice-based, or the thin-lens reference with
// --dof-reference) with the focal plane moving from the front of the volume to the back and
// back to the front; PNG frames in DIR (frame_0000.png, ...), or an MP4 made by ffmpeg. A
// progress bar on the terminal while it renders. Works under mpirun like `scrim render`.
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>

#include "commands.hpp"
#include "render_flags.hpp"
#include "render_session.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/strings.hpp"
#include "scrim/base/timer.hpp"
#include "scrim/comm/collective_error.hpp"

namespace scrim::app {

namespace {

namespace fs = std::filesystem;

struct SweepFlags {
  RenderFlags render;
  int frames = 85;
  double fps = 5;  // 85 frames at 5 per second: the study's 17 s
  std::string out;
};

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

bool have_program(const std::string& name) {
  const char* path = std::getenv("PATH");
  if (!path) return false;
  for (const std::string& dir : split(path, ":"))
    if (::access((fs::path(dir) / name).c_str(), X_OK) == 0) return true;
  return false;
}

// Single quotes for /bin/sh.
std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

void progress_bar(int done, int total, double depth) {
  const int width = 30, filled = done * width / total;
  const bool tty = ::isatty(2);
  if (!tty && done != total && done % std::max(1, total / 10) != 0) return;
  std::fprintf(stderr, "%sscrim sweep [%s%s] %d/%d frames, focal depth %.4g%s", tty ? "\r" : "",
               std::string(static_cast<std::size_t>(filled), '#').c_str(),
               std::string(static_cast<std::size_t>(width - filled), '.').c_str(), done, total, depth,
               tty && done != total ? "" : "\n");
  std::fflush(stderr);
}

void run_sweep(SweepFlags& f) {
  const comm::Communicator world = comm::Communicator::world();
  const bool display = world.rank() == kDisplayRank;
  RenderFlags& r = f.render;
  Stopwatch total;
  const bool mp4 = ends_with(f.out, ".mp4");
  comm::collectively(world, [&] {
    if (f.frames < 2) throw Error(cat("--frames ", f.frames, " must be at least 2 (front and back)"));
    if (!(f.fps > 0) || !std::isfinite(f.fps)) throw Error(cat("--fps ", f.fps, " must be positive"));
    if (r.given("--focus-depth") || r.given("--focus-point") || r.given("--focus-pixel") || r.flip)
      throw Error("scrim sweep moves the focal plane itself; drop --focus-depth/--focus-point/--focus-pixel/--flip");
    r.check_lens_values();
    if (mp4 && display && !have_program("ffmpeg"))
      throw Error(cat("--out ", f.out, ": making an MP4 needs ffmpeg, which is not installed (scripts/setup installs "
                      "it); or give a directory for PNG frames"));
    if (!mp4 && fs::exists(f.out) && (!fs::is_directory(f.out) || !fs::is_empty(f.out)))
      throw Error(cat("--out ", f.out, ": ", fs::is_directory(f.out) ? "the directory is not empty" : "a file of that name exists",
                      "; give a new or empty directory for the frames, or FILE.mp4"));
  });
  r.dof = r.dof_reference == 0;
  RenderSession session(r, world, {fs::path(f.out)});
  if (session.print_only()) return;
  const scene::Camera& camera = session.camera();

  // Frames go to DIR, or to a scratch directory beside the MP4 that is removed afterwards.
  fs::path dir = f.out;
  comm::collectively(world, [&] {
    if (!display) return;
    if (mp4) {
      fs::path parent = fs::absolute(f.out).parent_path();
      std::string pattern = (parent / ".scrim-sweep-XXXXXX").string();
      if (!::mkdtemp(pattern.data())) throw Error(cat("cannot create a scratch directory in ", parent, " for the frames"));
      dir = pattern;
    } else {
      fs::create_directories(dir);
    }
  });
  auto [near, far] = session.depth_range(camera);
  if (!camera.orthographic()) near = std::max(near, 1e-6 * far);
  const double aperture = r.given("--aperture") ? r.aperture : session.default_aperture(camera, 0.5 * (near + far));
  if (display)
    std::printf("scrim sweep: %d frames, focal depth %.4g → %.4g → %.4g, aperture %.4g%s\n", f.frames, near, far, near,
                aperture, r.given("--aperture") ? "" : " (default)");
  std::fflush(stdout);
  for (int i = 0; i < f.frames; ++i) {
    // Front → back → front: a triangle wave over the frames.
    const double u = 1 - std::fabs(1 - 2.0 * i / (f.frames - 1));
    const render::Lens lens{aperture, near + (far - near) * u};
    const image::Image frame = r.dof_reference > 0 ? session.render_thin_lens(camera, lens, r.dof_reference)
                                                   : session.render_depth_of_field(camera, lens, r.slab_blur(camera.height()));
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04d.png", i);
    session.write(dir / name, frame);
    if (display) progress_bar(i + 1, f.frames, lens.focal_depth);
  }
  comm::collectively(world, [&] {
    if (!display || !mp4) return;
    // Even dimensions for yuv420p; the frame rate of the input is the video's.
    const std::string command = cat("ffmpeg -y -loglevel error -framerate ", f.fps, " -i ",
                                    quoted((dir / "frame_%04d.png").string()),
                                    " -vf 'pad=ceil(iw/2)*2:ceil(ih/2)*2' -c:v libx264 -pix_fmt yuv420p ", quoted(f.out));
    const int rc = std::system(command.c_str());
    std::error_code ignored;
    fs::remove_all(dir, ignored);
    if (rc != 0) throw Error(cat("ffmpeg failed (exit status ", rc, ") making ", f.out, " from the frames"));
  });
  session.report(r, mp4 ? f.out : cat(f.out, "/frame_*.png"), total.seconds());
}

}  // namespace

Action add_sweep_command(CLI::App& app) {
  auto f = std::make_shared<SweepFlags>();
  CLI::App* cmd = app.add_subcommand(
      "sweep", "Focal-plane sweep: depth-of-field frames, the focal plane front → back → front (PNG frames or MP4)");
  add_render_options(*cmd, f->render);
  cmd->add_option("--frames", f->frames, "Frames in the sweep")->capture_default_str();
  cmd->add_option("--fps", f->fps, "Frames per second of the MP4 (85 frames at 5 fps: the study's 17 s)")
      ->capture_default_str();
  cmd->add_option("--out", f->out, "A new or empty directory for PNG frames, or FILE.mp4 (needs ffmpeg)")->required();
  return [f] { run_sweep(*f); };
}

}  // namespace scrim::app
