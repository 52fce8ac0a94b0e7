#include "render_session.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <limits>
#include <optional>

#include <nlohmann/json.hpp>

#include "cli_values.hpp"
#include "default_scene.hpp"
#include "exact_sampling.hpp"
#ifdef SCRIM_HAVE_GL
#include "gl_pass.hpp"
#endif
#include "thread_limit.hpp"
#include "scrim/app/scattered_volume.hpp"
#include "scrim/gpu/device.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/fault.hpp"
#include "scrim/base/files.hpp"
#include "scrim/base/memory.hpp"
#include "scrim/base/simulation.hpp"
#include "scrim/base/strings.hpp"
#include "scrim/base/timer.hpp"
#include "scrim/comm/collective_error.hpp"
#include "scrim/image/blend.hpp"
#include "scrim/image/image_io.hpp"
#include "scrim/image/sparse_image.hpp"
#include "scrim/scene/presets.hpp"

namespace scrim::app {

namespace {

// The file a transfer-function spec reads (FILE.json or FILE.json:NAME), or "" for a preset.
std::string transfer_function_file(const scene::TransferFunctionSpec& spec) {
  if (spec.inline_function || scene::builtin_preset(spec.preset)) return {};
  const std::string lower = to_lower(spec.preset);
  const auto pos = lower.rfind(".json:");
  return pos == std::string::npos ? spec.preset : spec.preset.substr(0, pos + 5);
}

// --dims, --type, --endian, --spacing and --header-skip describe a headerless raw file; for a
// file with a header (or a generated volume) they would be silently ignored.
void refuse_raw_options_for(const scene::VolumeSpec& spec, const volume::VolumeInfo& info) {
  if (info.format == "raw") return;
  if (!spec.dims && spec.type.empty() && spec.endian == "little" && !spec.spacing && spec.header_skip == 0) return;
  throw Error(cat("--dims, --type, --endian, --spacing and --header-skip describe headerless raw files; '", info.name,
                  "' (", info.format, ") gives its own sizes, type and spacing: drop them"));
}

}  // namespace

scene::Scene RenderSession::scene_for(const RenderFlags& f, const std::string& given) {
  scene::Scene s = !f.scene_file.empty()       ? scene::load_scene(f.scene_file)
                   : f.volume.empty() && given.empty() ? default_scene()
                                                       : scene::Scene{};
  apply_flags(f, s);
  if (!given.empty()) s.volume.path = given;
  if (s.volume.path.empty()) throw Error(cat("scene '", f.scene_file, "' names no volume; give one as the first argument"));
  return s;
}

RenderSession::RenderSession(const RenderFlags& f, const comm::Communicator& world, const std::vector<NamedPath>& outputs,
                             std::unique_ptr<volume::VolumeSource> given)
    : world_(world) {
  comm::collectively(world, [&] {
    scene_ = scene_for(f, given ? given->info().name : std::string());
    scene::validate(scene_);
    check_threads(scene_.render.threads, "--threads");
    if (f.print_scene) {
      // The compositing options are still checked (--params is read).
      CLI::App parser;
      (void)compositing_flags(scene_.compositing, parser).options();
      return;
    }
    // A partial and a final image at least (premultiplied RGBA float32), before anything is read.
    require_memory(2 * uint64_t(scene_.width) * uint64_t(scene_.height) * 16,
                   cat("a ", scene_.width, "×", scene_.height, " image (a partial and a final RGBA float32 buffer)"),
                   "choose a smaller --size");
    set_up_compositor();
    source_ = given ? std::move(given) : open_scene_volume(scene_.volume);
    refuse_raw_options_for(scene_.volume, source_->info());
    // Every output against every input, before anything is rendered: all are written, or none.
    std::vector<std::filesystem::path> inputs = source_->files();
    if (!f.scene_file.empty()) inputs.push_back(f.scene_file);
    if (const std::string tf = transfer_function_file(scene_.transfer_function); !tf.empty()) inputs.push_back(tf);
    if (auto p = scene_.compositing.options.find("params"); p != scene_.compositing.options.end())
      inputs.push_back(p->second);
    check_outputs(outputs, inputs);
    const volume::Grid& grid = source_->info().grid;
    check_renderable_grid(grid, source_->info().name, f.given("--spacing") ? "--spacing" : "");
    camera_ = scene::make_camera(scene_.camera, grid.world_bounds(), scene_.width, scene_.height);
    check_exact_sampling(camera_, scene_.camera, grid, scene_.render.step);
  });
  if (f.print_scene) {
    print_only_ = true;
    return;
  }
  // Every rank must have been given the same parameters.
  std::string mine = scene::to_json(scene_).dump();
  for (const NamedPath& out : outputs) mine += "|" + out.path.string();
  const std::string first = world.broadcast(mine, 0);
  comm::agree(world, mine == first ? std::string()
                                   : "this rank was given other parameters than rank 0 (scene, output or compositing "
                                     "options differ); every rank must run the same command line");
  comm::collectively(world, [&] { decompose(); });
  tracing_ = f.trace.empty() ? nullptr : &trace_;
  // Ranks start their clocks and timelines together, just after a barrier.
  world.barrier();
  t0_ = world.wtime();
  trace_.restart();
  load_brick();
  // An opaque PNG gets its background from the compositor (so TOD-Tree and DSRB can send colour
  // without alpha); .npy and --transparent keep alpha, over a transparent background.
  png_output_ = image::is_png(f.output);
  set_background();
  classify();
}

void RenderSession::set_up_compositor() {
  // The compositing options, the scene's with the command line's over them, read by the
  // command line's own parser (which must live while the flags are read).
  CLI::App parser;
  const CompositeFlags compositing = compositing_flags(scene_.compositing, parser);
  options_ = compositing.options();  // also reads and checks --params
  compositor_.reset();  // before the device its buffers live on
  compositor_ = make_compositor_on_device(scene_.compositing.compositor, compositing, device_);
  device_name_ = compositing.device;
}

void RenderSession::decompose() {
  const int P = world_.size();
  reserved_ = compositor_->reserved_rank(P, options_);
  tree_.emplace(source_->info().grid, reserved_ >= 0 ? P - 1 : P);
  has_brick_ = world_.rank() != reserved_;
  owned_ = has_brick_ ? tree_->brick(world_.rank()) : Box3d{};
}

Box3i RenderSession::brick_region() const {
  return has_brick_ ? render::required_region(owned_, source_->info().grid, scene_.render.shade) : Box3i{};
}

void RenderSession::drop_caster() {
  focus_.reset();
#ifdef SCRIM_HAVE_GL
  gl_.reset();
#endif
  caster_.reset();
}

void RenderSession::load_brick() {
  drop_caster();  // the caster and the focus planner read the brick
  const Box3i region = brick_region();
  Stopwatch load_clock;
  if (auto* scattered = dynamic_cast<ScatteredVolume*>(source_.get())) {
    TraceScope scope(tracing_, "redistribute pieces", "render");
    scattered->redistribute(world_, region);
  }
  LoadedVolume brick;
  comm::collectively(world_, [&] {
    if (!has_brick_) return;
    TraceScope scope(tracing_, "load brick", "render");
    maybe_inject_fault("load", world_.rank());
    brick = load_region(*source_, region, scene_.volume);
    record_.load_s += load_clock.seconds();
  });
  use_brick(std::move(brick));
}

void RenderSession::use_brick(LoadedVolume brick) {
  loaded_ = std::move(brick);
  loaded_region_ = brick_region();
  record_.voxels = loaded_.volume.voxel_count();
  // The transfer function spans the whole volume's range, not the brick's.
  const bool any_finite = loaded_.range.lo <= loaded_.range.hi && loaded_.volume.voxel_count() > 0;
  const double lo = world_.min(any_finite ? loaded_.range.lo : std::numeric_limits<double>::infinity());
  const double hi = world_.max(any_finite ? loaded_.range.hi : -std::numeric_limits<double>::infinity());
  lo_ = std::isfinite(lo) ? lo : 0;
  hi_ = std::isfinite(hi) ? hi : 0;
  non_finite_ = world_.sum(loaded_.non_finite);
}

scene::TransferFunction RenderSession::transfer_function() const {
  const scene::TransferFunctionSpec& spec = scene_.transfer_function;
  scene::TransferFunction tf = scene::make_transfer_function(spec, lo_, hi_);
  check_classification_range(tf.lo(), tf.hi(),
                             spec.range           ? "--range"
                             : spec.preset_range ? "the preset's own range (--preset-range)"
                                                 : "the transfer function spans the volume's values, from");
  return tf;
}

void RenderSession::classify() {
  drop_caster();
  comm::collectively(world_, [&] {
    if (!has_brick_) return;
    const scene::TransferFunction tf = transfer_function();
    caster_ = std::make_unique<render::RayCaster>(loaded_.volume, owned_, tf, scene_.render);
    if (scene_.renderer == "gl") {
#ifdef SCRIM_HAVE_GL
      gl_ = std::make_unique<GlPass>(loaded_.volume, owned_, tf, scene_.render);
#else
      throw Error("--renderer gl: this build has no OpenGL ray caster (it needs EGL and OpenGL: install libegl-dev "
                  "and libopengl-dev, and reconfigure)");
#endif
    }
  });
  focus_.emplace(world_, source_->info().grid, scene_.render.step, scene_.depth_of_field, caster_.get());
}

void RenderSession::set_background() {
  background_ = {0, 0, 0, 0};
  if (png_output_ && !scene_.transparent)
    background_ = {static_cast<float>(scene_.background.r), static_cast<float>(scene_.background.g),
                   static_cast<float>(scene_.background.b), 1.0f};
}

RenderSession::~RenderSession() = default;

image::Image RenderSession::pass(const scene::Camera& camera, const PartRenderer& part, image::Rgba background) {
  const int me = world_.rank(), P = world_.size();
  std::vector<int> order = tree_->visibility_order(camera);
  if (reserved_ >= 0) order.push_back(reserved_);
  composite::Context ctx;
  composite::Stats cstats;
  cstats.trace = tracing_;
  const bool overlapped = compositor_->overlaps_rendering() && P > 1;
  auto make_ctx = [&](const Rect& my_rect, std::span<const int32_t> row_active) {
    comm::collectively(world_, [&] {
      ctx = composite::make_context(world_, order, my_rect, camera.width(), camera.height(), background, kDisplayRank,
                                    options_, scene_.render.threads, row_active);
      compositor_->validate(ctx);
    });
  };
  if (overlapped) {
    // Before anyone renders: the context from the expected rects, and the compositor started.
    make_ctx(has_brick_ ? part.expected() : Rect{}, {});
    trace_.set_category(compositor_->name());
    try {
      compositor_->start(ctx, cstats);
    } catch (const std::exception& e) {  // others may already be compositing: stop the job
      comm::abort_job(world_, cat("compositing with ", compositor_->name(), " failed: ", e.what()));
    }
  }
  render::PartialImage frame;
  // Under a sparse or automatic encoding the renderer's image also as runs, made on its threads
  // and in its time, whose slices the compositor sends as they are (Context::encoded).
  std::optional<image::SparseImage> runs;
  auto encode_runs = [&] {
    const composite::WireOptions& wire = options_.wire;
    if (overlapped || part.compose || P == 1 || wire.encoding == composite::Encoding::dense ||
        wire.pixels != image::PixelFormat::f32 || wire.compression != composite::Compression::none || sim::timing_only())
      return;
    Stopwatch clock;
    runs = image::SparseImage::encode(frame.image, frame.image.rect(), image::PixelFormat::f32, SIZE_MAX,
                                      scene_.render.threads);
    frame.stats.seconds += clock.seconds();
  };
  double render_end = -1;  // on sim::now()'s clock, before any wait for the others
  auto render_brick = [&] {
    if (!has_brick_) {
      frame.image = image::Image(camera.width(), camera.height(), Rect{});
      render_end = sim::now();
      return;
    }
    TraceScope scope(tracing_, "render brick", "render");
    maybe_inject_fault("render", me);
    std::function<void()> progress;
    if (overlapped) progress = [&] { compositor_->progress(); };
    frame = part.render(progress);
    encode_runs();
    render_end = sim::now();
    record_.render_s += frame.stats.seconds;
  };
  if (overlapped) {
    try {
      render_brick();
    } catch (const std::exception& e) {  // others may already be compositing: stop the job
      comm::abort_job(world_, cat("rendering failed: ", e.what()));
    }
  } else {
    comm::collectively(world_, render_brick);
  }
  record_.render_end_s = world_.wtime() - t0_;
  record_.composites += 1;
  record_.rays += frame.stats.rays;
  record_.samples += frame.stats.samples;
  record_.skipped += frame.stats.samples_skipped;
  record_.terminated += frame.stats.rays_terminated;
  if (P == 1 && !part.compose) {
    // Alone, the partial image is the final one: no compositor call, no full-screen copy. Over
    // an opaque background it is an opaque PNG's frame, and the PNG writer blends the background
    // (session.write): once, as the compositor would have.
    record_.composite_end_s = record_.render_end_s;
    return std::move(frame.image);
  }
  if (!overlapped) {
    if (part.rendered_rect)
      make_ctx(part.rendered_rect(), {});
    else
      make_ctx(frame.image.rect(), frame.row_active);
  }
  if (runs) ctx.encoded = {&frame.image, &*runs};
  ctx.render_seconds = frame.stats.seconds;  // auto learns the imbalance from it
  ctx.render_end = render_end;                // and what the user waits for from it

  image::Image final_image;
  trace_.set_category(compositor_->name());
  try {
    Stopwatch clock;
    maybe_inject_fault("composite", me);
    if (part.compose) {
      final_image = part.compose(ctx, cstats);
    } else {
      compositor_->prepare(frame.image, ctx);
      final_image = compositor_->compose(frame.image, ctx, cstats);
    }
    record_.composite_s += clock.seconds();
    record_.composite_end_s = world_.wtime() - t0_;
  } catch (const std::exception& e) {
    if (P == 1) throw;
    comm::abort_job(world_, cat("compositing with ", compositor_->name(), " failed: ", e.what()));
  }
  if (!cstats.decision.empty()) decisions_.push_back(cstats.decision);
  record_.bytes_sent += cstats.bytes_sent;
  record_.bytes_received += cstats.bytes_received;
  record_.messages_sent += cstats.messages_sent;
  return final_image;
}

image::Image RenderSession::render(const scene::Camera& camera, bool slices) {
  const volume::Grid& grid = source_->info().grid;
#ifdef SCRIM_HAVE_GL
  if (gl_ && !slices) return pass(camera, gl_->part(camera, grid, *compositor_), background_);
#endif
  PartRenderer part{[&] { return render::expected_rect(grid, owned_, camera); },
                    [&](const std::function<void()>& progress) {
                      return slices ? caster_->render(camera, progress, render::Slices{}) : caster_->render(camera, progress);
                    }};
  return pass(camera, part, background_);
}


image::Image RenderSession::render_depth_of_field(const scene::Camera& camera, const render::Lens& lens, double quantum,
                                                  int* slabs_used) {
  const volume::Grid& grid = source_->info().grid;
  const double step = scene_.render.step * min_component(grid.spacing);  // the casters' Δs
  const auto [near, far] = focus_->depth_range(camera);
  const Box3d world{grid.world(owned_.lo), grid.world(owned_.hi)};
  // Each slab: every rank renders its brick's part (leaving out what the display rank's
  // accumulated front already hides), the compositor combines them exactly.
  const double threshold = scene_.render.ert_threshold;
  std::optional<render::RayTable> rays;  // the canvas's rays through the brick, set up once
  auto layer = [&](const render::Slab& slab, const scene::Camera& canvas, const std::vector<uint8_t>& display_hidden) {
    std::vector<uint8_t> hidden = display_hidden;
    if (world_.size() > 1 && threshold < 1) {
      std::string bytes = world_.broadcast(std::string(hidden.begin(), hidden.end()), kDisplayRank);
      hidden.assign(bytes.begin(), bytes.end());
    }
    const uint8_t* mask = hidden.empty() ? nullptr : hidden.data();
    const double z0 = static_cast<double>(slab.slices.first) * step, z1 = static_cast<double>(slab.slices.last - 1) * step;
    PartRenderer part{[&] {
                        return intersect(render::expected_rect(grid, owned_, canvas),
                                         render::slab_screen_rect(canvas, world, z0, z1));
                      },
                      [&](const std::function<void()>& progress) {
                        if (!rays) rays = caster_->ray_table(canvas, true);
                        return caster_->render(canvas, progress, slab.slices, mask, &*rays);
                      }};
    return pass(canvas, part, image::Rgba{0, 0, 0, 0});
  };
  return render::render_depth_of_field(camera, lens, step, render::slices_between(near, far, step), quantum, layer,
                                       threshold, display(), scene_.render.threads, slabs_used);
}

image::Image RenderSession::render_thin_lens(const scene::Camera& camera, const render::Lens& lens, int samples) {
  const volume::Grid& grid = source_->info().grid;
  auto view = [&](const scene::Camera& through) {
    PartRenderer part{[&] { return render::expected_rect(grid, owned_, through); },
                      [&](const std::function<void()>& progress) { return caster_->render(through, progress); }};
    return pass(through, part, image::Rgba{0, 0, 0, 0});
  };
  return render::render_thin_lens(camera, lens, samples, view, display());
}

}  // namespace scrim::app
