#include "render_session.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <limits>

#include <nlohmann/json.hpp>

#include "cli_values.hpp"
#include "default_scene.hpp"
#include "scrim/app/scattered_volume.hpp"
#include "scrim/gpu/device.hpp"
#include "scrim/gpu/device_tod_tree.hpp"
#ifdef SCRIM_HAVE_CUDA_GL
#include "scrim/gpu/gl_interop.hpp"
#endif
#include "scrim/base/error.hpp"
#include "scrim/base/fault.hpp"
#include "scrim/base/files.hpp"
#include "scrim/base/memory.hpp"
#include "scrim/base/strings.hpp"
#include "scrim/base/timer.hpp"
#include "scrim/comm/collective_error.hpp"
#include "scrim/image/blend.hpp"
#include "scrim/image/image_io.hpp"
#ifdef SCRIM_HAVE_GL
#include "scrim/render/gl_ray_caster.hpp"
#endif
#include "scrim/scene/presets.hpp"

namespace scrim::app {

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : (v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]));
}

nlohmann::json timings_json(const std::vector<RankRecord>& ranks) {
  nlohmann::json per_rank = nlohmann::json::array(), max, med;
  for (std::size_t r = 0; r < ranks.size(); ++r) {
    const RankRecord& t = ranks[r];
    per_rank.push_back({{"rank", r},
                        {"load_s", t.load_s},
                        {"render_s", t.render_s},
                        {"composite_s", t.composite_s},
                        {"render_end_s", t.render_end_s},
                        {"composite_end_s", t.composite_end_s},
                        {"write_s", t.write_s},
                        {"bytes_sent", t.bytes_sent},
                        {"bytes_received", t.bytes_received},
                        {"messages_sent", t.messages_sent},
                        {"voxels_loaded", t.voxels},
                        {"rays", t.rays},
                        {"samples", t.samples},
                        {"samples_skipped", t.skipped}});
  }
  for (const char* key : {"load_s", "render_s", "composite_s", "write_s"}) {
    std::vector<double> v;
    for (const auto& r : per_rank) v.push_back(r[key].get<double>());
    max[key] = *std::max_element(v.begin(), v.end());
    med[key] = median(v);
  }
  for (const char* key : {"bytes_sent", "bytes_received"}) {
    std::vector<double> v;
    for (const auto& r : per_rank) v.push_back(static_cast<double>(r[key].get<int64_t>()));
    max[key] = *std::max_element(v.begin(), v.end());
    med[key] = median(v);
  }
  return {{"per_rank", per_rank}, {"max", max}, {"median", med}};
}

}  // namespace

