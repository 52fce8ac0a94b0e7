// scrim composite-bench: every compositor (scrim's and IceT's) on the same partial images, in
// the same run.
//
//   mpirun -np P scrim composite-bench --size WxH --source dense|brick|render:VOLUME|dump:DIR
//          --compositors LIST|all --frames N [--json FILE] [--dump DIR] [--radix 4,2]
//
// --warmup untimed frames (one by default), then N frames. A frame starts after a barrier;
// each rank then "renders" for the time --render-delay gives it (none by default) and
// composites. Compositors that overlap compositing with rendering (DSRB) start at once and are
// served while ranks wait; the others start, as in scrim render, after every rank has rendered
// (--start synchronous, the default), or each as soon as its own render ends (--start
// asynchronous). The time of a frame is the compositing time of ch. 6: from the moment the
// slowest rank finished rendering to the final image being complete on the display rank (with
// no delay: from the barrier).
// Per compositor: min, median and max of it, the median whole frame, bytes sent (the most any
// rank sent, and the total), and the largest absolute difference from the serial
// front-to-back reference on the same images (computed outside the timed frames).
//
// --interleave runs the first frame of every compositor (and encoding), then the second of every
// one, and so on, so that a busy spell of a shared machine falls on all of them alike: the way
// to compare them where single runs drift by more than the difference.
//
// A compositor that sets a rank aside (DSRB's dedicated scheduler, the last rank) gets it with
// an empty image; when one is listed, every compositor of the run gets the same P − 1 images.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <thread>
#include <utility>

#include <nlohmann/json.hpp>

#include "cli_values.hpp"
#include "commands.hpp"
#include "composite_flags.hpp"
#include "../gpu/device.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/files.hpp"
#include "scrim/base/strings.hpp"
#include "scrim/base/trace.hpp"
#include "scrim/comm/collective_error.hpp"
#include "scrim/comm/request.hpp"
#include "scrim/comm/schedule.hpp"
#include "scrim/composite/compositor.hpp"
#include "scrim/image/image_io.hpp"
#include "scrim/partition/kd_tree.hpp"
#include "scrim/render/ray_caster.hpp"
#include "render_delay.hpp"
#include "scrim/base/simulation.hpp"
#include "exact_sampling.hpp"
#include "thread_limit.hpp"
#include "volume_loading.hpp"

