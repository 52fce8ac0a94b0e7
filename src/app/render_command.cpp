// scrim render [VOLUME] [options]: one volume, one image — in one process, or sort-last under
// mpirun: every rank builds the same k-d decomposition, loads only its brick plus ghost layer,
// renders it on the global sample lattice, and the ranks composite; rank 0 (the display rank)
// writes the image.
//
// Failures: each phase (set-up, load, render, write) ends with a collective agreement, so a
// failure on any rank stops every rank with that rank's message and a non-zero exit; a failure
// inside compositing, where other ranks may be waiting for messages, aborts the job.
//
// A compositor that overlaps compositing with rendering (DSRB) gets its context from the
// bricks' expected screen rects before anyone renders, and each rank starts compositing the
// moment its own render ends: there is no agreement after rendering (a render failure aborts
// the job). The others start once every rank has rendered. A rank the compositor sets aside
// (DSRB's dedicated scheduler) gets no brick: the volume is cut into P − 1.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "default_scene.hpp"
#include "render_flags.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/fault.hpp"
#include "scrim/base/files.hpp"
#include "scrim/base/timer.hpp"
#include "scrim/base/trace.hpp"
#include "scrim/comm/collective_error.hpp"
#include "scrim/comm/schedule.hpp"
#include "scrim/composite/compositor.hpp"
#include "scrim/image/image_io.hpp"
#include "scrim/partition/kd_tree.hpp"
#include "scrim/render/ray_caster.hpp"
#include "scrim/scene/presets.hpp"
#include "volume_loading.hpp"

