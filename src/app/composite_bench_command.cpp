// scrim composite-bench: every compositor (scrim's and IceT's) on the same partial images, in
// the same run.
//
//   mpirun -np P scrim composite-bench --size WxH --source dense|brick|render:VOLUME|dump:DIR
//          --compositors LIST|all --frames N [--json FILE] [--dump DIR] [--radix 4,2]
//
// One warm-up frame, then N frames. A frame starts after a barrier and ends when the final
// image is complete on the display rank; its time is the maximum over ranks. Per compositor:
// min, median and max frame time, bytes sent (the most any rank sent, and the total), and the
// largest absolute difference from the serial front-to-back reference on the same images
// (computed outside the timed frames).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>

#include <nlohmann/json.hpp>

#include "cli_values.hpp"
#include "commands.hpp"
#include "composite_flags.hpp"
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
#include "volume_loading.hpp"

namespace scrim::app {

namespace fs = std::filesystem;

namespace {

constexpr int kDisplayRank = 0;
constexpr int kReferenceTag = 900;

struct BenchFlags {
  std::string size = "1024x1024", source = "dense", compositors = "all", json, dump, background = "0,0,0,0", trace;
  CompositeFlags compositing;
  int frames = 10, threads = 0;
  unsigned seed = 1;
};

struct Inputs {
  image::Image mine;
  std::vector<int> order;
};

// Premultiplied pixels with alpha up to 0.6 inside `rect`, the same on every run for a seed.
image::Image random_image(int w, int h, const Rect& rect, unsigned seed) {
  image::Image im(w, h, rect, image::Image::Uninitialised{});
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

Inputs make_inputs(const BenchFlags& f, int w, int h, const comm::Communicator& world) {
  const int me = world.rank(), P = world.size();
  Inputs in;
  if (f.source == "dense") {
    in.mine = random_image(w, h, {0, 0, w, h}, f.seed * 1000003u + static_cast<unsigned>(me));
    for (int r = 0; r < P; ++r) in.order.push_back(r);
    return in;
  }
  if (f.source == "brick") {
    // The screen footprints of a k-d decomposition of a cube under a three-quarter view.
    volume::Grid grid{{513, 513, 513}, {1, 1, 1}, {0, 0, 0}};
    partition::KdTree tree(grid, P);
    scene::Camera camera = scene::Camera::orbit(grid.world_bounds(), 30, 20, 1, {0, 1, 0}, w, h, 30, false);
    const Box3d& b = tree.brick(me);
    in.mine = random_image(w, h, camera.screen_rect({grid.world(b.lo), grid.world(b.hi)}), f.seed * 1000003u + static_cast<unsigned>(me));
    in.order = tree.visibility_order(camera);
    return in;
  }
  if (f.source.rfind("render:", 0) == 0) {
    // Real partial images: each rank renders its brick of the volume once, with the defaults of
    // scrim render.
    scene::Scene s;
    s.volume.path = f.source.substr(7);
    s.width = w;
    s.height = h;
    std::unique_ptr<volume::VolumeSource> source = open_scene_volume(s.volume);
    const volume::Grid& grid = source->info().grid;
    partition::KdTree tree(grid, P);
    const Box3d owned = tree.brick(me);
    LoadedVolume loaded = load_region(*source, render::required_region(owned, grid, false), s.volume);
    const double lo = world.min(loaded.range.lo), hi = world.max(loaded.range.hi);
    scene::TransferFunction tf = scene::make_transfer_function(s.transfer_function, lo, hi);
    scene::Camera camera = scene::make_camera(s.camera, grid.world_bounds(), w, h);
    in.mine = render::RayCaster(loaded.volume, owned, tf, s.render).render(camera).image;
    in.order = tree.visibility_order(camera);
    return in;
  }
  if (f.source.rfind("dump:", 0) == 0) {
    // Exactly the inputs an earlier --dump wrote.
    const fs::path dir = f.source.substr(5);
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
    return in;
  }
  throw Error(cat("--source '", f.source, "' must be dense, brick, render:VOLUME or dump:DIR"));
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
  comm::collectively(world, [&] {
    std::tie(w, h) = parse_size(f.size, "--size");
    if (f.frames < 1) throw Error("--frames must be at least 1");
    options = f.compositing.options();
    names = chosen(f.compositors);
    if (!f.dump.empty() && display && !fs::is_directory(f.dump))
      throw Error(cat("--dump '", f.dump, "' is not a directory; create it first"));
    in = make_inputs(f, w, h, world);
  });
  composite::Context ctx;
  comm::collectively(world, [&] {
    std::vector<double> bg = parse_doubles(f.background, 4, "--background");
    ctx = composite::make_context(world, in.order, in.mine.rect(), w, h,
                                  image::Rgba{static_cast<float>(bg[0]), static_cast<float>(bg[1]), static_cast<float>(bg[2]),
                                              static_cast<float>(bg[3])},
                                  kDisplayRank, options, f.threads);
  });
  const std::vector<image::Image> reference_inputs = gather_inputs(ctx, in.mine);
  const image::Image reference =
      display ? composite::serial_reference(reference_inputs, ctx.background, f.threads) : image::Image();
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
  if (display)
    std::printf("%d ranks, %dx%d, source %s, %d frames (+1 warm-up); times are the slowest rank's\n", P, w, h,
                f.source.c_str(), f.frames);
  if (display) std::printf("%-30s %10s %10s %10s %12s %12s %10s  %s\n", "compositor", "median ms", "min ms", "max ms",
                           "sent max MB", "sent all MB", "max error", "parameters");
  for (const std::string& name : names) {
    std::unique_ptr<composite::Compositor> c = composite::make_compositor(name);
    comm::collectively(world, [&] { c->validate(ctx); });
    std::vector<double> times;
    composite::Stats last;
    image::Image out;
    for (int frame = 0; frame <= f.frames; ++frame) {
      composite::Stats stats;
      const bool traced = !f.trace.empty() && frame == f.frames;
      if (traced) {
        trace.set_category(name);
        stats.trace = &trace;
      }
      c->prepare(in.mine, ctx);
      world.barrier();
      const double t0 = world.wtime();
      std::optional<TraceScope> whole;
      if (traced) whole.emplace(&trace, name.c_str());
      out = c->compose(in.mine, ctx, stats);
      whole.reset();
      const double elapsed = world.max(world.wtime() - t0);
      if (frame > 0) times.push_back(elapsed);  // frame 0 warms up
      last = stats;
    }
    const double sent_max = world.max(static_cast<double>(last.bytes_sent));
    const double sent_all = static_cast<double>(world.sum(last.bytes_sent));
    const double error = display ? image::max_abs_difference(out, reference) : 0.0;
    if (!f.dump.empty() && display) image::write_npy(fs::path(f.dump) / cat("final_", name == "" ? "x" : name, ".npy"), out);
    if (!display) continue;
    const double med = median(times);
    const double lo = *std::min_element(times.begin(), times.end()), hi = *std::max_element(times.begin(), times.end());
    std::printf("%-30s %10.3f %10.3f %10.3f %12.2f %12.2f %10.2g  %s\n", name.c_str(), 1e3 * med, 1e3 * lo, 1e3 * hi,
                sent_max / 1e6, sent_all / 1e6, error, c->parameters(ctx).c_str());
    std::fflush(stdout);
    results.push_back({{"compositor", name},
                       {"parameters", c->parameters(ctx)},
                       {"ranks", P},
                       {"width", w},
                       {"height", h},
                       {"source", f.source},
                       {"frames", f.frames},
                       {"median_s", med},
                       {"min_s", lo},
                       {"max_s", hi},
                       {"times_s", times},
                       {"max_abs_error", error},
                       {"bytes_sent_max", sent_max},
                       {"bytes_sent_total", sent_all}});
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
                  "Partial images: dense (every pixel), brick (k-d footprints of a cube), render:VOLUME (rendered), "
                  "or dump:DIR (an earlier --dump)")
      ->capture_default_str();
  cmd->add_option("--compositors", f->compositors, "Comma-separated names, or all (every ordered one)")->capture_default_str();
  cmd->add_option("--frames", f->frames, "Timed frames per compositor (after one warm-up)")->capture_default_str();
  cmd->add_option("--json", f->json, "Write the results as JSON");
  cmd->add_option("--dump", f->dump, "Write each rank's partial image and each final image as .npy into DIR");
  f->compositing.add_to(*cmd);
  cmd->add_option("--background", f->background, "Background r,g,b,a (premultiplied) blended once, at the end")
      ->capture_default_str();
  cmd->add_option("--threads", f->threads, "OpenMP threads for blending (default: all)");
  cmd->add_option("--seed", f->seed, "Seed of the dense and brick pixel values")->capture_default_str();
  cmd->add_option("--trace", f->trace, "Per-rank timeline of each compositor's last frame (Chrome trace JSON, for Perfetto)");
  return [f] { run_bench(*f); };
}

}  // namespace scrim::app
