// scrim blocks-bench: compositing several partial images per rank (blocks in place, issue 37) at
// scale, against one k-d brick per rank. The images are composite-bench's model: footprints (the
// screen rect of the visible part of each block of a synthetic volume, random or, simulated,
// shared garbage pixels), for a lattice of blocks dealt to the ranks in groups (each rank a box
// of neighbouring blocks: contiguous in the order) or dealt out (shuffled, then dealt like cards:
// not contiguous), or for one k-d brick per rank (--blocks kd). Each frame is one
// composite::compose_fragments call, pass by pass or in one round of direct send (--paths), timed
// from a barrier to the last rank's return, as composite-bench times a frame.
//
//   smpirun -np 1024 ... scrim blocks-bench --source model:combustion:128 --blocks 16x16x32
//       --deal grouped --paths passes,direct-send --frames 2 --timing-only --params FILE
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <numeric>
#include <random>
#include <tuple>

#include "bench_inputs.hpp"
#include "cli_values.hpp"
#include "commands.hpp"
#include "composite_flags.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/files.hpp"
#include "scrim/base/simulation.hpp"
#include "scrim/base/strings.hpp"
#include "scrim/comm/collective_error.hpp"
#include "scrim/composite/fragments.hpp"
#include "scrim/partition/box_order.hpp"
#include "scrim/partition/kd_tree.hpp"
#include "scrim/render/ray_caster.hpp"
#include "scrim/scene/camera.hpp"
#include "scrim/volume/volume_source.hpp"

