#include "bench_inputs.hpp"


#include <filesystem>
#include <limits>
#include <random>

#include <nlohmann/json.hpp>

#include "scrim/base/error.hpp"
#include "scrim/base/files.hpp"
#include "scrim/base/simulation.hpp"
#include "scrim/comm/collective_error.hpp"
#include "scrim/comm/request.hpp"
#include "scrim/image/image_io.hpp"
#include "scrim/image/sparse_image.hpp"
#include "scrim/partition/kd_tree.hpp"
#include "scrim/render/ray_caster.hpp"
#include "scrim/scene/scene.hpp"
#include "exact_sampling.hpp"
#include "volume_loading.hpp"

namespace scrim::app {

namespace fs = std::filesystem;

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

namespace {

constexpr int kReferenceTag = 900;

// What every source shares: this rank, the ranks that hold images, the reserved one.
struct Ranks {
  int me, P;  // P: the ranks that hold images
  bool idle;  // this rank is the reserved one
};

// Dense: every pixel of the screen, random.
void dense_inputs(BenchInputs& in, unsigned seed, int w, int h, const Ranks& rk) {
  const int me = rk.me, P = rk.P;
  in.mine = random_image(w, h, {0, 0, w, h}, seed * 1000003u + static_cast<unsigned>(me));
  for (int r = 0; r < P; ++r) in.order.push_back(r);
  }

// Brick: the screen footprints of a k-d decomposition of a cube under a three-quarter view.
void brick_inputs(BenchInputs& in, unsigned seed, int w, int h, const Ranks& rk) {
  const int me = rk.me, P = rk.P;
  const bool idle = rk.idle;
  volume::Grid grid{{513, 513, 513}, {1, 1, 1}, {0, 0, 0}};
  partition::KdTree tree(grid, P);
  scene::Camera camera = scene::Camera::orbit(grid.world_bounds(), 30, 20, 1, {0, 1, 0}, w, h, 30, false);
  if (!idle) {
    const Box3d& b = tree.brick(me);
    in.mine = random_image(w, h, camera.screen_rect({grid.world(b.lo), grid.world(b.hi)}), seed * 1000003u + static_cast<unsigned>(me));
  }
  in.order = tree.visibility_order(camera);
}

}  // namespace

double smallest_value(const volume::Volume& brick) {
  double lo = std::numeric_limits<double>::infinity();
  volume::dispatch(brick.type(), [&](auto t) {
    using T = decltype(t);
    const T* v = brick.data<T>();
    for (int64_t i = 0; i < brick.voxel_count(); ++i) lo = std::min(lo, static_cast<double>(v[i]));
  });
  return lo;
}

Box3d visible_part(const volume::Volume& brick, const Box3d& owned, double lo, int64_t& count) {
  count = 0;
  const Box3i& region = brick.region();
  const Vec3i n = brick.extent();
  Box3d visible;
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
  return any ? intersect(visible, owned) : Box3d{};
}

namespace {

// model:NAME: partial images at scale, computed rather than rendered: each rank's rect is the
// screen footprint of the visible part of its brick (voxels above the data minimum, which the
// default opacity ramp shows) of a synthetic volume, and its work the count of those voxels.
void model_inputs(BenchInputs& in, const std::string& spec, unsigned seed, int w, int h, const comm::Communicator& world,
                  const Ranks& rk) {
  const int me = rk.me, P = rk.P;
  const bool idle = rk.idle;
  const std::string name = spec.substr(6);
  const std::string base = name.substr(0, name.find(':'));
  if (base != "box" && base != "sphere" && base != "combustion")
    throw Error(cat("--source '", spec, "': model: takes box, sphere or combustion (optionally :N voxels a side)"));
  std::unique_ptr<volume::VolumeSource> source = volume::open_volume("synthetic:" + name);
  const volume::Grid& grid = source->info().grid;
  partition::KdTree tree(grid, P);
  scene::Camera camera = scene::Camera::orbit(grid.world_bounds(), 30, 20, 1, {0, 1, 0}, w, h, 30, false);
  in.order = tree.visibility_order(camera);
  int64_t count = 0;
  double lo = std::numeric_limits<double>::infinity();
  volume::Volume brick;
  comm::collectively(world, [&] {  // a rank's failed read stops every rank before the collectives below
    if (idle) return;
    brick = source->read_region(render::required_region(tree.brick(me), grid, false));
    lo = smallest_value(brick);
  });
  lo = world.min(lo);
  if (!idle) {
    const Box3d visible = visible_part(brick, tree.brick(me), lo, count);
    if (!visible.empty())
      in.mine = random_image(w, h, camera.screen_rect({grid.world(visible.lo), grid.world(visible.hi)}),
                             seed * 1000003u + static_cast<unsigned>(me));
    else
      in.mine = image::Image(w, h, Rect{});
  }
  const double most = world.max(static_cast<double>(count));
  in.work = most > 0 ? static_cast<double>(count) / most : 0;
}

// render:VOLUME: real partial images; each rank renders its brick of the volume once, with the
// defaults of scrim render.
void rendered_inputs(BenchInputs& in, const std::string& spec, int w, int h, const comm::Communicator& world,
                     const Ranks& rk) {
  const int me = rk.me, P = rk.P;
  const bool idle = rk.idle;
  scene::Scene s;
  s.volume.path = spec.substr(7);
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
    return;
  }
  render::PartialImage rendered = render::RayCaster(loaded.volume, owned, tf, s.render).render(camera);
  in.mine = std::move(rendered.image);
  in.render_s = rendered.stats.seconds;
  in.row_active = std::move(rendered.row_active);
}

// dump:DIR: exactly the inputs an earlier --dump wrote (a reserved rank's image must be empty
// there: the compositor checks).
nlohmann::json dump_layout(const fs::path& dir) {
  return nlohmann::json::parse(read_text_file(dir / "layout.json", "dump layout"));
}

BenchInputs dumped_inputs(const std::string& spec, int me, int P, int w, int h, const comm::Communicator& world) {
  BenchInputs in;
  const fs::path dir = spec.substr(5);
  comm::collectively(world, [&] {  // a rank that cannot read its part stops every rank
    nlohmann::json layout = dump_layout(dir);
    if (layout["ranks"].get<int>() != P)
      throw Error(cat("dump '", dir.string(), "' holds ", layout["ranks"].get<int>(), " ranks' images; run with -np ",
                      layout["ranks"].get<int>()));
    const int dw = layout["width"].get<int>(), dh = layout["height"].get<int>();
    if (dw != w || dh != h)
      throw Error(cat("dump '", dir.string(), "' holds ", dw, "x", dh, " images; run with --size ", dw, "x", dh));
    image::Image full = image::read_npy(dir / cat("rank_", me, ".npy"));
    if (full.width() != w || full.height() != h)
      throw Error(cat("dump '", dir.string(), "': rank_", me, ".npy is ", full.width(), "x", full.height(),
                      ", its layout.json says ", w, "x", h, "; dump it again"));
    auto r = layout["rects"][static_cast<std::size_t>(me)];
    Rect rect{r[0].get<int>(), r[1].get<int>(), r[2].get<int>(), r[3].get<int>()};
    in.mine = image::Image(full.width(), full.height(), rect, image::Image::Uninitialised{});
    for (int y = rect.y0; y < rect.y1; ++y) std::copy_n(full.row(y) + 4 * rect.x0, 4 * rect.width(), in.mine.row(y));
    in.order = layout["order"].get<std::vector<int>>();
  });
  return in;
}

BenchInputs generated_inputs(const std::string& source, unsigned seed, int w, int h, const comm::Communicator& world,
                             const Ranks& rk, int reserved) {
  BenchInputs in;
  if (source == "dense")
    dense_inputs(in, seed, w, h, rk);
  else if (source == "brick")
    brick_inputs(in, seed, w, h, rk);
  else if (source.rfind("model:", 0) == 0)
    model_inputs(in, source, seed, w, h, world, rk);
  else if (source.rfind("render:", 0) == 0)
    rendered_inputs(in, source, w, h, world, rk);
  else
    throw Error(cat("--source '", source, "' must be dense, brick, model:box|sphere|combustion[:N], render:VOLUME or dump:DIR"));
  // The reserved rank is last in the visibility order, with nothing to show. Returned by move:
  // a copy of every rank's image would cost a full pass over it (and, simulated, a write into
  // the shared block of every rank).
  if (rk.idle) in.mine = image::Image(w, h, Rect{});
  if (reserved >= 0) in.order.push_back(reserved);
  return in;
}

}  // namespace

