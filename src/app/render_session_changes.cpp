// A warm RenderSession's changes: a new scene or new voxels, with only what they touch set up
// again. What each part of the scene feeds (see RenderSession's set-up steps):
//   camera                → the camera (nothing else outlives a frame's rays)
//   image size            → the buffers' memory check and the camera
//   transfer function     → the classification table and the macro cells' visibility
//   render settings       → the caster (its settings are fixed at construction); the brick too
//                           when shading widens the margin it needs
//   compositor            → a new compositor; the decomposition and brick when it sets another
//                           rank aside (DSRB's dedicated scheduler)
//   depth of field        → the focus planner
//   background            → the colour the compositor blends
// Every check `scrim render` makes on a scene is made again on the new one, on every rank, and a
// failure leaves the session as it was where it can (a failed reload leaves it unusable: the
// error says so).
#include <CLI/CLI.hpp>

#include <nlohmann/json.hpp>

#include "exact_sampling.hpp"
#ifdef SCRIM_HAVE_GL
#include "gl_pass.hpp"
#endif
#include "render_session.hpp"
#include "thread_limit.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/memory.hpp"
#include "scrim/base/strings.hpp"
#include "scrim/comm/collective_error.hpp"

namespace scrim::app {

std::vector<std::string> RenderSession::change_scene(const scene::Scene& next) {
  if (print_only_) throw InternalError("change_scene on a --print-scene session");
  // Every rank must be given the same scene (a rank that changed alone would wait for ever).
  const nlohmann::json was = scene::to_json(scene_), now = scene::to_json(next);
  const std::string mine = now.dump();
  comm::agree(world_, world_.broadcast(mine, kDisplayRank) == mine
                          ? std::string()
                          : "this rank was given another scene change than rank 0; every rank must make the same "
                            "changes in the same order");
  auto changed = [&](const char* key) { return was.value(key, nlohmann::json()) != now.value(key, nlohmann::json()); };
  const bool camera = changed("camera"), size = changed("image"), tf = changed("transfer_function"),
             settings = changed("render"), compositing = changed("compositing"), dof = changed("depth_of_field"),
             background = changed("background") || changed("transparent");
  const volume::Grid& grid = source_->info().grid;
  comm::collectively(world_, [&] {
    if (changed("volume"))
      throw Error("a session renders the volume it was opened with; replace the data with update() / replace_volume "
                  "(same grid), or open a new session for another volume");
    scene::validate(next);
    check_threads(next.render.threads, "--threads");
    if (size)
      require_memory(2 * uint64_t(next.width) * uint64_t(next.height) * 16,
                     cat("a ", next.width, "×", next.height, " image (a partial and a final RGBA float32 buffer)"),
                     "choose a smaller --size");
    if (compositing) {  // its options are read and checked before anything changes
      CLI::App parser;
      (void)compositing_flags(next.compositing, parser).options();
    }
    const scene::Camera cam = scene::make_camera(next.camera, grid.world_bounds(), next.width, next.height);
    check_exact_sampling(cam, next.camera, grid, next.render.step);
    if (tf && has_brick_) {
      const scene::TransferFunctionSpec old = scene_.transfer_function;
      scene_.transfer_function = next.transfer_function;
      try {
        (void)transfer_function();  // its range checks
      } catch (...) {
        scene_.transfer_function = old;
        throw;
      }
      scene_.transfer_function = old;
    }
  });
  std::vector<std::string> redone;
  scene_ = next;
  if (compositing) {
    comm::collectively(world_, [&] { set_up_compositor(); });
    redone.push_back("compositor");
    const int reserved = compositor_->reserved_rank(world_.size(), options_);
    if (reserved != reserved_) {
      comm::collectively(world_, [&] { decompose(); });
      redone.push_back("decomposition");
    }
  }
  if (!(brick_region() == loaded_region_)) {  // shading's wider margin, another decomposition
    load_brick();
    redone.push_back("brick");
    classify();
    redone.push_back("caster");
  } else if (settings || (!caster_ && has_brick_)) {
    classify();
    redone.push_back("caster");
  } else if (tf) {
    comm::collectively(world_, [&] {
      if (!caster_) return;
      const scene::TransferFunction function = transfer_function();
      caster_->set_transfer_function(function);
#ifdef SCRIM_HAVE_GL
      if (gl_) gl_ = std::make_unique<GlPass>(loaded_.volume, owned_, function, scene_.render);
#endif
    });
    redone.push_back("classification");
  }
  if (dof && std::find(redone.begin(), redone.end(), "caster") == redone.end()) {
    focus_.emplace(world_, grid, scene_.render.step, scene_.depth_of_field, caster_.get());
    redone.push_back("focus");
  }
  if (background) {
    set_background();
    redone.push_back("background");
  }
  if (camera || size) {
    camera_ = scene::make_camera(scene_.camera, grid.world_bounds(), scene_.width, scene_.height);
    redone.push_back(size ? "size" : "camera");
  }
  return redone;
}

void RenderSession::replace_volume(std::unique_ptr<volume::VolumeSource> source) {
  comm::collectively(world_, [&] {
    if (!source) throw InternalError("replace_volume without a source");
    const volume::Grid& a = source_->info().grid;
    const volume::Grid& b = source->info().grid;
    if (!(a.dims == b.dims) || !(a.spacing == b.spacing) || !(a.origin == b.origin))
      throw Error(cat("the new data '", source->info().name, "' lies on another grid than the session's '",
                      source_->info().name, "' (dims, spacing or origin differ); open a new session for it"));
  });
  source_ = std::move(source);
  load_brick();
  classify();
}

void RenderSession::replace_volume(LoadedVolume brick) {
  if (!has_brick_) return;
  if (!(brick.volume.region() == brick_region()) || brick.volume.type() != loaded_.volume.type())
    throw InternalError("RenderSession::replace_volume: a brick of another region or type");
  drop_caster();
  loaded_ = std::move(brick);
  record_.voxels = loaded_.volume.voxel_count();
  const scene::TransferFunction tf = transfer_function();  // over the range set up: the series'
  caster_ = std::make_unique<render::RayCaster>(loaded_.volume, owned_, tf, scene_.render);
#ifdef SCRIM_HAVE_GL
  if (scene_.renderer == "gl") gl_ = std::make_unique<GlPass>(loaded_.volume, owned_, tf, scene_.render);
#endif
  focus_.emplace(world_, source_->info().grid, scene_.render.step, scene_.depth_of_field, caster_.get());
}

}  // namespace scrim::app
