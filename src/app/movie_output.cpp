#include "movie_output.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include "scrim/base/error.hpp"
#include "scrim/base/strings.hpp"
#include "scrim/comm/collective_error.hpp"

namespace scrim::app {

namespace {

namespace fs = std::filesystem;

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

// On a terminal the bar redraws in place; in a log, a line every tenth of the frames.
void progress_bar(const std::string& label, int done, int total, const std::string& status) {
  const int width = 30, filled = done * width / total;
  const bool tty = ::isatty(2);
  if (!tty && done != total && done % std::max(1, total / 10) != 0) return;
  std::fprintf(stderr, "%s%s [%s%s] %d/%d frames%s%s%s", tty ? "\r" : "", label.c_str(),
               std::string(static_cast<std::size_t>(filled), '#').c_str(),
               std::string(static_cast<std::size_t>(width - filled), '.').c_str(), done, total,
               status.empty() ? "" : ", ", status.c_str(), tty && done != total ? "" : "\n");
  std::fflush(stderr);
}

std::string frame_name(int i) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%04d.png", i);
  return name;
}

}  // namespace

bool MovieTarget::mp4() const { return ends_with(out, ".mp4"); }

void check_movie_target(const comm::Communicator& world, const MovieTarget& t) {
  comm::collectively(world, [&] {
    if (!(t.fps > 0 && t.fps <= 1000)) throw Error(cat("--fps ", t.fps, " must be positive and at most 1000"));
    if (t.mp4() && world.rank() == kDisplayRank && !have_program("ffmpeg"))
      throw Error(cat(t.option, " ", t.out, ": making an MP4 needs ffmpeg, which is not installed (scripts/setup installs "
                      "it); or give a directory for PNG frames"));
    if (!t.mp4() && fs::exists(t.out) && (!fs::is_directory(t.out) || !fs::is_empty(t.out)))
      throw Error(cat(t.option, " ", t.out, ": ",
                      fs::is_directory(t.out) ? "the directory is not empty" : "a file of that name exists",
                      "; give a new or empty directory for the frames, or FILE.mp4"));
    const fs::path parent = fs::absolute(t.out).parent_path();
    if (!fs::is_directory(parent))
      throw Error(cat(t.option, " ", t.out, ": directory '", parent.string(), "' does not exist; create it first"));
  });
}

MovieOutput::MovieOutput(RenderSession& session, MovieTarget target, int frames, std::string label)
    : session_(&session), world_(session.world()), target_(std::move(target)), frames_(frames), label_(std::move(label)),
      dir_(target_.out) {
  comm::collectively(world_, [&] {
    if (world_.rank() != kDisplayRank) return;
    if (target_.mp4()) {
      make_scratch();
    } else if (!fs::exists(dir_)) {
      // A directory this run makes goes again if the run fails (or is killed).
      fs::create_directories(dir_);
      made_ = std::make_unique<ScratchDirectory>(dir_);
    }
  });
}

MovieOutput::MovieOutput(const comm::Communicator& world, MovieTarget target, std::string label)
    : world_(world), target_(std::move(target)), label_(std::move(label)) {
  comm::collectively(world_, [&] {
    if (world_.rank() == kDisplayRank) make_scratch();
  });
  dir_ = world_.broadcast(dir_.string(), kDisplayRank);
}

void MovieOutput::make_scratch() {
  const fs::path parent = fs::absolute(target_.out).parent_path();
  std::string pattern = (parent / ".scrim-frames-XXXXXX").string();
  if (!::mkdtemp(pattern.data())) throw Error(cat("cannot create a scratch directory in ", parent, " for the frames"));
  dir_ = pattern;
  scratch_ = std::make_unique<ScratchDirectory>(dir_);
}

MovieOutput::~MovieOutput() = default;

void MovieOutput::add(const image::Image& frame, const std::string& status) {
  SCRIM_CHECK(session_ != nullptr);
  session_->write(next_frame(), frame);
  added(status);
}

std::filesystem::path MovieOutput::next_frame() const { return dir_ / frame_name(added_); }

void MovieOutput::added(const std::string& status) {
  ++added_;
  if (world_.rank() == kDisplayRank && !label_.empty()) progress_bar(label_, added_, std::max(frames_, added_), status);
}

std::string MovieOutput::finish() {
  const std::string frames = cat(target_.out, "/frame_*.png");
  if (!target_.mp4() && session_) return frames;
  if (session_) session_->commit();  // the frames into the scratch directory, for ffmpeg
  std::unique_ptr<AtomicFile> video;
  comm::collectively(world_, [&] {
    if (world_.rank() != kDisplayRank) return;
    if (!target_.mp4()) {  // without a session: the frames from the scratch directory into the folder
      fs::create_directories(target_.out);
      for (int i = 0; i < added_; ++i) fs::rename(dir_ / frame_name(i), fs::path(target_.out) / frame_name(i));
      return;
    }
    // ffmpeg writes the video into the temporary file, which takes its name with the others.
    video = std::make_unique<AtomicFile>(target_.out);
    video->close();
    // Even dimensions for yuv420p; the frame rate of the input is the video's.
    const std::string command = cat("ffmpeg -y -loglevel error -framerate ", target_.fps, " -i ",
                                    quoted((dir_ / "frame_%04d.png").string()),
                                    " -vf 'pad=ceil(iw/2)*2:ceil(ih/2)*2' -c:v libx264 -pix_fmt yuv420p -f mp4 ",
                                    quoted(video->temp_path().string()));
    const int rc = std::system(command.c_str());
    if (rc != 0) throw Error(cat("ffmpeg failed (exit status ", rc, ") making ", target_.out, " from the frames"));
    if (!session_) video->commit();
  });
  if (session_) session_->adopt(std::move(video));
  scratch_.reset();
  return target_.mp4() ? target_.out : frames;
}

void MovieOutput::keep() {
  if (made_) made_->keep();
}

}  // namespace scrim::app
