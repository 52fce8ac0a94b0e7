// scrim render VOLUME --frames N (--orbit DEG | --camera-path FILE) -o DIR|FILE.mp4: a movie of
// the volume seen along a camera path, rendered by one warm session (loaded, decomposed and
// classified once; each frame changes only the camera), written through MovieOutput (PNG frames
// or an MP4) with a progress bar, and --timings per frame. Under mpirun like `scrim render`.
// Frame i equals `scrim render` with frame i's camera.
#pragma once

#include <optional>
#include <string>

#include "render_flags.hpp"

namespace CLI {
class App;
}

namespace scrim::app {

struct OrbitMovieFlags {
  int frames = 0;  // 0: one image, no movie
  double orbit = 0;
  std::string camera_path;
  double fps = 10;
};

void add_orbit_movie_options(CLI::App& cmd, OrbitMovieFlags& movie);
// Whether the command line asks for a movie (--frames, --orbit or --camera-path).
bool movie_requested(const CLI::App& cmd);
void run_orbit_movie(const RenderFlags& render, const OrbitMovieFlags& movie, const CLI::App& cmd);

}  // namespace scrim::app
