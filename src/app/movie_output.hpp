// MovieOutput: the frames of a movie — PNG files (frame_0000.png, ...) in a new or empty
// directory, or an MP4 that ffmpeg makes from them — written through a RenderSession, with a
// progress bar on the terminal. `scrim sweep` writes its focal-plane sweep through it; any command
// that renders a sequence of frames can.
//
// Nothing is left behind on failure: a directory this run made goes again, the MP4's frames go
// to a scratch directory beside it that is always removed, and the MP4 is renamed into place with
// the session's other outputs.
//
// Without a RenderSession (scrim::Movie, whose renderer sets up a session per frame), the caller
// writes each frame itself where next_frame() says; the frames of a PNG folder then wait in the
// scratch directory too, and finish() moves them into the folder.
#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include "render_session.hpp"
#include "scrim/base/files.hpp"
#include "scrim/comm/communicator.hpp"

namespace scrim::app {

struct MovieTarget {
  std::string option = "--out";  // the option that names it, for messages
  std::string out;               // DIR or FILE.mp4
  double fps = 5;                // the MP4's frame rate
  bool mp4() const;
};

// The checks of a movie's target, on every rank, before anything is loaded (collective: a failure
// stops every rank): fps, ffmpeg for an MP4, a new or empty directory whose parent exists.
void check_movie_target(const comm::Communicator& world, const MovieTarget& target);

class MovieOutput {
 public:
  // Collective. `frames`: how many will come (for the progress bar); `label`: the bar's name.
  MovieOutput(RenderSession& session, MovieTarget target, int frames, std::string label);
  // Collective, without a session: frames written by the caller (next_frame(), added()); no
  // progress bar when `label` is empty.
  MovieOutput(const comm::Communicator& world, MovieTarget target, std::string label);
  ~MovieOutput();
  MovieOutput(const MovieOutput&) = delete;
  MovieOutput& operator=(const MovieOutput&) = delete;

  // Collective: the next frame (final image on the display rank); `status` ends its progress line.
  void add(const image::Image& frame, const std::string& status = "");
  // Without a session: where the next frame goes (a PNG, the same path on every rank); the caller
  // writes it there whole, then calls added().
  std::filesystem::path next_frame() const;
  void added(const std::string& status = "");
  int frames_added() const { return added_; }
  // Collective, after the last frame: ffmpeg makes the MP4. Returns what was written, for
  // RenderSession::report(), which renames it into place.
  std::string finish();
  // After report(): the directory of PNG frames stays.
  void keep();

 private:
  void make_scratch();  // on the display rank: dir_, a new directory beside the target

  RenderSession* session_ = nullptr;  // null: the caller writes the frames
  const comm::Communicator& world_;
  MovieTarget target_;
  int frames_ = 0, added_ = 0;
  std::string label_;
  std::filesystem::path dir_;  // where the PNG frames go
  std::unique_ptr<ScratchDirectory> scratch_, made_;
};

}  // namespace scrim::app