namespace scrim::app {

namespace {

constexpr int kDisplayRank = 0;

// What one rank measured; all-gathered for --timings.
struct RankRecord {
  double load_s = 0, render_s = 0, composite_s = 0, write_s = 0;
  double render_end_s = 0, composite_end_s = 0;  // since the common start (after a barrier)
  int64_t bytes_sent = 0, bytes_received = 0, messages_sent = 0, rays = 0, samples = 0, skipped = 0, terminated = 0;
  int64_t voxels = 0;
};

void list_compositors() {
  for (const composite::CompositorInfo& c : composite::registry())
    std::printf("%-20s %s  [%s]\n", c.name.c_str(), c.description.c_str(), c.source.c_str());
}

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

void run_render(const RenderFlags& f) {
  const comm::Communicator world = comm::Communicator::world();
  const int me = world.rank(), P = world.size();
  const bool display = me == kDisplayRank;
  if (f.list_presets || f.list_compositors) {
    if (display && f.list_presets)
      for (const std::string& name : scene::builtin_preset_names()) std::cout << name << "\n";
    if (display && f.list_compositors) list_compositors();
    return;
  }
  Stopwatch total;
  scene::Scene s;
  std::unique_ptr<volume::VolumeSource> source;
  std::unique_ptr<composite::Compositor> compositor;
  composite::Options options;
  std::optional<partition::KdTree> tree;
  scene::Camera camera;
  int reserved = -1;  // a rank without a brick (DSRB's dedicated scheduler)

  // Set-up: the scene, its checks, the volume's header, the decomposition and the camera.
  comm::collectively(world, [&] {
    s = !f.scene_file.empty() ? scene::load_scene(f.scene_file) : f.volume.empty() ? default_scene() : scene::Scene{};
    apply_flags(f, s);
    if (s.volume.path.empty())
      throw Error(cat("scene '", f.scene_file, "' names no volume; give one as the first argument"));
    scene::validate(s);
    if (f.print_scene) return;
    if (!image::is_image_extension(f.output))
      throw Error(cat("output '", f.output, "': unknown image extension; use .png (8-bit) or .npy (float32 RGBA)"));
    if (!f.timings.empty() && f.timings == f.output)
      throw Error("--timings and --output name the same file; choose two different paths");
    if (!f.trace.empty() && (f.trace == f.output || f.trace == f.timings))
      throw Error("--trace must name a file of its own, not the --output or --timings file");
    compositor = composite::make_compositor(f.compositor);
    options = f.compositing.options();
    source = open_scene_volume(s.volume);
    std::vector<std::filesystem::path> inputs = source->files();
    if (!f.scene_file.empty()) inputs.push_back(f.scene_file);
    if (std::filesystem::exists(s.transfer_function.preset)) inputs.push_back(s.transfer_function.preset);
    refuse_overwriting_inputs(f.output, inputs);
    if (!f.timings.empty()) refuse_overwriting_inputs(f.timings, inputs);
    const volume::Grid& grid = source->info().grid;
    reserved = compositor->reserved_rank(P, options);
    tree.emplace(grid, reserved >= 0 ? P - 1 : P);
    camera = scene::make_camera(s.camera, grid.world_bounds(), s.width, s.height);
  });
  if (f.print_scene) {
    if (display) std::cout << scene::to_json(s).dump(2) << "\n";
    return;
  }
  // Every rank must have been given the same parameters.
  const std::string mine = scene::to_json(s).dump() + "|" + f.output + "|" + f.compositor;
  const std::string first = world.broadcast(mine, 0);
  comm::agree(world, mine == first ? std::string()
                                   : "this rank was given other parameters than rank 0 (scene, output or compositing "
                                     "options differ); every rank must run the same command line");

  const volume::Grid& grid = source->info().grid;
  const bool has_brick = me != reserved;
  const Box3d owned = has_brick ? tree->brick(me) : Box3d{};
  RankRecord record;
  LoadedVolume loaded;
  // Ranks start their clocks and timelines together, just after a barrier.
  Trace trace;
  Trace* tracing = f.trace.empty() ? nullptr : &trace;
  if (tracing) refuse_overwriting_inputs(f.trace, source->files());
  world.barrier();
  const double t0 = world.wtime();
  trace.restart();
  comm::collectively(world, [&] {
    if (!has_brick) return;
    TraceScope scope(tracing, "load brick", "render");
    Stopwatch clock;
    maybe_inject_fault("load", me);
    loaded = load_region(*source, render::required_region(owned, grid, s.render.shade), s.volume);
    record.load_s = clock.seconds();
    record.voxels = loaded.volume.voxel_count();
  });
  // The transfer function spans the whole volume's range, not the brick's.
  const bool any_finite = loaded.range.lo <= loaded.range.hi && loaded.volume.voxel_count() > 0;
  const double lo = world.min(any_finite ? loaded.range.lo : std::numeric_limits<double>::infinity());
  const double hi = world.max(any_finite ? loaded.range.hi : -std::numeric_limits<double>::infinity());
  const int64_t non_finite = world.sum(loaded.non_finite);

  std::vector<int> order = tree->visibility_order(camera);
  if (reserved >= 0) order.push_back(reserved);
  // An opaque PNG gets its background from the compositor (so TOD-Tree and DSRB can send colour
  // without alpha); .npy and --transparent keep alpha, over a transparent background.
  const bool opaque = image::is_png(f.output) && !s.transparent;
  const image::Rgba background = opaque ? image::Rgba{static_cast<float>(s.background.r), static_cast<float>(s.background.g),
                                                      static_cast<float>(s.background.b), 1.0f}
                                        : image::Rgba{0, 0, 0, 0};
  composite::Context ctx;
  composite::Stats cstats;
  cstats.trace = tracing;
  const bool overlapped = compositor->overlaps_rendering() && P > 1;
  auto make_ctx = [&](const Rect& my_rect) {
    comm::collectively(world, [&] {
      ctx = composite::make_context(world, order, my_rect, s.width, s.height, background, kDisplayRank, options,
                                    s.render.threads);
      compositor->validate(ctx);
    });
  };
  if (overlapped) {
    // Before anyone renders: the context from the expected rects, and the compositor started.
    make_ctx(has_brick ? render::expected_rect(grid, owned, camera) : Rect{});
    trace.set_category(compositor->name());
    compositor->start(ctx, cstats);
  }

  render::PartialImage frame;
  auto render_brick = [&] {
    if (!has_brick) {
      frame.image = image::Image(s.width, s.height, Rect{});
      return;
    }
    scene::TransferFunction tf = scene::make_transfer_function(s.transfer_function, std::isfinite(lo) ? lo : 0,
                                                               std::isfinite(hi) ? hi : 0);
    TraceScope scope(tracing, "render brick", "render");
    maybe_inject_fault("render", me);
    std::function<void()> progress;
    if (overlapped) progress = [&] { compositor->progress(); };
    frame = render::RayCaster(loaded.volume, owned, tf, s.render).render(camera, progress);
    record.render_s = frame.stats.seconds;
  };
  if (overlapped) {
    try {
      render_brick();
    } catch (const std::exception& e) {  // others may already be compositing: stop the job
      comm::abort_job(world, cat("rendering failed: ", e.what()));
    }
  } else {
    comm::collectively(world, render_brick);
  }
  record.render_end_s = world.wtime() - t0;
  if (!overlapped) make_ctx(frame.image.rect());

  image::Image final_image;
  trace.set_category(compositor->name());
  try {
    Stopwatch clock;
    maybe_inject_fault("composite", me);
    compositor->prepare(frame.image, ctx);
    final_image = compositor->compose(frame.image, ctx, cstats);
    record.composite_s = clock.seconds();
    record.composite_end_s = world.wtime() - t0;
  } catch (const std::exception& e) {
    if (P == 1) throw;
    comm::abort_job(world, cat("compositing with ", compositor->name(), " failed: ", e.what()));
  }
  record.bytes_sent = cstats.bytes_sent;
  record.bytes_received = cstats.bytes_received;
  record.messages_sent = cstats.messages_sent;
  record.rays = frame.stats.rays;
  record.samples = frame.stats.samples;
  record.skipped = frame.stats.samples_skipped;
  record.terminated = frame.stats.rays_terminated;

  comm::collectively(world, [&] {
    if (!display) return;
    TraceScope scope(tracing, "write image", "render");
    Stopwatch clock;
    image::PngOptions png{{static_cast<float>(s.background.r), static_cast<float>(s.background.g),
                           static_cast<float>(s.background.b), 1.0f},
                          s.transparent};
    image::write_image(f.output, final_image, png);
    record.write_s = clock.seconds();
  });

  std::vector<RankRecord> all = world.allgather(record);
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
  // image being complete on the display rank (what overlapping with rendering shortens).
  const double after_slowest = all[kDisplayRank].composite_end_s - slowest_render_end;
  if (display) {
    if (P == 1)
      std::printf("scrim: wrote %s (%dx%d) — rendered in %.3f s (load %.3f s, write %.3f s)\n", f.output.c_str(),
                  s.width, s.height, record.render_s, record.load_s, record.write_s);
    else
      std::printf("scrim: wrote %s (%dx%d) — %d ranks: rendered in %.3f s, composited (%s) in %.3f s after the slowest "
                  "render (%.3f s the slowest rank's compositing call)\n",
                  f.output.c_str(), s.width, s.height, P, render_max, compositor->name().c_str(), after_slowest, composite_max);
  }
  const std::vector<std::string> traces = tracing ? world.gather(trace.to_json(me), 0) : std::vector<std::string>{};
  comm::collectively(world, [&] {
    if (!display || !tracing) return;
    AtomicFile file(f.trace);
    const std::string text = trace_file(traces);
    file.write(text.data(), text.size());
    file.commit();
  });
  comm::collectively(world, [&] {
    if (!display || f.timings.empty()) return;
    nlohmann::json j = {{"volume", source->info().name},
                        {"width", s.width},
                        {"height", s.height},
                        {"ranks", P},
                        {"compositor", compositor->name()},
                        {"threads", s.render.threads},
                        {"load_s", record.load_s},
                        {"render_s", record.render_s},
                        {"composite_s", record.composite_s},
                        {"composite_after_slowest_render_s", after_slowest},
                        {"write_s", record.write_s},
                        {"total_s", total.seconds()},
                        {"rays", rays},
                        {"samples", samples},
                        {"samples_skipped", skipped},
                        {"rays_terminated", terminated},
                        {"non_finite_voxels", non_finite}};
    j.update(timings_json(all));
    AtomicFile file(f.timings);
    std::string text = j.dump(2) + "\n";
    file.write(text.data(), text.size());
    file.commit();
  });
}

}  // namespace

Action add_render_command(CLI::App& app) {
  auto f = std::make_shared<RenderFlags>();
  CLI::App* cmd = app.add_subcommand("render", "Render a volume to an image (PNG or float .npy), alone or under mpirun");
  add_render_options(*cmd, *f);
  return [f] { run_render(*f); };
}

}  // namespace scrim::app
