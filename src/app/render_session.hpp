// RenderSession: a volume set up for rendering on every rank — the scene and its checks, the
// k-d decomposition, this rank's brick loaded, the transfer function and the compositor — and
// the frames rendered from it: ray cast, sliced, with slice-based depth of field (one composite
// per slab) or the thin-lens reference (one composite per lens sample). `scrim render` renders
// one frame, `scrim sweep` many. Its pieces: FocusPlanner (focus_planning.hpp) places the focal
// plane, GlPass (gl_pass.hpp) runs --renderer gl, and session_outputs.cpp writes the outputs.
//
// Every method is collective unless it says otherwise. Failures before compositing end in a
// collective agreement (every rank stops with the failing rank's message); a failure inside
// compositing, where other ranks may be waiting for messages, aborts the job.
#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "scrim/gpu/device.hpp"
#include "render_flags.hpp"
#include "scrim/base/files.hpp"
#include "scrim/base/trace.hpp"
#include "scrim/comm/communicator.hpp"
#include "scrim/composite/compositor.hpp"
#include "scrim/partition/kd_tree.hpp"
#include "scrim/render/depth_of_field.hpp"
#include "scrim/render/ray_caster.hpp"
#include "scrim/scene/scene.hpp"
#include "scrim/volume/volume_source.hpp"
#include "focus_planning.hpp"
#include "part_renderer.hpp"
#include "volume_loading.hpp"

namespace scrim::app {

class GlPass;

constexpr int kDisplayRank = 0;

// What one rank measured (summed over the composites of a frame); all-gathered for --timings.
struct RankRecord {
  double load_s = 0, render_s = 0, composite_s = 0, write_s = 0;
  // On the display rank's clock, from its start (see clock_offset), and how far that may be off.
  double render_end_s = 0, composite_end_s = 0, clock_uncertainty_s = 0;
  int64_t bytes_sent = 0, bytes_received = 0, messages_sent = 0, rays = 0, samples = 0, skipped = 0, terminated = 0;
  int64_t voxels = 0;
  double frame_s = 0;  // the frame from loaded data to the final image (set by the command)
  int64_t composites = 0;  // compositing passes (1; one per slab or lens sample with depth of field)
};

class RenderSession {
 public:
  // Sets up and loads. `outputs`: the files this command will write, with the options that name
  // them (checked against each other and against every input before anything is rendered).
  // `source`: the voxels, when they do not come from the scene's volume file (the Python
  // module's arrays; a ScatteredVolume is redistributed to the k-d bricks before loading).
  RenderSession(const RenderFlags& flags, const comm::Communicator& world, const std::vector<NamedPath>& outputs,
                std::unique_ptr<volume::VolumeSource> source = nullptr);
  ~RenderSession();

  bool print_only() const { return print_only_; }  // --print-scene: nothing loaded
  const scene::Scene& scene() const { return scene_; }
  const scene::Camera& camera() const { return camera_; }
  bool display() const { return world_.rank() == kDisplayRank; }
  const comm::Communicator& world() const { return world_; }
  const composite::Compositor& compositor() const { return *compositor_; }
  RankRecord& record() { return record_; }
  Trace* tracing() { return tracing_; }
  double start_time() const { return t0_; }

  // The frame without depth of field: ray casting, or view-aligned slices when `slices`. The
  // final image on the display rank (empty elsewhere); over the background when the output is
  // an opaque PNG and ranks composited (alone, the PNG writer adds the background).
  image::Image render(const scene::Camera& camera, bool slices);
  // Slice-based depth of field (Schott et al.); alpha kept (the writer adds the background).
  image::Image render_depth_of_field(const scene::Camera& camera, const render::Lens& lens, double quantum,
                                     int* slabs_used = nullptr);
  // The thin-lens reference: `samples` ray-cast lens samples, each composited exactly, averaged.
  image::Image render_thin_lens(const scene::Camera& camera, const render::Lens& lens, int samples);

  // Time series (issue 36; `serve` adds its own replace_volume for sessions, to reconcile): the
  // region this rank reads of each step (its brick plus ghost layer; empty without a brick), and
  // the swap of the data for another step's brick of that region, same grid and type. What
  // depends on the data is rebuilt (the ray caster's tables and macro cells, the GL pass); the
  // transfer function stays as set up, so every step keeps the series' range. Not collective.
  Box3i brick_region() const;
  void replace_volume(LoadedVolume brick);

  // Focus and aperture for depth of field (not with print_only()).
  const FocusPlanner& focus() const { return *focus_; }

  // Writes the image on the display rank into a temporary file beside `path`, renamed into
  // place by commit() (collective: a failure stops every rank).
  void write(const std::filesystem::path& path, const image::Image& image);
  // Renames every file written so far into place (collective).
  void commit();
  // An output written by other means (ffmpeg's video), committed with the others (display rank).
  void adopt(std::unique_ptr<AtomicFile> file) {
    if (file) pending_.push_back(std::move(file));
  }
  // Leaves out the summary line of report() (the Python module, unless verbose).
  void set_quiet(bool quiet) { quiet_ = quiet; }
  // After the last frame: --trace and --timings written, every output committed, then the
  // summary line.
  void report(const RenderFlags& flags, const std::string& wrote, double total_s);

 private:
  // One render of every brick and one composite: the final image on the display rank.
  image::Image pass(const scene::Camera& camera, const PartRenderer& part, image::Rgba background);

  const comm::Communicator& world_;
  bool print_only_ = false;
  scene::Scene scene_;
  std::unique_ptr<volume::VolumeSource> source_;
  std::unique_ptr<gpu::Device> device_;  // --device host|gpu: TOD-Tree's buffers (outlives compositor_)
  std::unique_ptr<composite::Compositor> compositor_;
  composite::Options options_;
  std::optional<partition::KdTree> tree_;
  scene::Camera camera_;
  int reserved_ = -1;  // a rank without a brick (DSRB's dedicated scheduler)
  bool has_brick_ = false;
  Box3d owned_;
  LoadedVolume loaded_;
  std::unique_ptr<render::RayCaster> caster_;
  std::optional<scene::TransferFunction> tf_;  // as set up, for replace_volume
#ifdef SCRIM_HAVE_GL
  std::unique_ptr<GlPass> gl_;  // --renderer gl
#endif
  std::optional<FocusPlanner> focus_;
  image::Rgba background_{0, 0, 0, 0};  // what the compositor blends for an opaque PNG
  RankRecord record_;
  std::vector<std::string> decisions_;  // --compositor auto: its choice and why, per composite
  Trace trace_;
  Trace* tracing_ = nullptr;
  double t0_ = 0;
  int64_t non_finite_ = 0;
  bool quiet_ = false;
  std::string device_name_ = "cpu";  // --device
  std::vector<std::unique_ptr<AtomicFile>> pending_;  // written, not yet renamed into place (display rank)
};

}  // namespace scrim::app