namespace scrim::app {

namespace fs = std::filesystem;

namespace {

constexpr int kDisplayRank = 0;
constexpr int kReferenceTag = 900;

struct BenchFlags {
  std::string size = "1024x1024", source = "dense", compositors = "all", json, dump, background = "0,0,0,0", trace;
  std::string render_delay = "none", start = "synchronous";
  std::string encodings;  // several --encoding values, each compositor run with each, in one run
  CompositeFlags compositing;
  int frames = 10, warmup = 1, threads = 0;
  unsigned seed = 1, delay_seed = 1;
  bool interleave = false;   // frame by frame through the compositors, not one compositor's frames in a row
  bool timing_only = false;  // SMPI builds: shared pixel buffers, blending charged as γ per pixel
  double gamma = -1;         // s/pixel for --timing-only (default: the machine's, --params)
  double sim_active = 1;     // --timing-only: the modelled active share of every piece (sparse encodings)
};

struct Inputs {
  image::Image mine;
  std::vector<int> order;
  double render_s = -1;  // this rank's render time (render:VOLUME), −1 for generated images
  double work = -1;      // this brick's visible voxels / the most of any brick (model:), −1 otherwise
};

// Premultiplied pixels with alpha up to 0.6 inside `rect`, the same on every run for a seed.
image::Image random_image(int w, int h, const Rect& rect, unsigned seed) {
  image::Image im(w, h, rect, image::Image::Uninitialised{});
  if (sim::timing_only()) return im;  // shared garbage pixels: only their number matters
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0, 1);
  for (float* p = im.floats().data(), *end = p + im.floats().size(); p < end; p += 4) {
    float a = 0.6f * u(rng);
    p[0] = a * u(rng);
    p[1] = a * u(rng);
    p[2] = a * u(rng);
    p[3] = a;
  }
  return im;
}

// `reserved`: a rank that holds no image (−1: none); the others hold the images of P − 1 ranks.
Inputs make_inputs(const BenchFlags& f, int w, int h, const comm::Communicator& world, int reserved) {
  const int me = world.rank(), P = world.size() - (reserved >= 0 ? 1 : 0);
  const bool idle = me == reserved;
  Inputs in;
  // The reserved rank is last in the visibility order, with nothing to show. Returned by move:
  // a copy of every rank's image would cost a full pass over it (and, simulated, a write into
  // the shared block of every rank).
  auto finish = [&](Inputs& done) -> Inputs&& {
    if (idle) done.mine = image::Image(w, h, Rect{});
    if (reserved >= 0) done.order.push_back(reserved);
    return std::move(done);
  };
  if (f.source == "dense") {
    in.mine = random_image(w, h, {0, 0, w, h}, f.seed * 1000003u + static_cast<unsigned>(me));
    for (int r = 0; r < P; ++r) in.order.push_back(r);
    return finish(in);
  }
  if (f.source == "brick") {
    // The screen footprints of a k-d decomposition of a cube under a three-quarter view.
    volume::Grid grid{{513, 513, 513}, {1, 1, 1}, {0, 0, 0}};
    partition::KdTree tree(grid, P);
    scene::Camera camera = scene::Camera::orbit(grid.world_bounds(), 30, 20, 1, {0, 1, 0}, w, h, 30, false);
    if (!idle) {
      const Box3d& b = tree.brick(me);
      in.mine = random_image(w, h, camera.screen_rect({grid.world(b.lo), grid.world(b.hi)}), f.seed * 1000003u + static_cast<unsigned>(me));
    }
    in.order = tree.visibility_order(camera);
    return finish(in);
  }
  if (f.source.rfind("model:", 0) == 0) {
    // Partial images at scale, computed rather than rendered: each rank's rect is the screen
    // footprint of the visible part of its brick (voxels above the data minimum, which the
    // default opacity ramp shows) of a synthetic volume, and its work the count of those voxels.
    const std::string name = f.source.substr(6);
    const std::string base = name.substr(0, name.find(':'));
    if (base != "box" && base != "sphere" && base != "combustion")
      throw Error(cat("--source '", f.source, "': model: takes box, sphere or combustion (optionally :N voxels a side)"));
    std::unique_ptr<volume::VolumeSource> source = volume::open_volume("synthetic:" + name);
    const volume::Grid& grid = source->info().grid;
    partition::KdTree tree(grid, P);
    scene::Camera camera = scene::Camera::orbit(grid.world_bounds(), 30, 20, 1, {0, 1, 0}, w, h, 30, false);
    in.order = tree.visibility_order(camera);
    Box3d visible;  // in voxel coordinates, of this brick
    int64_t count = 0;
    double lo = std::numeric_limits<double>::infinity();
    volume::Volume brick;
    comm::collectively(world, [&] {  // a rank's failed read stops every rank before the collectives below
      if (idle) return;
      brick = source->read_region(render::required_region(tree.brick(me), grid, false));
      volume::dispatch(brick.type(), [&](auto t) {
        using T = decltype(t);
        const T* v = brick.data<T>();
        for (int64_t i = 0; i < brick.voxel_count(); ++i) lo = std::min(lo, static_cast<double>(v[i]));
      });
    });
    lo = world.min(lo);
    if (!idle) {
      const Box3d owned = tree.brick(me);
      const Box3i& region = brick.region();
      const Vec3i n = brick.extent();
      bool any = false;
      volume::dispatch(brick.type(), [&](auto t) {
        using T = decltype(t);
        const T* v = brick.data<T>();
        for (int64_t z = 0; z < n.z; ++z)
          for (int64_t y = 0; y < n.y; ++y)
            for (int64_t x = 0; x < n.x; ++x) {
              const Vec3d g{static_cast<double>(region.lo.x + x), static_cast<double>(region.lo.y + y),
                            static_cast<double>(region.lo.z + z)};
              if (!(g.x >= owned.lo.x && g.x < owned.hi.x && g.y >= owned.lo.y && g.y < owned.hi.y && g.z >= owned.lo.z &&
                    g.z < owned.hi.z))
                continue;
              if (!(static_cast<double>(v[(z * n.y + y) * n.x + x]) > lo)) continue;
              ++count;
              const Box3d cell{g - Vec3d{1, 1, 1}, g + Vec3d{1, 1, 1}};  // its interpolation reach
              visible = any ? Box3d{min(visible.lo, cell.lo), max(visible.hi, cell.hi)} : cell;
              any = true;
            }
      });
      if (any) {
        visible = intersect(visible, owned);
        in.mine = random_image(w, h, camera.screen_rect({grid.world(visible.lo), grid.world(visible.hi)}),
                               f.seed * 1000003u + static_cast<unsigned>(me));
      } else {
        in.mine = image::Image(w, h, Rect{});
      }
    }
    const double most = world.max(static_cast<double>(count));
    in.work = most > 0 ? static_cast<double>(count) / most : 0;
    return finish(in);
  }
  if (f.source.rfind("render:", 0) == 0) {
    // Real partial images: each rank renders its brick of the volume once, with the defaults of
    // scrim render.
    scene::Scene s;
    s.volume.path = f.source.substr(7);
    s.width = w;
    s.height = h;
    // A rank that fails to open or read stops every rank before the collectives below.
    std::unique_ptr<volume::VolumeSource> source;
    comm::collectively(world, [&] {
      source = open_scene_volume(s.volume);
      check_renderable_grid(source->info().grid, source->info().name, "");
    });
    const volume::Grid& grid = source->info().grid;
    partition::KdTree tree(grid, P);
    const Box3d owned = idle ? Box3d{} : tree.brick(me);
    LoadedVolume loaded;
    comm::collectively(world, [&] {
      if (!idle) loaded = load_region(*source, render::required_region(owned, grid, false), s.volume);
    });
    const bool any = !idle && loaded.range.lo <= loaded.range.hi;
    const double lo = world.min(any ? loaded.range.lo : std::numeric_limits<double>::infinity());
    const double hi = world.max(any ? loaded.range.hi : -std::numeric_limits<double>::infinity());
    scene::TransferFunction tf = scene::make_transfer_function(s.transfer_function, lo, hi);
    scene::Camera camera = scene::make_camera(s.camera, grid.world_bounds(), w, h);
    in.order = tree.visibility_order(camera);
    if (idle) {
      in.render_s = 0;
      return finish(in);
    }
    render::PartialImage rendered = render::RayCaster(loaded.volume, owned, tf, s.render).render(camera);
    in.mine = std::move(rendered.image);
    in.render_s = rendered.stats.seconds;
    return finish(in);
  }
  if (f.source.rfind("dump:", 0) == 0) {
    // Exactly the inputs an earlier --dump wrote.
    const fs::path dir = f.source.substr(5);
    comm::collectively(world, [&] {  // a rank that cannot read its part stops every rank
      nlohmann::json layout = nlohmann::json::parse(read_text_file(dir / "layout.json", "dump layout"));
      if (layout["ranks"].get<int>() != P)
        throw Error(cat("dump '", dir.string(), "' holds ", layout["ranks"].get<int>(), " ranks' images; run with -np ",
                        layout["ranks"].get<int>()));
      image::Image full = image::read_npy(dir / cat("rank_", me, ".npy"));
      auto r = layout["rects"][static_cast<std::size_t>(me)];
      Rect rect{r[0].get<int>(), r[1].get<int>(), r[2].get<int>(), r[3].get<int>()};
      in.mine = image::Image(full.width(), full.height(), rect, image::Image::Uninitialised{});
      for (int y = rect.y0; y < rect.y1; ++y) std::copy_n(full.row(y) + 4 * rect.x0, 4 * rect.width(), in.mine.row(y));
      in.order = layout["order"].get<std::vector<int>>();
    });
    return in;  // as dumped (a reserved rank's image must be empty there: the compositor checks)
  }
  throw Error(cat("--source '", f.source, "' must be dense, brick, model:box|sphere|combustion[:N], render:VOLUME or dump:DIR"));
}

// --json and --trace against each other and against every file the run reads (--params, a
// file: render delay, a render: volume, a dump: directory's files); --dump must not be the
// dump: source it reads.
void check_bench_outputs(const BenchFlags& f) {
  std::vector<fs::path> inputs{f.compositing.params};
  if (f.render_delay.rfind("file:", 0) == 0) inputs.emplace_back(f.render_delay.substr(5));
  if (f.source.rfind("render:", 0) == 0) inputs.emplace_back(f.source.substr(7));
  if (f.source.rfind("dump:", 0) == 0) {
    const fs::path dir = f.source.substr(5);
    std::error_code ec;
    if (!f.dump.empty() && fs::exists(dir, ec) && fs::equivalent(dir, f.dump, ec))
      throw Error(cat("--dump '", f.dump, "' is the --source dump:", dir.string(), " directory that this run reads; "
                      "choose another directory"));
    for (const auto& e : fs::directory_iterator(dir, ec)) inputs.push_back(e.path());
  }
  check_outputs({{"--json", f.json}, {"--trace", f.trace}}, inputs);
}

// Every rank's partial image on the display rank, in visibility order (outside the timed frames).
std::vector<image::Image> gather_inputs(const composite::Context& ctx, const image::Image& mine) {
  const comm::Communicator& world = *ctx.comm;
  std::vector<image::Image> all;
  if (world.rank() != ctx.display_rank) {
    if (!mine.rect().empty()) comm::Request::send(world, mine.floats(), ctx.display_rank, kReferenceTag).wait();
    return all;
  }
  for (int r : ctx.order) {
    if (r == world.rank()) {
      all.push_back(mine);
      continue;
    }
    image::Image im(ctx.width, ctx.height, ctx.rects[static_cast<std::size_t>(r)], image::Image::Uninitialised{});
    if (!im.rect().empty()) comm::Request::receive(world, im.floats(), r, kReferenceTag).wait();
    all.push_back(std::move(im));
  }
  return all;
}

std::vector<std::string> chosen(const std::string& list) {
  std::vector<std::string> names;
  if (list == "all") {
    for (const composite::CompositorInfo& c : composite::registry())
      if (c.ordered) names.push_back(c.name);
    return names;
  }
  for (const std::string& n : split(list, ", ")) {
    composite::make_compositor(n);  // throws for unknown names
    names.push_back(n);
  }
  return names;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

void write_text(const fs::path& path, const std::string& text) {
  AtomicFile file(path);
  file.write(text.data(), text.size());
  file.commit();
}

void run_bench(const BenchFlags& f) {
  const comm::Communicator world = comm::Communicator::world();
  const int me = world.rank(), P = world.size();
  const bool display = me == kDisplayRank;
  int w = 0, h = 0;
  Inputs in;
  std::vector<std::string> names;
  composite::Options options;
  int reserved = -1;
  std::optional<RenderDelay> delay;
  // Every rank runs the same frames of the same compositors (a rank given other --frames would
  // wait for ever in a frame the others never start).
  const std::string loops = cat(f.size, "|", f.compositors, "|", f.encodings, "|", f.frames, "|", f.warmup, "|", f.interleave,
                                "|", f.json.empty(), f.trace.empty(), f.dump.empty(), f.timing_only);
  comm::agree(world, world.broadcast(loops, kDisplayRank) == loops
                         ? std::string()
                         : "this rank was given other parameters than rank 0 (size, compositors, frames or outputs differ); "
                           "every rank must run the same command line");
  comm::collectively(world, [&] {  // every check on every rank, before the inputs' collectives
    std::tie(w, h) = parse_size(f.size, "--size");
    const std::vector<double> bg = parse_doubles(f.background, 4, "--background");
    if (!std::all_of(bg.begin(), bg.end(), [](double v) { return v >= 0 && v <= 1; }) || bg[0] > bg[3] || bg[1] > bg[3] ||
        bg[2] > bg[3])
      throw Error(cat("--background ", f.background, " must be premultiplied r,g,b,a in [0, 1] with r, g, b ≤ a"));
    if (f.frames < 1) throw Error("--frames must be at least 1");
    if (f.warmup < 0) throw Error("--warmup must be 0 or more");
    if (f.start != "synchronous" && f.start != "asynchronous")
      throw Error(cat("--start '", f.start, "' must be synchronous (after every rank rendered) or asynchronous"));
    options = f.compositing.options();
    for (const std::string& e : split(f.encodings, ",")) {  // each --encodings value, before anything runs
      CompositeFlags one = f.compositing;
      one.encoding = e;
      (void)one.options();
    }
    names = chosen(f.compositors);
    if (names.empty()) throw Error(cat("--compositors '", f.compositors, "' names no compositor; give names or all"));
    for (const std::string& n : names) reserved = std::max(reserved, composite::make_compositor(n)->reserved_rank(P, options));
    check_threads(f.threads, "--threads");
    if (!f.dump.empty() && !fs::is_directory(f.dump))
      throw Error(cat("--dump '", f.dump, "' is not a directory; create it first"));
    check_bench_outputs(f);
    if (f.timing_only) sim::enable_timing_only(f.gamma >= 0 ? f.gamma : options.machine.gamma);
    if (f.sim_active != 1) {
      if (!f.timing_only) throw Error("--sim-active-fraction models pieces without pixels: it needs --timing-only");
      sim::set_active_fraction(f.sim_active);
    }
  });
  in = make_inputs(f, w, h, world, reserved);  // each rank's reads in collectives of their own
  comm::collectively(world, [&] { delay.emplace(f.render_delay, f.delay_seed, in.render_s, in.work); });
  composite::Context ctx;
  comm::collectively(world, [&] {
    std::vector<double> bg = parse_doubles(f.background, 4, "--background");
    ctx = composite::make_context(world, in.order, in.mine.rect(), w, h,
                                  image::Rgba{static_cast<float>(bg[0]), static_cast<float>(bg[1]), static_cast<float>(bg[2]),
                                              static_cast<float>(bg[3])},
                                  kDisplayRank, options, f.threads);
  });
  // The serial reference, for the error column (not in timing-only simulation: its pixels are
  // garbage, and P full images on one rank would not fit).
  const std::vector<image::Image> reference_inputs =
      f.timing_only ? std::vector<image::Image>{} : gather_inputs(ctx, in.mine);
  const image::Image reference = display && !f.timing_only
                                     ? composite::serial_reference(reference_inputs, ctx.background, f.threads)
                                     : image::Image();
  if (!f.dump.empty()) {
    comm::collectively(world, [&] { image::write_npy(fs::path(f.dump) / cat("rank_", me, ".npy"), in.mine); });
    if (display) {
      nlohmann::json rects = nlohmann::json::array();
      for (const Rect& r : ctx.rects) rects.push_back({r.x0, r.y0, r.x1, r.y1});
      write_text(fs::path(f.dump) / "layout.json",
                 nlohmann::json{{"ranks", P}, {"width", w}, {"height", h}, {"order", in.order}, {"rects", rects}}.dump(2));
    }
  }

  // The last timed frame of every compositor goes into the trace, on one timeline.
  Trace trace;
  if (!f.trace.empty()) {
    world.barrier();
    trace.restart();
  }
  nlohmann::json results = nlohmann::json::array();
  if (display) {
    std::printf("%d ranks, %dx%d, source %s, %d frames (+%d warm-up)", P, w, h, f.source.c_str(), f.frames, f.warmup);
    if (reserved >= 0) std::printf("; rank %d holds no image (DSRB's scheduler)", reserved);
    if (!delay->none())
      std::printf("\nrender delay %s (seed %u), others start %s; times run from the slowest render's end to the final image",
                  f.render_delay.c_str(), f.delay_seed, f.start.c_str());
    else
      std::printf("; times are the slowest rank's");
    std::printf("\n%-30s %10s %10s %10s %10s %12s %12s %10s %9s %9s %9s %10s  %s\n", "compositor", "median ms", "min ms", "max ms",
                "frame ms", "sent max MB", "sent all MB", "wire/dense", "encode ms", "blend ms", "comm ms", "max error", "parameters");
  }
  // Each compositor with each encoding of --encodings (or just --encoding).
  std::vector<std::pair<std::string, composite::Encoding>> pairs;
  for (const std::string& name : names) {
    if (f.encodings.empty() || name.starts_with("icet:")) {  // IceT sends its own run-length images
      pairs.emplace_back(name, options.wire.encoding);
      continue;
    }
    for (const std::string& e : split(f.encodings, ",")) {
      CompositeFlags one = f.compositing;
      one.encoding = e;
      pairs.emplace_back(name, one.options().wire.encoding);
    }
  }
  // What one (compositor, encoding) pair measured over its frames.
  struct Run {
    std::string name, label;
    composite::Encoding encoding;
    std::unique_ptr<gpu::Device> device;  // --device: TOD-Tree on device buffers
    std::unique_ptr<composite::Compositor> c;
    std::vector<double> times, frames, encodes, blends;
    std::vector<double> starts;  // of the timed frames, from the first pair's first frame
    composite::Stats last;
    image::Image out;
  };
  std::vector<Run> measured;
  for (const auto& [name, encoding] : pairs) {
    Run& run = measured.emplace_back();
    run.name = name;
    run.encoding = encoding;
    run.label = (encoding == composite::Encoding::dense && f.encodings.empty()) || name.starts_with("icet:")
                    ? name
                    : cat(name, " [", composite::name_of(encoding), "]");
    ctx.options.wire.encoding = encoding;
    comm::collectively(world, [&] {
      run.c = name == "tod-tree" ? make_compositor_on_device(name, f.compositing, run.device) : composite::make_compositor(name);
    });
    comm::collectively(world, [&] { run.c->validate(ctx); });
  }
  double bench_t0 = -1;
  auto one_frame = [&](Run& run, int frame) {
    const std::string& name = run.name;
    composite::Compositor* c = run.c.get();
    ctx.options.wire.encoding = run.encoding;
    composite::Stats stats;
    const bool traced = !f.trace.empty() && frame == f.warmup + f.frames - 1;
    if (traced) {
      trace.set_category(name);
      stats.trace = &trace;
    }
    const bool overlaps = c->overlaps_rendering();  // auto may change its mind between frames
    c->prepare(in.mine, ctx);
    const double wait = me == reserved ? 0.0 : delay->seconds(frame, me, P);  // the reserved rank renders nothing
    world.barrier();
    const double t0 = world.wtime();
    if (bench_t0 < 0) bench_t0 = t0;
    std::optional<TraceScope> whole;
    if (traced) whole.emplace(&trace, name.c_str());
    if (overlaps) c->start(ctx, stats);
    // "Rendering": this rank waits its delay; an overlapping compositor is served meanwhile. The
    // render is timed from start()'s return: what start() costs is the compositor's, in the frame
    // (from t0) and not in the render time that auto reads as imbalance.
    const double render_t0 = world.wtime();
    if (wait > 0) {
      TraceScope rendering(traced ? &trace : nullptr, "render (simulated)", "render");
      if (sim::available()) {
        // Simulated time: busy in slices of 50 µs, serving an overlapping compositor between.
        for (double left = wait; left > 0;) {
          const double d = overlaps ? std::min(left, 50e-6) : left;
          sim::compute(d);
          left -= d;
          if (overlaps) c->progress();
        }
      } else {
        while (world.wtime() - render_t0 < wait) {
          if (overlaps) c->progress();
          std::this_thread::sleep_for(std::chrono::microseconds(overlaps ? 20 : 200));
        }
      }
    }
    const double rendered = world.wtime() - render_t0;
    ctx.render_seconds = rendered;
    ctx.render_end = sim::now();
    if (!overlaps && f.start == "synchronous") world.barrier();
    run.out = c->compose(in.mine, ctx, stats);
    whole.reset();
    const double done = world.wtime() - t0;
    // Ch. 6's compositing time: the final image on the display, less the slowest render.
    const double slowest_render = world.max(rendered);
    const double final_image = world.broadcast(done, ctx.display_rank);
    const double frame_time = world.max(done);
    if (frame >= f.warmup) {  // the first frames warm up
      run.times.push_back(delay->none() ? frame_time : final_image - slowest_render);
      run.frames.push_back(frame_time);
      run.encodes.push_back(world.max(stats.encode_seconds));
      run.blends.push_back(world.max(stats.blend_seconds));
      run.starts.push_back(t0 - bench_t0);
    }
    run.last = stats;
  };
  auto report = [&](Run& run) {
    const std::string& name = run.name;
    const composite::Encoding encoding = run.encoding;
    const std::string& label = run.label;
    composite::Compositor* c = run.c.get();
    const composite::Stats& last = run.last;
    const image::Image& out = run.out;
    const std::vector<double>&times = run.times, &frames = run.frames, &encodes = run.encodes, &blends = run.blends;
    const double sent_max = world.max(static_cast<double>(last.bytes_sent));
    const double sent_all = static_cast<double>(world.sum(last.bytes_sent));
    const double dense_all = static_cast<double>(world.sum(last.dense_bytes_sent));
    const double messages_max = world.max(static_cast<double>(last.messages_sent));
    const double messages_all = static_cast<double>(world.sum(last.messages_sent));
    const double error = display && !f.timing_only ? image::max_abs_difference(out, reference) : 0.0;
    // Figures particular to the compositor (DSRB's scheduler), from whichever rank has them.
    nlohmann::json figures = nlohmann::json::object();
    // (A rank without any sends nothing: an empty text.)
    for (const std::string& text :
         world.gather(last.figures.empty() ? std::string() : nlohmann::json(last.figures).dump(), ctx.display_rank)) {
      if (text.empty()) continue;
      const nlohmann::json one = nlohmann::json::parse(text);  // items() refers into it
      for (const auto& [key, value] : one.items()) figures[key] = value;
    }
    if (!f.dump.empty() && display) image::write_npy(fs::path(f.dump) / cat("final_", name == "" ? "x" : name, ".npy"), out);
    if (!display) return;
    const double med = median(times), frame_med = median(frames);
    const double lo = *std::min_element(times.begin(), times.end()), hi = *std::max_element(times.begin(), times.end());
    char error_cell[32] = "n/a";  // timing-only simulation: the pixels are garbage
    if (!f.timing_only) std::snprintf(error_cell, sizeof error_cell, "%.2g", error);
    const double encode_med = median(encodes), blend_med = median(blends);
    const double ratio = dense_all > 0 ? sent_all / dense_all : 1.0;
    std::printf("%-30s %10.3f %10.3f %10.3f %10.3f %12.2f %12.2f %10.3f %9.3f %9.3f %9.3f %10s  %s\n", label.c_str(), 1e3 * med,
                1e3 * lo, 1e3 * hi, 1e3 * frame_med, sent_max / 1e6, sent_all / 1e6, ratio, 1e3 * encode_med, 1e3 * blend_med,
                1e3 * std::max(0.0, med - encode_med - blend_med), error_cell, c->parameters(ctx).c_str());
    std::fflush(stdout);
    results.push_back({{"compositor", c->name()},
                       {"label", label},
                       {"encoding", name.starts_with("icet:") ? "icet" : composite::name_of(encoding)},
                       {"pixel_format", f.compositing.pixel_format},
                       {"compression", f.compositing.compress},
                       {"wire_over_dense", ratio},
                       {"dense_bytes_total", dense_all},
                       {"encode_median_s", encode_med},
                       {"blend_median_s", blend_med},
                       {"transport", compositor_transport(*c)},
                       {"parameters", c->parameters(ctx)},
                       {"ranks", P},
                       {"width", w},
                       {"height", h},
                       {"source", f.source},
                       {"render_delay", f.render_delay},
                       {"delay_seed", f.delay_seed},
                       {"start", c->overlaps_rendering() ? "overlapped" : f.start},
                       {"decision", last.decision},
                       {"frames", f.frames},
                       {"median_s", med},
                       {"min_s", lo},
                       {"max_s", hi},
                       {"times_s", times},
                       {"frame_median_s", frame_med},
                       {"frame_times_s", frames},
                       {"frame_starts_s", run.starts},
                       {"max_abs_error", f.timing_only ? nlohmann::json(nullptr) : nlohmann::json(error)},
                       {"timing_only", f.timing_only},
                       {"bytes_sent_max", sent_max},
                       {"bytes_sent_total", sent_all},
                       {"messages_sent_max", messages_max},
                       {"messages_sent_total", messages_all},
                       {"figures", figures}});
  };
  // Sequential: each pair's frames in a row, reported as it ends. Interleaved: frame by frame
  // through the pairs, so that what the shared machine does meanwhile falls on all of them alike.
  if (f.interleave) {
    for (int frame = 0; frame < f.warmup + f.frames; ++frame)
      for (Run& run : measured) one_frame(run, frame);
    for (Run& run : measured) report(run);
  } else {
    for (Run& run : measured) {
      for (int frame = 0; frame < f.warmup + f.frames; ++frame) one_frame(run, frame);
      report(run);
    }
  }
  comm::collectively(world, [&] {
    if (display && !f.json.empty()) write_text(f.json, results.dump(2) + "\n");
  });
  if (!f.trace.empty()) {
    const std::vector<std::string> traces = world.gather(trace.to_json(me), 0);
    comm::collectively(world, [&] {
      if (display) write_text(f.trace, trace_file(traces));
    });
  }
}

}  // namespace

Action add_composite_bench_command(CLI::App& app) {
  auto f = std::make_shared<BenchFlags>();
  CLI::App* cmd = app.add_subcommand("composite-bench", "Time every compositor on the same partial images (under mpirun)");
  cmd->add_option("--size", f->size, "Image size WxH")->capture_default_str();
  cmd->add_option("--source", f->source,
                  "Partial images: dense (every pixel), brick (k-d footprints of a cube), model:box|sphere|combustion[:N] "
                  "(footprints of the visible part of each brick, computed), render:VOLUME (rendered), or dump:DIR "
                  "(an earlier --dump)")
      ->capture_default_str();
  cmd->add_option("--compositors", f->compositors, "Comma-separated names, or all (every ordered one)")->capture_default_str();
  cmd->add_option("--frames", f->frames, "Timed frames per compositor (after the warm-up)")->capture_default_str();
  cmd->add_option("--warmup", f->warmup, "Untimed frames before them (0 suits --timing-only: simulated time does not "
                  "depend on warm caches)")->capture_default_str();
  cmd->add_option("--json", f->json, "Write the results as JSON");
  cmd->add_flag("--interleave", f->interleave,
                "Run frame 1 of every compositor (and encoding), then frame 2 of every one, …: a shared machine's "
                "slow spells then fall on all of them alike (results are printed at the end)");
  cmd->add_option("--dump", f->dump, "Write each rank's partial image and each final image as .npy into DIR");
  f->compositing.add_to(*cmd);
  cmd->add_option("--encodings", f->encodings,
                  "Run every compositor with each of these encodings (e.g. dense,sparse,auto), in one run");
  cmd->add_option("--background", f->background, "Background r,g,b,a (premultiplied) blended once, at the end")
      ->capture_default_str();
  cmd->add_option("--threads", f->threads, "OpenMP threads for blending (default: all)");
  cmd->add_option("--seed", f->seed, "Seed of the dense and brick pixel values")->capture_default_str();
  cmd->add_option("--trace", f->trace, "Per-rank timeline of each compositor's last frame (Chrome trace JSON, for Perfetto)");
  cmd->add_option("--render-delay", f->render_delay,
                  "Simulated render imbalance: none, uniform:MIN_MS,MAX_MS, skewed:FRACTION,MS, file:DELAYS.json, or "
                  "measured (each rank's render time of a render: source), or model:MS (MS × the brick's share of "
                  "visible voxels, model: sources)")
      ->capture_default_str();
  cmd->add_option("--delay-seed", f->delay_seed, "Seed of the random render delays")->capture_default_str();
  cmd->add_option("--start", f->start,
                  "When compositors that do not overlap rendering start: synchronous (after every rank rendered, as in "
                  "scrim render) or asynchronous (each rank as its render ends)")
      ->capture_default_str();
  cmd->add_flag("--timing-only", f->timing_only,
                "Simulation (the smpi build under smpirun): real message sizes, shared garbage pixels, blending charged "
                "as --gamma per pixel of simulated time; no error column");
  cmd->add_option("--sim-active-fraction", f->sim_active,
                  "--timing-only: the share of each piece's pixels taken as active, which sparse encodings send and blend")
      ->capture_default_str();
  cmd->add_option("--gamma", f->gamma, "Blend seconds per pixel for --timing-only (default: --params', else built in)");
  return [f] { run_bench(*f); };
}

}  // namespace scrim::app