RenderSession::RenderSession(const RenderFlags& f, const comm::Communicator& world,
                             const std::vector<std::filesystem::path>& outputs,
                             std::unique_ptr<volume::VolumeSource> given)
    : world_(world) {
  const int P = world.size();
  comm::collectively(world, [&] {
    scene_ = !f.scene_file.empty()       ? scene::load_scene(f.scene_file)
             : f.volume.empty() && !given ? default_scene()
                                         : scene::Scene{};
    apply_flags(f, scene_);
    if (given) scene_.volume.path = given->info().name;
    if (scene_.volume.path.empty())
      throw Error(cat("scene '", f.scene_file, "' names no volume; give one as the first argument"));
    scene::validate(scene_);
    if (f.print_scene) return;
    // A partial and a final image at least (premultiplied RGBA float32), before anything is read.
    require_memory(2 * uint64_t(scene_.width) * uint64_t(scene_.height) * 16,
                   cat("a ", scene_.width, "×", scene_.height, " image (a partial and a final RGBA float32 buffer)"),
                   "choose a smaller --size");
    compositor_ = make_compositor_on_device(f.compositor, f.compositing, device_);
    options_ = f.compositing.options();
    source_ = given ? std::move(given) : open_scene_volume(scene_.volume);
    std::vector<std::filesystem::path> inputs = source_->files();
    if (!f.scene_file.empty()) inputs.push_back(f.scene_file);
    if (std::filesystem::exists(scene_.transfer_function.preset)) inputs.push_back(scene_.transfer_function.preset);
    for (const std::filesystem::path& out : outputs) refuse_overwriting_inputs(out, inputs);
    const volume::Grid& grid = source_->info().grid;
    reserved_ = compositor_->reserved_rank(P, options_);
    tree_.emplace(grid, reserved_ >= 0 ? P - 1 : P);
    camera_ = scene::make_camera(scene_.camera, grid.world_bounds(), scene_.width, scene_.height);
  });
  if (f.print_scene) {
    print_only_ = true;
    return;
  }
  // Every rank must have been given the same parameters.
  const std::string mine = scene::to_json(scene_).dump() + "|" + f.output + "|" + f.compositor;
  const std::string first = world.broadcast(mine, 0);
  comm::agree(world, mine == first ? std::string()
                                   : "this rank was given other parameters than rank 0 (scene, output or compositing "
                                     "options differ); every rank must run the same command line");

  const volume::Grid& grid = source_->info().grid;
  const int me = world.rank();
  has_brick_ = me != reserved_;
  owned_ = has_brick_ ? tree_->brick(me) : Box3d{};
  tracing_ = f.trace.empty() ? nullptr : &trace_;
  if (tracing_) refuse_overwriting_inputs(f.trace, source_->files());
  // Ranks start their clocks and timelines together, just after a barrier.
  world.barrier();
  t0_ = world.wtime();
  trace_.restart();
  Stopwatch load_clock;
  if (auto* scattered = dynamic_cast<ScatteredVolume*>(source_.get())) {
    TraceScope scope(tracing_, "redistribute pieces", "render");
    scattered->redistribute(world, has_brick_ ? render::required_region(owned_, grid, scene_.render.shade) : Box3i{});
  }
  comm::collectively(world, [&] {
    if (!has_brick_) return;
    TraceScope scope(tracing_, "load brick", "render");
    Stopwatch& clock = load_clock;
    maybe_inject_fault("load", me);
    loaded_ = load_region(*source_, render::required_region(owned_, grid, scene_.render.shade), scene_.volume);
    record_.load_s = clock.seconds();
    record_.voxels = loaded_.volume.voxel_count();
  });
  // The transfer function spans the whole volume's range, not the brick's.
  const bool any_finite = loaded_.range.lo <= loaded_.range.hi && loaded_.volume.voxel_count() > 0;
  const double lo = world.min(any_finite ? loaded_.range.lo : std::numeric_limits<double>::infinity());
  const double hi = world.max(any_finite ? loaded_.range.hi : -std::numeric_limits<double>::infinity());
  non_finite_ = world.sum(loaded_.non_finite);
  comm::collectively(world, [&] {
    if (!has_brick_) return;
    const scene::TransferFunction tf = scene::make_transfer_function(
        scene_.transfer_function, std::isfinite(lo) ? lo : 0, std::isfinite(hi) ? hi : 0);
    caster_ = std::make_unique<render::RayCaster>(loaded_.volume, owned_, tf, scene_.render);
    if (f.renderer == "gl") {
#ifdef SCRIM_HAVE_GL
      auto gl = std::make_shared<render::GlRayCaster>(loaded_.volume, owned_, tf, scene_.render);
      gl_device_ = gl->device();
      gl_caster_ = gl;
#else
      throw Error("--renderer gl: this build has no OpenGL ray caster (it needs EGL and OpenGL: install libegl-dev "
                  "and libopengl-dev, and reconfigure)");
#endif
    }
  });
  // An opaque PNG gets its background from the compositor (so TOD-Tree and DSRB can send colour
  // without alpha); .npy and --transparent keep alpha, over a transparent background.
  const bool opaque = image::is_png(f.output) && !scene_.transparent;
  if (opaque)
    background_ = {static_cast<float>(scene_.background.r), static_cast<float>(scene_.background.g),
                   static_cast<float>(scene_.background.b), 1.0f};
}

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
  if (gl_caster_ && !slices) {
    const auto* gl = static_cast<const render::GlRayCaster*>(gl_caster_.get());
    if (auto* tod = dynamic_cast<gpu::DeviceTodTree*>(compositor_.get())) return render_gl_on_device(camera, *gl, *tod);
    gl_handover_ = "read back";
    PartRenderer part{[&] { return render::expected_rect(grid, owned_, camera); },
                      [&, gl](const std::function<void()>& progress) {
                        render::PartialImage p = gl->render(camera);
                        if (progress) progress();  // DSRB's colocated scheduler: once, after the GPU's frame
                        return p;
                      }};
    return pass(camera, part, background_);
  }
