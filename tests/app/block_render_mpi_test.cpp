// Blocks rendered in place (app::render_blocks): on random tilings of a field (uneven blocks,
// 1–6 per rank, one rank with none, often no plane separating them) and random cameras,
// perspective and orthographic, the image on rank 0 equals the single-process render of the
// whole field (render_embedded on one process, through RenderSession) to 1e-5 without early ray
// termination, for every ordered compositor; the only bytes that cross ranks are the ghost
// layers, and they are exactly the ghost voxels counted one by one from the tiling. Pieces that
// are not contiguous in the order give that image pass by pass and in one round of direct send.
#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "scrim/app/block_render.hpp"
#include "scrim/app/embedded_render.hpp"
#include "scrim/app/scattered_volume.hpp"
#include "scrim/base/error.hpp"
#include "scrim/composite/compositor.hpp"
#include "tilings.hpp"

namespace scrim {
namespace {

const Vec3i kDims{19, 15, 17};

float field_value(int64_t x, int64_t y, int64_t z) {
  return static_cast<float>(std::sin(0.45 * x) * std::cos(0.37 * y) + 0.04 * z * z - 0.02 * x * y);
}

// The whole field, x fastest.
std::vector<float> whole_field() {
  std::vector<float> v;
  for (int64_t z = 0; z < kDims.z; ++z)
    for (int64_t y = 0; y < kDims.y; ++y)
      for (int64_t x = 0; x < kDims.x; ++x) v.push_back(field_value(x, y, z));
  return v;
}

std::vector<float> block_voxels(const Box3i& b) {
  std::vector<float> v;
  for (int64_t z = b.lo.z; z < b.hi.z; ++z)
    for (int64_t y = b.lo.y; y < b.hi.y; ++y)
      for (int64_t x = b.lo.x; x < b.hi.x; ++x) v.push_back(field_value(x, y, z));
  return v;
}

struct Tiling {
  std::vector<Box3i> blocks;
  std::vector<int> rank;
};

// A random tiling with 1–6 blocks on every rank but one (chosen at random) when P > 1; the same
// on every rank for one seed.
Tiling make_tiling(int P, unsigned seed) {
  std::mt19937 rng(seed);
  const int empty = P > 1 ? std::uniform_int_distribution<int>(0, P - 1)(rng) : -1;
  const int holders = P > 1 ? P - 1 : 1;
  for (;;) {
    const int cells = std::clamp(static_cast<int>(std::ceil(std::cbrt(3.0 * holders))), 2, 4);
    Tiling t;
    t.blocks = testing::random_tiling(kDims, cells, rng);
    const int n = static_cast<int>(t.blocks.size());
    if (n < holders || n > 6 * holders) continue;
    std::vector<int> ranks;
    for (int r = 0; r < P; ++r)
      if (r != empty) ranks.push_back(r);
    std::vector<int> count(static_cast<std::size_t>(P), 0);
    for (int i = 0; i < n; ++i) {
      int r;
      if (i < holders) {
        r = ranks[static_cast<std::size_t>(i)];
      } else {
        do r = ranks[std::uniform_int_distribution<std::size_t>(0, ranks.size() - 1)(rng)];
        while (count[static_cast<std::size_t>(r)] == 6);
      }
      ++count[static_cast<std::size_t>(r)];
      t.rank.push_back(r);
    }
    std::vector<std::size_t> shuffled(t.blocks.size());
    for (std::size_t i = 0; i < shuffled.size(); ++i) shuffled[i] = i;
    std::shuffle(shuffled.begin(), shuffled.end(), rng);
    Tiling out;
    for (std::size_t i : shuffled) {
      out.blocks.push_back(t.blocks[i]);
      out.rank.push_back(t.rank[i]);
    }
    return out;
  }
}

// The ghost voxels rank `me` must receive, counted voxel by voxel: for each of its blocks, the
// voxels up to one layer beyond its high faces (samples interpolate between a voxel and the
// next; the grid's last layer is no sample's start), and with shading one more on every side,
// that another rank's block holds. A block on the grid's last layer owns no sample and needs none.
int64_t expected_ghost_voxels(const Tiling& t, int me, bool shade) {
  std::vector<int> owner(static_cast<std::size_t>(kDims.x * kDims.y * kDims.z), -1);
  auto index = [&](int64_t x, int64_t y, int64_t z) { return static_cast<std::size_t>((z * kDims.y + y) * kDims.x + x); };
  for (std::size_t b = 0; b < t.blocks.size(); ++b)
    for (int64_t z = t.blocks[b].lo.z; z < t.blocks[b].hi.z; ++z)
      for (int64_t y = t.blocks[b].lo.y; y < t.blocks[b].hi.y; ++y)
        for (int64_t x = t.blocks[b].lo.x; x < t.blocks[b].hi.x; ++x) owner[index(x, y, z)] = t.rank[b];
  int64_t count = 0;
  for (std::size_t b = 0; b < t.blocks.size(); ++b) {
    const Box3i& k = t.blocks[b];
    if (t.rank[b] != me || k.lo.x >= kDims.x - 1 || k.lo.y >= kDims.y - 1 || k.lo.z >= kDims.z - 1) continue;
    int64_t lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::max<int64_t>(0, k.lo[a] - (shade ? 1 : 0));
      const int64_t last_sample_end = std::min(k.hi[a], kDims[a] - 1);
      hi[a] = std::min<int64_t>(kDims[a], last_sample_end + (shade ? 2 : 1));
    }
    for (int64_t z = lo[2]; z < hi[2]; ++z)
      for (int64_t y = lo[1]; y < hi[1]; ++y)
        for (int64_t x = lo[0]; x < hi[0]; ++x)
          if (owner[index(x, y, z)] != me) ++count;
  }
  return count;
}

// z slabs of uneven thickness, one per rank but one, each cut into two blocks along x at an
// uneven place: a plane separates every two ranks, so each rank's blocks are contiguous in every
// order (one pass).
Tiling slab_tiling(int P) {
  Tiling t;
  const int holders = P > 1 ? P - 1 : 1;
  int64_t z0 = 0;
  for (int r = 0; r < holders; ++r) {
    const int64_t z1 = r + 1 == holders ? kDims.z : z0 + 1 + (kDims.z - z0 - 1) * (r % 2 ? 1 : 2) / (2 * (holders - r));
    const int64_t xc = 3 + (5 * r) % (kDims.x - 6);
    t.blocks.push_back({{0, 0, z0}, {xc, kDims.y, z1}});
    t.blocks.push_back({{xc, 0, z0}, {kDims.x, kDims.y, z1}});
    t.rank.insert(t.rank.end(), {r, r});
    z0 = z1;
  }
  return t;
}

// Rank `me`'s blocks of `t` as a field; `voxels` gets their values (it must outlive the field).
app::BlockField field_of(const Tiling& t, int me, const volume::Grid& grid, std::vector<std::vector<float>>& voxels) {
  app::BlockField field{grid, volume::ScalarType::Float32, {}, "blocks"};
  for (std::size_t b = 0; b < t.blocks.size(); ++b)
    if (t.rank[b] == me) voxels.push_back(block_voxels(t.blocks[b]));
  for (std::size_t b = 0, i = 0; b < t.blocks.size(); ++b)
    if (t.rank[b] == me) field.blocks.push_back({t.blocks[b], voxels[i++].data()});
  return field;
}

std::vector<std::string> camera_args(int i) {
  switch (i % 3) {
    case 0: return {"--azimuth", "37", "--elevation", "-24"};
    case 1: return {"--azimuth", "-128", "--elevation", "61", "--ortho"};
    default: return {"--eye", "9.3,6.1,7.7", "--at", "0,14,3", "--fov", "100"};  // from inside the field
  }
}

TEST(BlockRender, EqualsTheSingleProcessRenderWithEveryCompositor) {
  comm::Communicator world = comm::Communicator::world();
  const int P = world.size(), me = world.rank();
  const volume::Grid grid{kDims, {1, 1, 1}, {0, 0, 0}};
  const std::vector<float> whole = whole_field();
  int several_passes = 0, split_blocks = 0;
  for (int trial = 0; trial < 5; ++trial) {
    const bool slabs = trial == 3, wheel = trial == 4;
    Tiling t;
    if (slabs) {
      t = slab_tiling(P);
    } else if (wheel) {  // no plane separates a pinwheel's blocks: some block is rendered in pieces
      t.blocks = testing::pinwheel(kDims);
      for (int b = 0; b < 5; ++b) t.rank.push_back(b % P);
    } else {
      t = make_tiling(P, 100u * static_cast<unsigned>(P) + static_cast<unsigned>(trial));
    }
    const bool shade = trial == 2;
    std::vector<std::vector<float>> voxels;
    app::BlockField field = field_of(t, me, grid, voxels);
    if (field.blocks.empty()) field.grid = {};  // a rank with none need not know the grid
    std::vector<std::string> base = {"--size", "36x28", "--ert-threshold", "1"};
    const std::vector<std::string> cam = camera_args(trial);
    base.insert(base.end(), cam.begin(), cam.end());
    if (shade) base.push_back("--shade");
    image::Image reference;
    if (me == 0) {
      auto source = std::make_unique<app::ScatteredVolume>(grid, volume::ScalarType::Float32, grid.index_box(),
                                                           whole.data(), "blocks");
      reference = app::render_embedded({base}, std::move(source), comm::Communicator::local()).expanded();
    }
    for (const composite::CompositorInfo& info : composite::registry()) {
      if (!info.ordered) continue;
      std::vector<std::string> args = base;
      args.insert(args.end(), {"--compositor", info.name});
      app::BlockRenderReport report;
      const image::Image out = app::render_blocks({args}, field, world, &report);
      EXPECT_EQ(report.ghost_bytes_received, 4 * expected_ghost_voxels(t, me, shade)) << info.name << " trial " << trial;
      EXPECT_EQ(world.sum(report.ghost_bytes_sent), world.sum(report.ghost_bytes_received));
      if (report.passes > 1) ++several_passes;
      if (slabs) {
        EXPECT_EQ(report.passes, 1) << info.name << ": every rank's blocks are contiguous";
      }
      split_blocks += report.pieces > static_cast<int>(field.blocks.size());
      if (wheel) {
        EXPECT_GT(world.sum(int64_t{report.pieces}), int64_t{5}) << info.name << ": the pinwheel was not split";
      }
      if (me != 0) continue;
      ASSERT_EQ(out.width(), reference.width());
      const image::Image full = out.expanded();
      float error = 0;
      for (std::size_t i = 0; i < full.floats().size(); ++i)
        error = std::max(error, std::fabs(full.floats()[i] - reference.floats()[i]));
      EXPECT_LE(error, 1e-5f) << info.name << " trial " << trial << ", " << P << " ranks, " << report.passes
                              << " passes";
    }
  }
  if (me == 0) std::printf("blocks: %d renders with several passes, %d with split blocks\n", several_passes, split_blocks);
}

// Pieces that are not contiguous in the order, composited pass by pass and in one round of direct
// send over the pieces (--fragments): both equal the single-process render, and each other.
TEST(BlockRender, PassesAndDirectSendEqualTheSingleProcessRender) {
  comm::Communicator world = comm::Communicator::world();
  const int P = world.size(), me = world.rank();
  const volume::Grid grid{kDims, {1, 1, 1}, {0, 0, 0}};
  const std::vector<float> whole = whole_field();
  int several_passes = 0;
  for (int trial = 0; trial < 3; ++trial) {
    const Tiling t = make_tiling(P, 7000u + 10u * static_cast<unsigned>(P) + static_cast<unsigned>(trial));
    std::vector<std::vector<float>> voxels;
    app::BlockField field = field_of(t, me, grid, voxels);
    std::vector<std::string> base = {"--size", "36x28", "--ert-threshold", "1"};
    const std::vector<std::string> cam = camera_args(trial);
    base.insert(base.end(), cam.begin(), cam.end());
    image::Image reference;
    if (me == 0) {
      auto source = std::make_unique<app::ScatteredVolume>(grid, volume::ScalarType::Float32, grid.index_box(),
                                                           whole.data(), "blocks");
      reference = app::render_embedded({base}, std::move(source), comm::Communicator::local()).expanded();
    }
    image::Image passes_image;
    for (const std::string path : {"passes", "direct-send"}) {
      std::vector<std::string> args = base;
      args.insert(args.end(), {"--compositor", "binary-swap", "--fragments", path});
      app::BlockRenderReport report;
      const image::Image out = app::render_blocks({args}, field, world, &report);
      EXPECT_EQ(report.direct_send, path == "direct-send") << path;
      if (path == "passes" && report.passes > 1) ++several_passes;
      if (me != 0) continue;
      const image::Image full = out.expanded();
      float error = 0, between = 0;
      for (std::size_t i = 0; i < full.floats().size(); ++i) {
        error = std::max(error, std::fabs(full.floats()[i] - reference.floats()[i]));
        if (path != "passes") between = std::max(between, std::fabs(full.floats()[i] - passes_image.floats()[i]));
      }
      EXPECT_LE(error, 1e-5f) << path << " trial " << trial << ", " << P << " ranks, " << report.passes << " passes";
      EXPECT_LE(between, 1e-5f) << path << " against the passes, trial " << trial;
      if (path == "passes") passes_image = full;
    }
  }
  if (P > 2) {
    EXPECT_GT(world.max(static_cast<double>(several_passes)), 0) << "no tiling had pieces that are not contiguous";
  }
}

TEST(BlockRender, RefusesBlocksThatDoNotTileTheGrid) {
  comm::Communicator world = comm::Communicator::world();
  const volume::Grid grid{{8, 8, 8}, {1, 1, 1}, {0, 0, 0}};
  std::vector<float> voxels(8 * 8 * 8, 1.0f);
  // Every rank gives the same block: overlap (or, alone, half the grid missing).
  app::BlockField field{grid, volume::ScalarType::Float32, {{{{0, 0, 0}, {8, 8, 4}}, voxels.data()}}, "blocks"};
  try {
    app::render_blocks({{"--size", "8x8"}}, field, world);
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::AnyOf(::testing::HasSubstr("overlap"), ::testing::HasSubstr("cover the whole grid")));
  }
}

}  // namespace
}  // namespace scrim
