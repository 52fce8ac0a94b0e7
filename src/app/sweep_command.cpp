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
#include "frame.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/files.hpp"
#include "scrim/base/strings.hpp"
#include "scrim/base/timer.hpp"
#include "scrim/comm/collective_error.hpp"

namespace scrim::app {

namespace {

namespace fs = std::filesystem;

constexpr int kMaxFrames = 10000;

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
  const bool mp4 = ends_with(f.out, ".mp4");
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
    if (!(f.fps > 0 && f.fps <= 1000)) throw Error(cat("--fps ", f.fps, " must be positive and at most 1000"));
    if (mp4 && display && !have_program("ffmpeg"))
      throw Error(cat("--out ", f.out, ": making an MP4 needs ffmpeg, which is not installed (scripts/setup installs "
                      "it); or give a directory for PNG frames"));
    if (!mp4 && fs::exists(f.out) && (!fs::is_directory(f.out) || !fs::is_empty(f.out)))
      throw Error(cat("--out ", f.out, ": ", fs::is_directory(f.out) ? "the directory is not empty" : "a file of that name exists",
                      "; give a new or empty directory for the frames, or FILE.mp4"));
    if (!mp4) {
      const fs::path parent = fs::absolute(f.out).parent_path();
      if (!fs::is_directory(parent))
        throw Error(cat("--out ", f.out, ": directory '", parent.string(), "' does not exist; create it first"));
    }
  });
  r.dof_implied = true;
  std::vector<NamedPath> outputs{{"--timings", r.timings}, {"--trace", r.trace}};
  if (mp4) outputs.push_back({"--out", f.out});
  RenderSession session(r, world, outputs);
  if (session.print_only()) return;
  const scene::DepthOfFieldSpec& d = session.scene().depth_of_field;
  comm::collectively(world, [&] {
    if (d.focus_depth || d.focus_point || d.focus_pixel || d.flip)
      throw Error("scrim sweep moves the focal plane itself; drop --focus-depth/--focus-point/--focus-pixel/--flip");
  });
  const scene::Camera& camera = session.camera();

  // Frames go to DIR, or to a scratch directory beside the MP4 that is removed afterwards.
  fs::path dir = f.out;
  std::unique_ptr<ScratchDirectory> scratch, made;
  comm::collectively(world, [&] {
    if (!display) return;
    if (mp4) {
      fs::path parent = fs::absolute(f.out).parent_path();
      std::string pattern = (parent / ".scrim-sweep-XXXXXX").string();
      if (!::mkdtemp(pattern.data())) throw Error(cat("cannot create a scratch directory in ", parent, " for the frames"));
      dir = pattern;
      scratch = std::make_unique<ScratchDirectory>(dir);
    } else if (!fs::exists(dir)) {
      // A directory this run makes goes again if the run fails (or is killed).
      fs::create_directories(dir);
      made = std::make_unique<ScratchDirectory>(dir);
    }
  });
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
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04d.png", i);
    session.write(dir / name, frame);
    if (display) progress_bar(i + 1, f.frames, lens.focal_depth);
  }
  if (mp4) {
    session.commit();  // the frames into the scratch directory, for ffmpeg
    std::unique_ptr<AtomicFile> video;
    comm::collectively(world, [&] {
      if (!display) return;
      // ffmpeg writes the video into the temporary file, which takes its name with the others.
      video = std::make_unique<AtomicFile>(f.out);
      video->close();
      // Even dimensions for yuv420p; the frame rate of the input is the video's.
      const std::string command = cat("ffmpeg -y -loglevel error -framerate ", f.fps, " -i ",
                                      quoted((dir / "frame_%04d.png").string()),
                                      " -vf 'pad=ceil(iw/2)*2:ceil(ih/2)*2' -c:v libx264 -pix_fmt yuv420p -f mp4 ",
                                      quoted(video->temp_path().string()));
      const int rc = std::system(command.c_str());
      if (rc != 0) throw Error(cat("ffmpeg failed (exit status ", rc, ") making ", f.out, " from the frames"));
    });
    session.adopt(std::move(video));
    scratch.reset();
  }
  session.report(r, mp4 ? f.out : cat(f.out, "/frame_*.png"), total.seconds());
  if (made) made->keep();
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
