// RenderSession: a volume set up for rendering on every rank — the scene and its checks, the
// k-d decomposition, this rank's brick loaded, the transfer function and the compositor — and
// the frames rendered from it: ray cast, sliced, with slice-based depth of field (one composite
// per slab) or the thin-lens reference (one composite per lens sample). `scrim render` renders
// one frame, `scrim sweep` many.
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
#include "scrim/base/trace.hpp"
#include "scrim/comm/communicator.hpp"
#include "scrim/composite/compositor.hpp"
#include "scrim/partition/kd_tree.hpp"
#include "scrim/render/depth_of_field.hpp"
#include "scrim/render/ray_caster.hpp"
#include "scrim/scene/scene.hpp"
#include "scrim/volume/volume_source.hpp"
#include "volume_loading.hpp"

namespace scrim::render {
class GlRayCaster;
}
namespace scrim::gpu {
class DeviceTodTree;
}

namespace scrim::app {

constexpr int kDisplayRank = 0;

// What one rank measured (summed over the composites of a frame); all-gathered for --timings.
struct RankRecord {
  double load_s = 0, render_s = 0, composite_s = 0, write_s = 0;
  double render_end_s = 0, composite_end_s = 0;  // since the common start (after a barrier)
  int64_t bytes_sent = 0, bytes_received = 0, messages_sent = 0, rays = 0, samples = 0, skipped = 0, terminated = 0;
  int64_t voxels = 0;
  double frame_s = 0;  // the frame from loaded data to the final image (set by the command)
  int64_t composites = 0;  // compositing passes (1; one per slab or lens sample with depth of field)
};

// Where the focal plane went, and why.
struct FocusChoice {
  double depth = 0;   // view depth of the focal plane
  Vec3d point;        // the world point focused on (on the centre ray for a bare depth)
  std::string how;    // for the report: "--focus-pixel 120,80", "the volume centre", ...
  bool feature = false;    // focused on a feature (a pixel or a point), not a bare depth
  double occluding = 0;    // opacity in front of the feature on its pixel (see resolve_focus)
};

class RenderSession {
 public:
  // Sets up and loads. `outputs`: the files this command will write (checked against inputs).
  // `source`: the voxels, when they do not come from the scene's volume file (the Python
  // module's arrays; a ScatteredVolume is redistributed to the k-d bricks before loading).
  RenderSession(const RenderFlags& flags, const comm::Communicator& world, const std::vector<std::filesystem::path>& outputs,
                std::unique_ptr<volume::VolumeSource> source = nullptr);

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

  // The focal plane the flags ask for (--focus-depth, --focus-point, --focus-pixel; the volume
  // centre by default). For a feature, `occluding` is the opacity its pixel's ray gathers in
  // front of it — more than 5 % of the volume's depth before the focal depth.
  FocusChoice resolve_focus(const RenderFlags& flags, const scene::Camera& camera);
  // The camera turned 180° about the volume centre (about the camera's up).
  scene::Camera flipped(const scene::Camera& camera) const;
  // Near and far view depth of the whole volume.
  std::pair<double, double> depth_range(const scene::Camera& camera) const;
  // The aperture whose largest circle of confusion over the volume is 1/40 of the image height.
  double default_aperture(const scene::Camera& camera, double focal_depth) const;
  // The largest circle of confusion over the volume, in pixels.
  double largest_circle_px(const scene::Camera& camera, const render::Lens& lens) const;

  // Writes on the display rank (collective: a failure stops every rank).
  void write(const std::filesystem::path& path, const image::Image& image);
  // Leaves out the summary line of report() (the Python module, unless verbose).
  void set_quiet(bool quiet) { quiet_ = quiet; }
  // The summary line, --timings and --trace, after the last frame.
  void report(const RenderFlags& flags, const std::string& wrote, double total_s);

 private:
  struct PartRenderer {
    std::function<Rect()> expected;  // the rect the part will cover (before rendering)
    std::function<render::PartialImage(const std::function<void()>& progress)> render;
    // The GPU pipeline (ch. 5), when set: render() left the pixels on the device (its image has
    // no pixels), rendered_rect() is their rect, and compose() composites them from there.
    std::function<Rect()> rendered_rect = nullptr;
    std::function<image::Image(const composite::Context&, composite::Stats&)> compose = nullptr;
  };
  // One render of every brick and one composite: the final image on the display rank.
  image::Image pass(const scene::Camera& camera, const PartRenderer& part, image::Rgba background);
#ifdef SCRIM_HAVE_GL
  // --renderer gl with --device: the GL image composited where it was rendered (ch. 5.2.1).
  image::Image render_gl_on_device(const scene::Camera& camera, const render::GlRayCaster& gl, gpu::DeviceTodTree& tod);
#endif
  // The opacity samples of pixel (px, py)'s ray over the whole volume, ordered by t, on every rank.
  std::vector<render::OpacitySample> whole_ray(const scene::Camera& camera, double px, double py);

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
  std::shared_ptr<void> gl_caster_;  // render::GlRayCaster with --renderer gl (builds with SCRIM_HAVE_GL)
  std::string gl_device_;
  std::string gl_handover_;  // how the GL image reached the compositor: "read back", or a mapping
  image::Rgba background_{0, 0, 0, 0};  // what the compositor blends for an opaque PNG
  RankRecord record_;
  std::vector<std::string> decisions_;  // --compositor auto: its choice and why, per composite
  Trace trace_;
  Trace* tracing_ = nullptr;
  double t0_ = 0;
  int64_t non_finite_ = 0;
  bool quiet_ = false;
};

}  // namespace scrim::app