std::pair<int, int> dumped_size(const std::string& source) {
  nlohmann::json layout = dump_layout(fs::path(source.substr(5)));
  return {layout["width"].get<int>(), layout["height"].get<int>()};
}

BenchInputs make_inputs(const std::string& source, unsigned seed, int w, int h, const comm::Communicator& world,
                        int reserved) {
  const Ranks rk{world.rank(), world.size() - (reserved >= 0 ? 1 : 0), world.rank() == reserved};
  BenchInputs in = source.rfind("dump:", 0) == 0 ? dumped_inputs(source, rk.me, rk.P, w, h, world)
                                                 : generated_inputs(source, seed, w, h, world, rk, reserved);
  // What a renderer counts while it renders (a rendered source has them already): the active
  // pixels of each row, for regions balanced by work. Outside the timed frames.
  if (in.row_active.empty() && !in.mine.rect().empty() && !sim::timing_only()) {
    in.row_active.resize(static_cast<std::size_t>(in.mine.rect().height()));
    image::active_bounds(in.mine, in.mine.rect(), in.row_active.data());
  }
  return in;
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

void dump_inputs(const std::string& dir, const composite::Context& ctx, const image::Image& mine) {
  const comm::Communicator& world = *ctx.comm;
  image::write_npy(fs::path(dir) / cat("rank_", world.rank(), ".npy"), mine);
  if (world.rank() != ctx.display_rank) return;
  nlohmann::json rects = nlohmann::json::array();
  for (const Rect& r : ctx.rects) rects.push_back({r.x0, r.y0, r.x1, r.y1});
  const std::string text =
      nlohmann::json{{"ranks", world.size()}, {"width", ctx.width}, {"height", ctx.height}, {"order", ctx.order}, {"rects", rects}}
          .dump(2);
  AtomicFile file(fs::path(dir) / "layout.json");
  file.write(text.data(), text.size());
  file.commit();
}

}  // namespace scrim::app
