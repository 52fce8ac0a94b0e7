// scrim::Movie: a renderer's frames as a movie — FILE.mp4 (made by ffmpeg) or a new or empty
// directory of PNG frames (frame_0000.png, ...), exactly what `scrim render --frames` and
// `scrim sweep` write (app::MovieOutput). A simulation opens it once, adds a frame every few
// steps and closes it at the end. The movie appears at close(), whole, or not at all: a movie
// destroyed unclosed, or one whose close() fails, leaves nothing behind (its frames wait in a
// scratch directory beside the target until then). Nothing that exists is overwritten.
//
// Every call is collective over the renderer's communicator and fails on every rank alike
// (exceptions as Renderer's: scrim::Error, std::invalid_argument for a wrong argument or a call
// out of order).
#pragma once

#include <memory>
#include <string>

#include "scrim/renderer.hpp"

namespace scrim {

class Movie {
 public:
  // `path`: FILE.mp4 (its directory exists, the file does not; ffmpeg on rank 0) or a directory
  // that is new (its parent exists) or empty. `fps`: the MP4's frame rate, in (0, 1000]. The
  // renderer must outlive the movie.
  Movie(Renderer& renderer, const std::string& path, double fps = 10);
  ~Movie();
  Movie(const Movie&) = delete;
  Movie& operator=(const Movie&) = delete;

  // Renders the renderer's blocks as they are now (its camera, transfer function and options) as
  // the movie's next frame: the same image as render_to_file(FRAME.png).
  void add_frame();
  // Writes the movie (ffmpeg for an MP4; the frames into the folder) and returns its path. The
  // movie is closed afterwards, also when this fails (then nothing of it stays). A movie needs a
  // frame at least.
  std::string close();

  bool is_open() const;
  int frames() const;              // added so far
  const std::string& path() const;  // as given

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace scrim