#endif
  PartRenderer part{[&] { return render::expected_rect(grid, owned_, camera); },
                    [&](const std::function<void()>& progress) {
                      return slices ? caster_->render(camera, progress, render::Slices{}) : caster_->render(camera, progress);
                    }};
  return pass(camera, part, background_);
}

#ifdef SCRIM_HAVE_GL
// ch. 5.2.1: the GL image stays in its texture buffer and TOD-Tree composites it from there — on
// a GPU through CUDA's GL interop (the buffer mapped into device memory, no copy), with the host
// device through a read-only map of the GL buffer (on llvmpipe, the buffer's own host memory).
image::Image RenderSession::render_gl_on_device(const scene::Camera& camera, const render::GlRayCaster& gl,
                                                gpu::DeviceTodTree& tod) {
  const volume::Grid& grid = source_->info().grid;
  gpu::Device& device = tod.device();
  auto resident = std::make_shared<render::GlRayCaster::Resident>();
  PartRenderer part;
  part.expected = [&] { return render::expected_rect(grid, owned_, camera); };
  part.render = [&, resident](const std::function<void()>&) {
    *resident = gl.render_resident(camera);
    render::PartialImage p;
    p.image = image::Image(camera.width(), camera.height(), Rect{});
    p.depth = resident->depth;
    p.stats = resident->stats;
    return p;
  };
  part.rendered_rect = [resident] { return resident->rect; };
  part.compose = [&, resident](const composite::Context& ctx, composite::Stats& stats) {
    image::Image out;
    if (device.is_host()) {
      gl_handover_ = "GL buffer mapped into host memory (glMapBufferRange)";
      gl.with_host_pixels(*resident, [&](const float* pixels) {
        const gpu::DeviceImage mine =
            gpu::DeviceImage::view(device, ctx.width, ctx.height, resident->rect, const_cast<float*>(pixels));
        out = tod.compose_device(mine, ctx, stats);  // reads `mine`, never writes it
      });
      return out;
    }
#ifdef SCRIM_HAVE_CUDA_GL
    gl_handover_ = "GL buffer mapped into CUDA (cudaGraphicsGLRegisterBuffer, no copy)";
    gl.with_context([&] {
      std::optional<gpu::MappedGlBuffer> mapped;
      if (!resident->rect.empty()) mapped.emplace(resident->buffer, device.native_stream());
      const gpu::DeviceImage mine =
          gpu::DeviceImage::view(device, ctx.width, ctx.height, resident->rect, mapped ? mapped->data() : nullptr);
      out = tod.compose_device(mine, ctx, stats);
    });
    return out;
#else
    throw Error("--renderer gl --device gpu: this build has no CUDA-GL interop (CUDA and GL/gl.h are needed at "
                "configure time); use --device host, or drop --device");
#endif
  };
  return pass(camera, part, background_);
}
#endif

std::pair<double, double> RenderSession::depth_range(const scene::Camera& camera) const {
  return camera.depth_range(source_->info().grid.world_bounds());
}

