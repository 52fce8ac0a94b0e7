// RenderSession: a volume set up for rendering on every rank — the scene and its checks, the
// k-d decomposition, this rank's brick loaded, the transfer function and the compositor — and
// the frames rendered from it: ray cast, sliced, with slice-based depth of field (one composite
// per slab) or the thin-lens reference (one composite per lens sample). `scrim render` renders
// one frame, `scrim sweep` many, and a warm session (Session, `scrim serve`, `scrim render --frames`)
// renders again after change_scene() or replace_volume(), which re-do only what the change needs
// (render_session_changes.cpp). Its pieces: FocusPlanner (focus_planning.hpp) places the focal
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

// One frame of a movie or a served view, for --timings' "frames": the slowest rank's times.
struct FrameTiming {
  double frame_s = 0, render_s = 0, composite_s = 0;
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

  // The scene `scrim render` draws for these flags (a scene file's with the flags over it, or the
  // built-in one); `given`: the name of voxels that come from elsewhere (an array), or "".
  static scene::Scene scene_for(const RenderFlags& flags, const std::string& given);

  // Collective, every rank the same `next`: renders `next` from now on, re-doing only what the
  // change needs — a camera change nothing but the camera, a transfer function the classification
  // tables and macro-cell visibility, a size the camera and the image buffers' check, render
  // settings the caster (and the brick when shading needs a wider margin), a compositor a new
  // compositor (and the decomposition when it sets a rank aside). The volume must stay the same
  // (replace_volume changes the data). Returns what was re-done, for the caller's report.
  std::vector<std::string> change_scene(const scene::Scene& next);
  // Collective: new voxels on the same grid (a simulation's next step, a series' next time step);
  // the brick is read again from `source`, the range, classification and macro cells rebuilt.
  void replace_volume(std::unique_ptr<volume::VolumeSource> source);
  // Time series (issue 36's prefetch): this rank's brick of another step, already read from
  // brick_region(), same grid, region and type. What depends on the data is rebuilt (the caster's
  // tables and macro cells, the GL pass, the focus planner); the transfer function keeps the range
  // it was set up with, so every step keeps the series' range. Not collective.
  void replace_volume(LoadedVolume brick);
  // What this rank's brick must hold (empty on a rank without one): read it with load_region.
  Box3i brick_region() const;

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
  // --compositor auto: its latest choice and why ("" for the others).
  std::string last_decision() const { return decisions_.empty() ? std::string() : decisions_.back(); }
  // A served frame is done: its decisions and timings need not be kept for a report.
  void forget_frames() {
    decisions_.clear();
    frame_timings_.clear();
  }
  // A frame of many (a movie's): --timings lists them.
  void add_frame_timing(const FrameTiming& t) { frame_timings_.push_back(t); }
  // Leaves out the summary line of report() (the Python module, unless verbose).
  void set_quiet(bool quiet) { quiet_ = quiet; }
  // After the last frame: --trace and --timings written, every output committed, then the
  // summary line.
  void report(const RenderFlags& flags, const std::string& wrote, double total_s);

 private:
  // The steps of setting up, which change_scene repeats where a change needs it.
  void set_up_compositor();  // options_, compositor_ and device_ from scene_.compositing
  void decompose();          // the k-d tree and this rank's brick (after the compositor: it may set a rank aside)
  void load_brick();         // loaded_ and the whole volume's range
  void use_brick(LoadedVolume brick);  // this rank's brick (read from source_), and the whole range
  void drop_caster();        // what reads the brick: before it goes
  void classify();           // the transfer function, caster_ (and gl_), focus_
  scene::TransferFunction transfer_function() const;
  void set_background();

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
  Box3i loaded_region_;  // what loaded_ holds
  double lo_ = 0, hi_ = 0;  // the whole volume's finite range (the transfer function spans it)
  bool png_output_ = false;  // the frames become opaque PNGs (the compositor blends the background)
  std::unique_ptr<render::RayCaster> caster_;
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
  std::vector<FrameTiming> frame_timings_;
  std::string device_name_ = "cpu";  // --device
  std::vector<std::unique_ptr<AtomicFile>> pending_;  // written, not yet renamed into place (display rank)
};

}  // namespace scrim::app
