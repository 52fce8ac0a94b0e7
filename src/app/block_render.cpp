#include "scrim/app/block_render.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstring>
#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include "block_ghosts.hpp"
#include "exact_sampling.hpp"
#include "render_flags.hpp"
#include "thread_limit.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/strings.hpp"
#include "scrim/base/timer.hpp"
#include "scrim/comm/collective_error.hpp"
#include "scrim/composite/fragments.hpp"
#include "scrim/partition/box_order.hpp"
#include "scrim/render/ray_caster.hpp"
#include "scrim/scene/scene.hpp"

namespace scrim::app {

namespace {

constexpr int kDisplayRank = 0;

// What every rank says of its field, for the all-gather that checks they agree.
struct FieldRecord {
  Vec3i dims;
  Vec3d spacing, origin;
  int type;
  int blocks;
};

// The flags of a block render: `scrim render`'s, less what has no meaning here, and --fragments,
// into `f` and `fragments` (bound to `cli`, which must outlive its use of them). Returns whether
// --scheduler was given.
bool parse_block_flags(const EmbeddedOptions& options, CLI::App& cli, RenderFlags& f, std::string& fragments) {
  add_render_options(cli, f);
  cli.add_option("--fragments", fragments,
                 "Pieces not contiguous in the order: auto (one round of direct send over the pieces; the compositor "
                 "where they are contiguous), passes (a compose() of the compositor per pass) or direct-send (also "
                 "where they are contiguous)")
      ->check(CLI::IsMember({"auto", "passes", "direct-send"}));
  std::vector<std::string> reversed(options.args.rbegin(), options.args.rend());  // CLI11's order
  try {
    cli.parse(reversed);
  } catch (const CLI::ParseError& e) {
    throw Error(e.what());
  }
  auto given = [&](const std::string& name) {
    const CLI::Option* o = cli.get_option_no_throw(name);
    return o && o->count() > 0;
  };
  if (!f.volume.empty())
    throw Error(cat("blocks=: the blocks are the volume; leave out the volume '", f.volume, "'"));
  for (const char* refused : {"--scene", "--output", "--timings", "--trace", "--print-scene", "--dims", "--type",
                              "--spacing", "--dof", "--dof-reference", "--renderer", "--device", "--list-presets",
                              "--list-compositors"})
    if (given(refused))
      throw Error(cat("blocks=: ", refused,
                      " does not apply to a render of blocks in place (the blocks are the volume and the image is "
                      "returned; depth of field and the slice and GL renderers are not supported here yet): leave it out"));
  return given("--scheduler");
}

// Every rank's blocks, in rank order (one all-gather of the counts, one gather and broadcast of
// the boxes).
std::vector<GlobalBlock> gather_blocks(const comm::Communicator& world, const std::vector<LocalBlock>& mine) {
  std::string packed(mine.size() * sizeof(Box3i), '\0');
  for (std::size_t i = 0; i < mine.size(); ++i) std::memcpy(packed.data() + i * sizeof(Box3i), &mine[i].box, sizeof(Box3i));
  std::vector<std::string> all = world.gather(packed, 0);
  std::string joined;
  for (const std::string& s : all) joined += s;
  const std::vector<int> counts = world.allgather(static_cast<int>(mine.size()));
  joined = world.broadcast(joined, 0);
  std::vector<GlobalBlock> blocks;
  std::size_t at = 0;
  for (int r = 0; r < world.size(); ++r)
    for (int i = 0; i < counts[static_cast<std::size_t>(r)]; ++i, at += sizeof(Box3i)) {
      GlobalBlock b;
      std::memcpy(&b.box, joined.data() + at, sizeof(Box3i));
      b.rank = r;
      b.local = i;
      blocks.push_back(b);
    }
  return blocks;
}

// Throws Error unless the blocks lie inside the grid and tile it without overlap.
void check_tiling(const std::vector<GlobalBlock>& blocks, const volume::Grid& grid) {
  int64_t total = 0;
  for (const GlobalBlock& b : blocks) {
    if (b.box.empty() || !grid.index_box().contains(b.box))
      throw Error(cat("rank ", b.rank, "'s block ", b.local, " ", b.box, " is empty or reaches outside the grid ",
                      grid.index_box(), "; give each block's offset and the whole field's shape"));
    total += voxel_count(b.box);
  }
  for (std::size_t i = 0; i < blocks.size(); ++i)
    for (std::size_t j = i + 1; j < blocks.size(); ++j)
      if (!intersect(blocks[i].box, blocks[j].box).empty())
        throw Error(cat("rank ", blocks[i].rank, "'s block ", blocks[i].box, " and rank ", blocks[j].rank, "'s block ",
                        blocks[j].box, " overlap; the blocks of all ranks must tile the grid without overlap"));
  if (total != grid.voxel_count())
    throw Error(cat("the blocks of all ranks hold ", total, " voxels but the ", grid.dims.x, "×", grid.dims.y, "×",
                    grid.dims.z, " grid has ", grid.voxel_count(), "; the blocks must cover the whole grid"));
}

}  // namespace

image::Image render_blocks(const EmbeddedOptions& options, const BlockField& field, const comm::Communicator& world,
                           BlockRenderReport* report) {
  BlockRenderReport local_report;
  BlockRenderReport& rep = report ? *report : local_report;
  rep = {};
  RenderFlags f;
  CLI::App cli{"scrim.render", "scrim.render"};
  bool scheduler_given = false;
  std::string fragments = "auto";
  scene::Scene scene;
  composite::Options copts;
  std::unique_ptr<composite::Compositor> compositor;
  comm::collectively(world, [&] {
    scheduler_given = parse_block_flags(options, cli, f, fragments);
    apply_flags(f, scene);
    scene.volume.path = field.name;
    scene::validate(scene);
    check_threads(scene.render.threads, "--threads");
    CLI::App parser;
    const CompositeFlags compositing = compositing_flags(scene.compositing, parser);
    copts = compositing.options();
    compositor = composite::make_compositor(scene.compositing.compositor);
    // Every rank renders its own blocks, so none can be set aside for DSRB's scheduler.
    if (copts.dsrb.scheduler == composite::DsrbScheduler::dedicated) {
      if (scheduler_given)
        throw Error("--scheduler dedicated sets a rank aside, but every rank renders its own blocks here; use "
                    "--scheduler colocated (the default for blocks)");
      copts.dsrb.scheduler = composite::DsrbScheduler::colocated;
    }
  });
  // Every rank must have been given the same parameters (what compositing relies on).
  const std::string params = scene::to_json(scene).dump() + "\nfragments " + fragments;  // the same path everywhere
  comm::agree(world, params == world.broadcast(params, 0)
                         ? std::string()
                         : "this rank was given other options than rank 0; every rank must render with the same options");
  // The grid: the first rank with blocks gives it; every rank with blocks must agree.
  const std::vector<FieldRecord> fields = world.allgather(FieldRecord{field.grid.dims, field.grid.spacing,
                                                                      field.grid.origin, static_cast<int>(field.type),
                                                                      static_cast<int>(field.blocks.size())});
  const auto first = std::find_if(fields.begin(), fields.end(), [](const FieldRecord& r) { return r.blocks > 0; });
  volume::Grid grid;
  volume::ScalarType type = field.type;
  std::vector<GlobalBlock> blocks = gather_blocks(world, field.blocks);
  scene::Camera camera;
  comm::collectively(world, [&] {
    if (first == fields.end()) throw Error("blocks=: no rank gave a block; give every block of the field to some rank");
    grid = {first->dims, first->spacing, first->origin};
    type = static_cast<volume::ScalarType>(first->type);
    for (std::size_t r = 0; r < fields.size(); ++r)
      if (fields[r].blocks > 0 && (!(fields[r].dims == first->dims) || !(fields[r].spacing == first->spacing) ||
                                   !(fields[r].origin == first->origin) || fields[r].type != first->type))
        throw Error(cat("rank ", r, " describes another field than rank ", first - fields.begin(),
                        " (shape, spacing, origin or dtype differ); every rank must give the whole field's shape and "
                        "the same spacing, origin and dtype"));
    volume::validate(grid, field.name);
    check_renderable_grid(grid, field.name, "");
    check_tiling(blocks, grid);
    for (const LocalBlock& b : field.blocks)
      if (!b.data) throw Error(cat("blocks=: block ", b.box, " has no voxels"));
    camera = scene::make_camera(scene.camera, grid.world_bounds(), scene.width, scene.height);
    check_exact_sampling(camera, scene.camera, grid, scene.render.step);
    if (const int reserved = compositor->reserved_rank(world.size(), copts); reserved >= 0)
      throw Error(cat(compositor->name(), " sets rank ", reserved,
                      " aside as its scheduler, but every rank renders its own blocks here; use --scheduler colocated"));
  });

  // The ghost layers: the only voxels that cross ranks.
  Stopwatch ghost_clock;
  GhostTraffic traffic;
  std::vector<volume::Volume> volumes;
  comm::collectively(world, [&] {
    volumes = exchange_ghosts(world, grid, type, blocks, field.blocks, scene.render.shade, traffic);
  });
  rep.ghost_s = ghost_clock.seconds();
  rep.ghost_bytes_sent = traffic.bytes_sent;
  rep.ghost_bytes_received = traffic.bytes_received;
  rep.ghost_bytes_copied = traffic.bytes_copied;

  // The transfer function spans the whole field's range.
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  // The ghosted volumes cover every voxel: each is a corner of some block's sample box.
  for (const volume::Volume& v : volumes) {
    if (v.voxel_count() == 0) continue;
    const volume::ValueRange r = v.range();
    lo = std::min(lo, r.lo);
    hi = std::max(hi, r.hi);
  }
  lo = world.min(lo);
  hi = world.max(hi);
  for (volume::Volume& v : volumes) v.replace_non_finite(scene.volume.nan_value);

  // The order of the blocks' pieces, and this rank's pieces rendered front to back.
  std::vector<Box3d> boxes;
  std::vector<int> owner;
  for (const GlobalBlock& b : blocks) {
    boxes.push_back(sample_box(b.box, grid));
    owner.push_back(b.rank);
  }
  std::vector<int> order_owners;
  std::vector<image::Image> mine;
  Stopwatch render_clock;
  comm::collectively(world, [&] {
    const partition::BoxOrder order(grid, boxes, owner);
    const scene::TransferFunctionSpec& spec = scene.transfer_function;
    const scene::TransferFunction tf = scene::make_transfer_function(spec, std::isfinite(lo) ? lo : 0, std::isfinite(hi) ? hi : 0);
    check_classification_range(tf.lo(), tf.hi(), spec.range ? "--range" : "the transfer function spans the field's values, from");
    // One classification table for all pieces; pieces of one block share its SIMD voxel layout.
    std::vector<std::unique_ptr<render::RayCaster>> casters;
    std::vector<const render::RayCaster*> caster_of_block(field.blocks.size(), nullptr);
    for (int p : order.visibility_order(camera)) {
      const partition::BoxPiece& piece = order.pieces()[static_cast<std::size_t>(p)];
      const GlobalBlock& b = blocks[static_cast<std::size_t>(piece.box)];
      order_owners.push_back(b.rank);
      if (b.rank != world.rank()) continue;
      const volume::Volume& data = volumes[static_cast<std::size_t>(b.local)];
      const render::RayCaster*& same_block = caster_of_block[static_cast<std::size_t>(b.local)];
      if (same_block)
        casters.push_back(std::make_unique<render::RayCaster>(data, piece.part, *same_block));
      else if (!casters.empty())
        casters.push_back(std::make_unique<render::RayCaster>(data, piece.part, *casters.front()));
      else
        casters.push_back(std::make_unique<render::RayCaster>(data, piece.part, tf, scene.render));
      if (!same_block) same_block = casters.back().get();
      mine.push_back(casters.back()->render(camera).image);
      ++rep.pieces;
    }
  });
  rep.render_s = render_clock.seconds();

  Stopwatch composite_clock;
  composite::FragmentFrame frame{camera.width(), camera.height(), image::Rgba{0, 0, 0, 0}, kDisplayRank, copts,
                                 scene.render.threads};
  frame.path = fragments == "passes"        ? composite::FragmentPath::passes
               : fragments == "direct-send" ? composite::FragmentPath::direct_send
                                            : composite::FragmentPath::automatic;
  image::Image image;
  composite::FragmentOutcome outcome;
  try {
    image = composite::compose_fragments(*compositor, world, order_owners, std::move(mine), frame, rep.composite,
                                         &outcome);
    rep.passes = outcome.passes;
    rep.direct_send = outcome.direct_send;
  } catch (const std::exception& e) {  // others may wait for messages that never come: stop the job
    if (world.size() == 1) throw;
    comm::abort_job(world, cat("compositing with ", compositor->name(), " failed: ", e.what()));
  }
  rep.composite_s = composite_clock.seconds();
  return image;
}

}  // namespace scrim::app