double RenderSession::largest_circle_px(const scene::Camera& camera, const render::Lens& lens) const {
  // c(z) falls toward the focal plane from either side: its largest value is at an end.
  const auto [near, far] = depth_range(camera);
  const double step = scene_.render.step * min_component(source_->info().grid.spacing);
  return std::max(render::circle_of_confusion_px(camera, lens, std::max(near, step)),
                  render::circle_of_confusion_px(camera, lens, far));
}

double RenderSession::default_aperture(const scene::Camera& camera, double focal_depth) const {
  const double per_unit = largest_circle_px(camera, render::Lens{1.0, focal_depth});
  return per_unit > 0 ? camera.height() / 40.0 / per_unit : 0;
}

image::Image RenderSession::render_depth_of_field(const scene::Camera& camera, const render::Lens& lens, double quantum,
                                                  int* slabs_used) {
  const volume::Grid& grid = source_->info().grid;
  const double step = scene_.render.step * min_component(grid.spacing);  // the casters' Δs
  const auto [near, far] = depth_range(camera);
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

std::vector<render::OpacitySample> RenderSession::whole_ray(const scene::Camera& camera, double px, double py) {
  std::vector<render::OpacitySample> mine;
  comm::collectively(world_, [&] {
    if (caster_) mine = caster_->opacity_samples(camera, px, py);
  });
  const std::string text = mine.empty() ? std::string()
                                        : std::string(reinterpret_cast<const char*>(mine.data()),
                                                      mine.size() * sizeof(render::OpacitySample));
  const std::vector<std::string> parts = world_.gather(text, kDisplayRank);
  std::string merged;
  for (const std::string& p : parts) merged += p;
  merged = world_.broadcast(merged, kDisplayRank);
  std::vector<render::OpacitySample> all(merged.size() / sizeof(render::OpacitySample));
  if (!all.empty()) std::memcpy(all.data(), merged.data(), all.size() * sizeof(render::OpacitySample));
  std::sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.t < b.t; });
  return all;
}

