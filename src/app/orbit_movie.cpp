#include "orbit_movie.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>

#include "camera_path.hpp"
#include "frame.hpp"
#include "movie_output.hpp"
#include "render_session.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/strings.hpp"
#include "scrim/base/timer.hpp"
#include "scrim/comm/collective_error.hpp"
#include "scrim/image/image_io.hpp"

namespace scrim::app {

namespace {

constexpr int kMaxFrames = 10000;

bool given(const CLI::App& cmd, const char* name) {
  const CLI::Option* o = cmd.get_option_no_throw(name);
  return o && o->count() > 0;
}

}  // namespace

void add_orbit_movie_options(CLI::App& cmd, OrbitMovieFlags& m) {
  cmd.add_option("--frames", m.frames, "A movie of N frames along --orbit or --camera-path, to -o DIR or FILE.mp4");
  cmd.add_option("--orbit", m.orbit, "The movie's camera turns DEG degrees about the volume's up axis (360: a full turn)");
  cmd.add_option("--camera-path", m.camera_path,
                 "The movie's cameras: key frames in a JSON file, interpolated (see docs/serve.md)");
  cmd.add_option("--fps", m.fps, "Frames per second of the movie's MP4")->capture_default_str();
}

bool movie_requested(const CLI::App& cmd) {
  return given(cmd, "--frames") || given(cmd, "--orbit") || given(cmd, "--camera-path") || given(cmd, "--fps");
}

void run_orbit_movie(const RenderFlags& f, const OrbitMovieFlags& m, const CLI::App& cmd) {
  const comm::Communicator world = comm::Communicator::world();
  Stopwatch total;
  const std::string mine = cat(m.frames, "|", m.orbit, "|", m.camera_path, "|", m.fps, "|", f.output);
  comm::agree(world, world.broadcast(mine, kDisplayRank) == mine
                         ? std::string()
                         : "this rank was given other parameters than rank 0 (--frames, --orbit, --camera-path, --fps "
                           "or --output differ); every rank must run the same command line");
  const MovieTarget target{"--output", f.output, m.fps};
  comm::collectively(world, [&] {
    if (!given(cmd, "--frames")) throw Error("--orbit, --camera-path and --fps make a movie: give --frames N too");
    if (m.frames < 1 || m.frames > kMaxFrames)
      throw Error(cat("--frames ", m.frames, " must be between 1 and ", kMaxFrames));
    if (given(cmd, "--orbit") == given(cmd, "--camera-path"))
      throw Error("--frames needs the cameras: --orbit DEG (turn about the volume) or --camera-path FILE (key frames), "
                  "one of them");
    if (f.print_scene) throw Error("--print-scene prints one scene; drop --frames");
    if (!f.given("--output") || image::is_image_extension(f.output))
      throw Error(cat("--frames writes a movie: give -o DIR (a new or empty directory for PNG frames) or -o FILE.mp4",
                      f.given("--output") ? cat(", not the image '", f.output, "'") : std::string()));
  });
  check_movie_target(world, target);
  RenderFlags r = f;
  r.output = "frame.png";  // the frames are opaque PNGs (unless --transparent)
  std::vector<NamedPath> outputs{{"--timings", r.timings}, {"--trace", r.trace}};
  if (target.mp4()) outputs.push_back({"--output", f.output});
  if (!m.camera_path.empty()) outputs.push_back({"--camera-path", m.camera_path});  // an input: never overwritten
  RenderSession session(r, world, outputs);
  std::optional<CameraPath> path;
  comm::collectively(world, [&] {
    path = m.camera_path.empty()
               ? CameraPath::orbit(session.scene().camera, m.orbit, m.frames, session.camera().at())
               : CameraPath::from_file(m.camera_path, session.scene().camera, m.frames);
  });
  MovieOutput movie(session, target, m.frames, "scrim render");
  for (int i = 0; i < m.frames; ++i) {
    scene::Scene next = session.scene();
    next.camera = path->at(i);
    session.change_scene(next);
    const RankRecord before = session.record();
    Stopwatch clock;
    const image::Image frame = render_frame(session, i > 0);
    const RankRecord& after = session.record();
    FrameTiming t{clock.seconds(), world.max(after.render_s - before.render_s),
                  world.max(after.composite_s - before.composite_s)};
    session.add_frame_timing(t);
    char status[64];
    std::snprintf(status, sizeof status, "frame %.1f ms", 1e3 * t.frame_s);
    movie.add(frame, status);
  }
  session.report(r, movie.finish(), total.seconds());
  movie.keep();
}

}  // namespace scrim::app
