// scrim::Movie over app::MovieOutput without a session: each frame is the renderer's own
// render_to_file into the path MovieOutput names (so a frame is byte for byte the image
// render_to_file writes), and MovieOutput makes the movie of them. See include/scrim/movie.hpp.
#include "scrim/movie.hpp"

#include <filesystem>
#include <stdexcept>

#include "movie_output.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/strings.hpp"
#include "scrim/comm/collective_error.hpp"
#include "scrim/comm/communicator.hpp"

namespace scrim {

struct Movie::State {
  State(Renderer& r, std::string p) : renderer(r), world(r.communicator()), path(std::move(p)) {}
  Renderer& renderer;
  comm::Communicator world;  // MovieOutput holds a reference to it
  std::string path;
  int frames = 0;
  std::unique_ptr<app::MovieOutput> output;  // null once closed
};

Movie::Movie(Renderer& renderer, const std::string& path, double fps)
    : state_(std::make_unique<State>(renderer, path)) {
  if (path.empty()) throw std::invalid_argument("the movie's path is empty; give FILE.mp4 or a new or empty directory");
  if (path.find("{step}") != std::string::npos)
    throw std::invalid_argument(cat("movie ", path, ": a movie is one file or folder for all its frames (numbered in "
                                    "order); leave '{step}' out of its path"));
  if (!(fps > 0 && fps <= 1000)) throw std::invalid_argument(cat("movie frame rate ", fps, ": it must lie in (0, 1000]"));
  const app::MovieTarget target{"movie", path, fps};
  const comm::Communicator& world = state_->world;
  // The commands replace an MP4 of the same name; a simulation never replaces what exists.
  comm::collectively(world, [&] {
    if (target.mp4() && world.rank() == app::kDisplayRank && std::filesystem::exists(path))
      throw Error(cat("movie ", path, ": a file of that name exists; scrim does not overwrite it: remove it or give "
                      "another name"));
  });
  app::check_movie_target(world, target);
  state_->output = std::make_unique<app::MovieOutput>(world, target, "");
}

Movie::~Movie() = default;

void Movie::add_frame() {
  if (!state_->output) throw std::invalid_argument(cat("movie ", state_->path, " is closed; open a new one for more frames"));
  state_->renderer.render_to_file(state_->output->next_frame().string());
  state_->output->added();
  ++state_->frames;
}

std::string Movie::close() {
  if (!state_->output) throw std::invalid_argument(cat("movie ", state_->path, " is closed already"));
  const std::unique_ptr<app::MovieOutput> output = std::move(state_->output);  // closed, whatever happens next
  if (output->frames_added() == 0)
    throw Error(cat("movie ", state_->path, " has no frames: add one (add_frame, scrim_movie_add_frame) before closing; "
                    "nothing was written"));
  return output->finish();
}

bool Movie::is_open() const { return state_->output != nullptr; }
int Movie::frames() const { return state_->frames; }
const std::string& Movie::path() const { return state_->path; }

}  // namespace scrim