FocusChoice RenderSession::resolve_focus(const RenderFlags& f, const scene::Camera& camera) {
  const volume::Grid& grid = source_->info().grid;
  const Vec3d centre = (grid.world_bounds().lo + grid.world_bounds().hi) * 0.5;
  auto depth_of = [&](const Vec3d& p) { return dot(p - camera.eye(), camera.forward()); };
  FocusChoice out;
  int given = f.given("--focus-depth") + f.given("--focus-point") + f.given("--focus-pixel");
  comm::collectively(world_, [&] {
    if (given > 1) throw Error("give one of --focus-depth, --focus-point and --focus-pixel, not several");
  });
  // The pixel a feature lies on, for the occlusion check.
  std::optional<std::pair<double, double>> feature_pixel;
  if (f.given("--focus-pixel")) {
    std::pair<int, int> xy;
    comm::collectively(world_, [&] {
      std::vector<double> v = parse_doubles(f.focus_pixel, 2, "--focus-pixel");
      if (!(v[0] >= 0 && v[0] < camera.width() && v[1] >= 0 && v[1] < camera.height()) || v[0] != std::floor(v[0]) ||
          v[1] != std::floor(v[1]))
        throw Error(cat("--focus-pixel ", f.focus_pixel, " must be a pixel X,Y of the ", camera.width(), "x",
                        camera.height(), " image (whole numbers, 0 ≤ X < ", camera.width(), ", 0 ≤ Y < ", camera.height(), ")"));
      xy = {static_cast<int>(v[0]), static_cast<int>(v[1])};
    });
    const double px = xy.first + 0.5, py = xy.second + 0.5;
    const std::vector<render::OpacitySample> ray = whole_ray(camera, px, py);
    double transmittance = 1;
    std::optional<double> t_hit;
    for (const render::OpacitySample& s : ray) {
      transmittance *= 1 - s.alpha;
      if (1 - transmittance >= 0.5) {
        t_hit = s.t;
        break;
      }
    }
    comm::collectively(world_, [&] {
      if (!t_hit)
        throw Error(cat("--focus-pixel ", f.focus_pixel, ": the ray of that pixel gathers only ",
                        std::to_string(1 - transmittance).substr(0, 5), " opacity, never 0.5; pick a pixel on a visible feature"));
    });
    const scene::Ray r = camera.ray(px, py);
    out.point = r.origin + r.direction * *t_hit;
    out.how = cat("--focus-pixel ", f.focus_pixel);
    out.feature = true;
    feature_pixel = std::make_pair(px, py);
  } else if (f.given("--focus-point")) {
    comm::collectively(world_, [&] { out.point = parse_vec3(f.focus_point, "--focus-point"); });
    out.how = cat("--focus-point ", f.focus_point);
    out.feature = true;
    const Vec3d p = camera.project(out.point);
    if (p.x >= 0 && p.x < camera.width() && p.y >= 0 && p.y < camera.height())
      feature_pixel = std::make_pair(std::floor(p.x) + 0.5, std::floor(p.y) + 0.5);
  } else if (f.given("--focus-depth")) {
    comm::collectively(world_, [&] {
      if (!(f.focus_depth > 0) || !std::isfinite(f.focus_depth))
        throw Error(cat("--focus-depth ", f.focus_depth, " must be a positive distance from the eye"));
    });
    const scene::Ray r = camera.ray(camera.width() / 2.0, camera.height() / 2.0);
    out.point = r.origin + r.direction * ((f.focus_depth - depth_of(r.origin)) / dot(r.direction, camera.forward()));
    out.how = cat("--focus-depth ", f.focus_depth);
  } else {
    out.point = centre;
    out.how = "the volume centre (no --focus-* given)";
  }
  out.depth = depth_of(out.point);
  comm::collectively(world_, [&] {
    if (!(out.depth > 0) && !camera.orthographic())
      throw Error(cat("the focal plane (", out.how, ") lies at depth ", out.depth,
                      ", at or behind the eye; focus on something in front of the camera"));
  });
  if (feature_pixel) {
    // Material clearly in front of the feature: what its ray gathers before 5 % of the
    // volume's depth ahead of the focal plane.
    const auto [near, far] = depth_range(camera);
    const double gap = 0.05 * (far - near);
    const scene::Ray r = camera.ray(feature_pixel->first, feature_pixel->second);
    const double cos_theta = dot(r.direction, camera.forward()), z_origin = depth_of(r.origin);
    double transmittance = 1;
    for (const render::OpacitySample& s : whole_ray(camera, feature_pixel->first, feature_pixel->second))
      if (z_origin + s.t * cos_theta < out.depth - gap) transmittance *= 1 - s.alpha;
    out.occluding = 1 - transmittance;
  }
  return out;
}

scene::Camera RenderSession::flipped(const scene::Camera& camera) const {
  const Box3d b = source_->info().grid.world_bounds();
  const Vec3d centre = (b.lo + b.hi) * 0.5, up = camera.true_up();
  // 180° about the axis through the centre along up: x ↦ 2 (x·up) up − x.
  auto turn = [&](const Vec3d& p) {
    const Vec3d d = p - centre;
    return centre + up * (2 * dot(d, up)) - d;
  };
  return scene::Camera(turn(camera.eye()), turn(camera.at()), camera.up(), camera.width(), camera.height(),
                       camera.fov_deg(), camera.orthographic(), camera.ortho_height());
}

void RenderSession::write(const std::filesystem::path& path, const image::Image& image) {
  // Every rank must have come through compositing: a rank that failed after the display rank
  // had its image (a non-participant in the final gather) aborts the job while the display rank
  // waits here, so that a failed job never leaves an image behind.
  comm::agree(world_, "");
  comm::collectively(world_, [&] {
    if (!display()) return;
    TraceScope scope(tracing_, "write image", "render");
    Stopwatch clock;
    image::PngOptions png{{static_cast<float>(scene_.background.r), static_cast<float>(scene_.background.g),
                           static_cast<float>(scene_.background.b), 1.0f},
                          scene_.transparent};
    image::write_image(path, image, png);
    record_.write_s += clock.seconds();
  });
}