namespace scrim::app {

namespace {

constexpr int kDisplayRank = 0;

struct BlocksBenchFlags {
  std::string size = "1024x1024", source = "model:combustion:128", blocks = "kd", deal = "grouped";
  std::string compositor = "radix-k", paths = "auto", json;
  CompositeFlags compositing;
  int frames = 3, warmup = 1;
  unsigned seed = 1;
  bool timing_only = false;
  double gamma = -1;
};

// The blocks of a lattice of `n` blocks over the cells of `grid` (voxel coordinates), x fastest.
std::vector<Box3d> lattice_blocks(const volume::Grid& grid, const Vec3i& n) {
  auto cut = [&](int a, int i) { return std::floor(static_cast<double>(grid.dims[a] - 1) * i / n[a]); };
  std::vector<Box3d> blocks;
  for (int z = 0; z < n.z; ++z)
    for (int y = 0; y < n.y; ++y)
      for (int x = 0; x < n.x; ++x)
        blocks.push_back({{cut(0, x), cut(1, y), cut(2, z)}, {cut(0, x + 1), cut(1, y + 1), cut(2, z + 1)}});
  return blocks;
}

// Grouped: the lattice cut into P boxes of equal blocks, halving the longest side of the lattice
// of groups that can be halved until there are P; throws Error where that does not reach P.
std::vector<int> grouped_owners(const Vec3i& n, int P) {
  Vec3i groups = n, size{1, 1, 1};
  while (int64_t{groups.x} * groups.y * groups.z > P) {
    int axis = -1;
    for (int a = 0; a < 3; ++a)
      if (groups[a] % 2 == 0 && (axis < 0 || groups[a] > groups[axis])) axis = a;
    if (axis < 0) break;
    groups[axis] /= 2;
    size[axis] *= 2;
  }
  if (int64_t{groups.x} * groups.y * groups.z != P)
    throw Error(cat("--blocks ", n.x, "x", n.y, "x", n.z, " cannot be dealt in groups to ", P,
                    " ranks; give a lattice of P times a power of two blocks (e.g. 16x16x32 for 1,024 ranks)"));
  std::vector<int> owners;
  for (int z = 0; z < n.z; ++z)
    for (int y = 0; y < n.y; ++y)
      for (int x = 0; x < n.x; ++x)
        owners.push_back(x / size.x + groups.x * (y / size.y + groups.y * (z / size.z)));
  return owners;
}

// A piece of the global order: its block's owner and its box.
struct OrderedPiece {
  int owner;
  Box3d part;
};

// The pieces front to back, made on rank 0 and broadcast (a BoxOrder over thousands of blocks
// takes a tenth of a second: once, not on every simulated rank).
std::vector<OrderedPiece> global_order(const BlocksBenchFlags& f, const volume::Grid& grid, const scene::Camera& camera,
                                       const comm::Communicator& world) {
  const int P = world.size();
  std::string packed;
  comm::collectively(world, [&] {
    if (world.rank() != kDisplayRank) return;
    std::vector<OrderedPiece> pieces;
    if (f.blocks == "kd") {
      const partition::KdTree tree(grid, P);
      for (int r : tree.visibility_order(camera)) pieces.push_back({r, tree.brick(r)});
    } else {
      const std::vector<std::string> n = split(f.blocks, "xX×");
      if (n.size() != 3) throw Error(cat("--blocks '", f.blocks, "' must be kd or a lattice LxMxN, e.g. 16x16x32"));
      const Vec3i lattice{static_cast<int>(parse_integer(n[0], "--blocks")),
                          static_cast<int>(parse_integer(n[1], "--blocks")),
                          static_cast<int>(parse_integer(n[2], "--blocks"))};
      if (lattice.x < 1 || lattice.y < 1 || lattice.z < 1 || lattice.x >= grid.dims.x || lattice.y >= grid.dims.y ||
          lattice.z >= grid.dims.z)
        throw Error(cat("--blocks ", f.blocks, ": give at least one and fewer blocks a side than the volume has voxels"));
      const std::vector<Box3d> boxes = lattice_blocks(grid, lattice);
      std::vector<int> owners;
      if (f.deal == "grouped") {
        owners = grouped_owners(lattice, P);
      } else {  // shuffled, then dealt like cards: a rank's blocks lie anywhere
        std::vector<std::size_t> deck(boxes.size());
        std::iota(deck.begin(), deck.end(), std::size_t{0});
        std::shuffle(deck.begin(), deck.end(), std::mt19937(f.seed));
        owners.assign(boxes.size(), 0);
        for (std::size_t i = 0; i < deck.size(); ++i) owners[deck[i]] = static_cast<int>(i % static_cast<std::size_t>(P));
      }
      const partition::BoxOrder order(grid, boxes, owners);
      for (int p : order.visibility_order(camera)) {
        const partition::BoxPiece& piece = order.pieces()[static_cast<std::size_t>(p)];
        pieces.push_back({owners[static_cast<std::size_t>(piece.box)], piece.part});
      }
    }
    packed.assign(pieces.size() * sizeof(OrderedPiece), '\0');
    std::memcpy(packed.data(), pieces.data(), packed.size());
  });
  packed = world.broadcast(packed, kDisplayRank);
  std::vector<OrderedPiece> pieces(packed.size() / sizeof(OrderedPiece));
  std::memcpy(pieces.data(), packed.data(), packed.size());
  return pieces;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

void run_blocks_bench(const BlocksBenchFlags& f) {
  const comm::Communicator world = comm::Communicator::world();
  const int me = world.rank(), P = world.size();
  int w = 0, h = 0;
  composite::Options options;
  std::vector<composite::FragmentPath> paths;
  std::vector<std::string> path_names;
  std::unique_ptr<volume::VolumeSource> source;
  comm::collectively(world, [&] {
    std::tie(w, h) = parse_size(f.size, "--size");
    if (f.frames < 1 || f.warmup < 0) throw Error("--frames must be at least 1 and --warmup 0 or more");
    if (f.deal != "grouped" && f.deal != "dealt")
      throw Error(cat("--deal '", f.deal, "' must be grouped (boxes of neighbouring blocks) or dealt (shuffled, dealt like cards)"));
    if (f.source.rfind("model:", 0) != 0)
      throw Error(cat("--source '", f.source, "': blocks-bench takes model:box|sphere|combustion[:N]"));
    options = f.compositing.options();
    // Every rank holds images: none can be set aside for DSRB's scheduler.
    options.dsrb.scheduler = composite::DsrbScheduler::colocated;
    composite::make_compositor(f.compositor);  // throws for unknown names
    for (const std::string& p : split(f.paths, ",")) {
      if (p == "auto") paths.push_back(composite::FragmentPath::automatic);
      else if (p == "passes") paths.push_back(composite::FragmentPath::passes);
      else if (p == "direct-send") paths.push_back(composite::FragmentPath::direct_send);
      else throw Error(cat("--paths: '", p, "' is not auto, passes or direct-send"));
      path_names.push_back(p);
    }
    check_outputs({{"--json", f.json}}, {f.compositing.params});
    if (f.timing_only) sim::enable_timing_only(f.gamma >= 0 ? f.gamma : options.machine.gamma);
    source = volume::open_volume("synthetic:" + f.source.substr(6));
  });
  const volume::Grid& grid = source->info().grid;
  const scene::Camera camera = scene::Camera::orbit(grid.world_bounds(), 30, 20, 1, {0, 1, 0}, w, h, 30, false);
  const std::vector<OrderedPiece> order = global_order(f, grid, camera, world);

  // This rank's pieces, read once: the field's minimum first (what the model shows lies above it).
  std::vector<int> owners;
  std::vector<Box3d> my_parts;
  std::vector<volume::Volume> my_data;
  double lo = std::numeric_limits<double>::infinity();
  comm::collectively(world, [&] {
    for (const OrderedPiece& p : order) {
      owners.push_back(p.owner);
      if (p.owner != me) continue;
      my_parts.push_back(p.part);
      my_data.push_back(source->read_region(render::required_region(p.part, grid, false)));
      lo = std::min(lo, smallest_value(my_data.back()));
    }
  });
  lo = world.min(lo);
  std::vector<image::Image> mine;
  for (std::size_t i = 0; i < my_parts.size(); ++i) {
    int64_t count = 0;
    const Box3d visible = visible_part(my_data[i], my_parts[i], lo, count);
    const Rect rect = visible.empty() ? Rect{} : camera.screen_rect({grid.world(visible.lo), grid.world(visible.hi)});
    mine.push_back(random_image(w, h, rect, f.seed * 1000003u + static_cast<unsigned>(me * 64 + static_cast<int>(i))));
  }
  my_data.clear();
  const int fragments = static_cast<int>(order.size());
  int runs = 0;
  for (std::size_t i = 0; i < owners.size(); ++i) runs += i == 0 || owners[i - 1] != owners[i];

  std::unique_ptr<composite::Compositor> compositor = composite::make_compositor(f.compositor);
  nlohmann::json results = nlohmann::json::array();
  const std::string arrangement = f.blocks == "kd" ? "kd" : cat(f.blocks, " ", f.deal);
  if (me == kDisplayRank)
    std::printf("%d ranks, %dx%d, %s, blocks %s, %d pieces in %d runs, compositor %s, %d frames (+%d warm-up)\n"
                "%-12s %10s %10s %8s %8s %12s %12s %12s %8s\n",
                P, w, h, f.source.c_str(), arrangement.c_str(), fragments, runs, f.compositor.c_str(), f.frames, f.warmup, "path", "median ms", "min ms", "passes",
                "direct", "sent max MB", "sent all MB", "messages", "owners");
  for (std::size_t k = 0; k < paths.size(); ++k) {
    composite::FragmentFrame frame{w, h, image::Rgba{0, 0, 0, 0}, kDisplayRank, options, 0};
    frame.path = paths[k];
    std::vector<double> times;
    composite::Stats last;
    composite::FragmentOutcome outcome;
    for (int i = 0; i < f.warmup + f.frames; ++i) {
      std::vector<image::Image> images = mine;
      composite::Stats stats;
      world.barrier();
      const double t0 = world.wtime();
      try {
        (void)composite::compose_fragments(*compositor, world, owners, std::move(images), frame, stats, &outcome);
      } catch (const std::exception& e) {
        comm::abort_job(world, cat("compositing the blocks failed: ", e.what()));
      }
      const double t = world.max(world.wtime() - t0);
      if (i >= f.warmup) times.push_back(t);
      last = stats;
    }
    const double sent_max = world.max(static_cast<double>(last.bytes_sent));
    const double sent_all = static_cast<double>(world.sum(last.bytes_sent));
    const double messages = static_cast<double>(world.sum(last.messages_sent));
    if (me != kDisplayRank) continue;
    const auto owners_figure = last.figures.find("strip_owners");  // direct send's strips
    const int strip_owners = owners_figure == last.figures.end() ? 0 : static_cast<int>(owners_figure->second);
    std::printf("%-12s %10.3f %10.3f %8d %8s %12.2f %12.2f %12.0f %8d\n", path_names[k].c_str(), 1e3 * median(times),
                1e3 * *std::min_element(times.begin(), times.end()), outcome.passes, outcome.direct_send ? "yes" : "no",
                sent_max / 1e6, sent_all / 1e6, messages, strip_owners);
    std::fflush(stdout);
    results.push_back({{"path", path_names[k]}, {"compositor", f.compositor}, {"blocks", f.blocks},
                       {"deal", f.blocks == "kd" ? "kd" : f.deal}, {"ranks", P}, {"width", w}, {"height", h},
                       {"source", f.source}, {"pieces", fragments}, {"runs", runs}, {"passes", outcome.passes},
                       {"direct_send", outcome.direct_send}, {"frames", f.frames}, {"median_s", median(times)},
                       {"times_s", times}, {"bytes_sent_max", sent_max}, {"bytes_sent_total", sent_all},
                       {"messages_sent_total", messages}, {"strip_owners", strip_owners}, {"timing_only", f.timing_only}});
  }
  comm::collectively(world, [&] {
    if (me != kDisplayRank || f.json.empty()) return;
    const std::string text = results.dump(2) + "\n";
    AtomicFile file(f.json);
    file.write(text.data(), text.size());
    file.commit();
  });
}

}  // namespace

Action add_blocks_bench_command(CLI::App& app) {
  auto f = std::make_shared<BlocksBenchFlags>();
  CLI::App* cmd = app.add_subcommand("blocks-bench",
                                     "Time compositing several blocks per rank against one k-d brick per rank (under mpirun)");
  cmd->add_option("--size", f->size, "Image size WxH")->capture_default_str();
  cmd->add_option("--source", f->source, "The footprints' volume: model:box|sphere|combustion[:N]")->capture_default_str();
  cmd->add_option("--blocks", f->blocks, "kd (one k-d brick per rank) or a lattice LxMxN of blocks")->capture_default_str();
  cmd->add_option("--deal", f->deal, "A lattice's blocks to ranks: grouped (boxes of neighbours) or dealt (shuffled by --seed, dealt like cards)")
      ->capture_default_str();
  cmd->add_option("--compositor", f->compositor, "The compositor of the passes")->capture_default_str();
  cmd->add_option("--paths", f->paths, "Comma-separated: auto, passes, direct-send (each timed in turn)")
      ->capture_default_str();
  cmd->add_option("--frames", f->frames, "Timed frames per path")->capture_default_str();
  cmd->add_option("--warmup", f->warmup, "Untimed frames before them")->capture_default_str();
  cmd->add_option("--seed", f->seed, "Seed of the pixel values")->capture_default_str();
  cmd->add_option("--json", f->json, "Write the results as JSON");
  f->compositing.add_to(*cmd);
  cmd->add_flag("--timing-only", f->timing_only,
                "Simulation (the smpi build under smpirun): real message sizes, shared garbage pixels, blending charged "
                "as --gamma per pixel of simulated time");
  cmd->add_option("--gamma", f->gamma, "Blend seconds per pixel for --timing-only (default: --params', else built in)");
  return [f] { run_blocks_bench(*f); };
}

}  // namespace scrim::app