void RenderSession::report(const RenderFlags& f, const std::string& wrote, double total_s) {
  const int P = world_.size();
  std::vector<RankRecord> all = world_.allgather(record_);
  double render_max = 0, composite_max = 0, slowest_render_end = 0;
  int64_t rays = 0, samples = 0, skipped = 0, terminated = 0;
  for (const RankRecord& r : all) {
    render_max = std::max(render_max, r.render_s);
    slowest_render_end = std::max(slowest_render_end, r.render_end_s);
    composite_max = std::max(composite_max, r.composite_s);
    rays += r.rays;
    samples += r.samples;
    skipped += r.skipped;
    terminated += r.terminated;
  }
  // Ch. 6's compositing time: from the moment the slowest rank finished rendering to the final
  // image being complete on the display rank (what overlapping with rendering shortens). For a
  // frame of several composites, that of the last one.
  const double after_slowest = all[kDisplayRank].composite_end_s - slowest_render_end;
  if (display() && !quiet_) {
    if (P == 1)
      std::printf("scrim: wrote %s (%dx%d) — rendered in %.3f s (load %.3f s, write %.3f s)\n", wrote.c_str(),
                  scene_.width, scene_.height, record_.render_s, record_.load_s, record_.write_s);
    else if (record_.composites > 1)  // one composite per slab or lens sample
      std::printf("scrim: wrote %s (%dx%d) — %d ranks: rendered in %.3f s, composited (%s, %lld composites) in %.3f s "
                  "(the slowest rank's compositing calls)\n",
                  wrote.c_str(), scene_.width, scene_.height, P, render_max, compositor_->name().c_str(),
                  static_cast<long long>(record_.composites), composite_max);
    else
      std::printf("scrim: wrote %s (%dx%d) — %d ranks: rendered in %.3f s, composited (%s) in %.3f s after the slowest "
                  "render (%.3f s the slowest rank's compositing call)\n",
                  wrote.c_str(), scene_.width, scene_.height, P, render_max, compositor_->name().c_str(), after_slowest,
                  composite_max);
  }
  const std::vector<std::string> traces = tracing_ ? world_.gather(trace_.to_json(world_.rank()), 0) : std::vector<std::string>{};
  comm::collectively(world_, [&] {
    if (!display() || !tracing_) return;
    AtomicFile file(f.trace);
    const std::string text = trace_file(traces);
    file.write(text.data(), text.size());
    file.commit();
  });
  comm::collectively(world_, [&] {
    if (!display() || f.timings.empty()) return;
    nlohmann::json j = {{"volume", source_->info().name},
                        {"width", scene_.width},
                        {"height", scene_.height},
                        {"ranks", P},
                        {"compositor", compositor_->name()},
                        {"renderer", f.dof_reference > 0 ? "thin-lens" : f.dof ? "slice+dof" : f.renderer},
                        {"gl_device", gl_device_},
                        {"gl_handover", gl_handover_},
                        {"device", f.compositing.device},
                        {"transport", compositor_transport(*compositor_)},
                        {"composites", record_.composites},
                        {"threads", scene_.render.threads},
                        {"load_s", record_.load_s},
                        {"render_s", record_.render_s},
                        {"composite_s", record_.composite_s},
                        {"composite_after_slowest_render_s", after_slowest},
                        {"frame_s", record_.frame_s},
                        {"write_s", record_.write_s},
                        {"total_s", total_s},
                        {"rays", rays},
                        {"samples", samples},
                        {"samples_skipped", skipped},
                        {"rays_terminated", terminated},
                        {"non_finite_voxels", non_finite_}};
    if (!decisions_.empty()) j["compositor_decisions"] = decisions_;  // auto: the same on every rank
    j.update(timings_json(all));
    AtomicFile file(f.timings);
    std::string text = j.dump(2) + "\n";
    file.write(text.data(), text.size());
    file.commit();
  });
}

}  // namespace scrim::app
