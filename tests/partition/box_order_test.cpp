// BoxOrder orders any non-overlapping blocks for any camera: on random tilings (most of them not
// k-d tilings) and on a pinwheel (which no plane separates), its pieces tile the blocks, and the
// pieces every sample ray passes through appear in the order the ray enters them (brute force:
// the entry distances of each ray against every piece), perspective and orthographic, from
// outside and from inside the volume.
#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "scrim/base/error.hpp"
#include "scrim/partition/box_order.hpp"
#include "ray_entry.hpp"
#include "tilings.hpp"

namespace scrim {
namespace {

using testing::ray_entry;

std::vector<Box3d> as_boxes(const std::vector<Box3i>& v) {
  std::vector<Box3d> out;
  for (const Box3i& b : v) out.push_back({Vec3d(b.lo), Vec3d(b.hi)});
  return out;
}

// Pieces tile the boxes: each inside its box, none overlapping, volumes adding up.
void expect_pieces_tile(const partition::BoxOrder& order, const std::vector<Box3d>& boxes) {
  std::vector<double> covered(boxes.size(), 0);
  const auto& pieces = order.pieces();
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    const Box3d& p = pieces[i].part;
    ASSERT_TRUE(boxes[static_cast<std::size_t>(pieces[i].box)].contains(p));
    const Vec3d s = p.size();
    covered[static_cast<std::size_t>(pieces[i].box)] += s.x * s.y * s.z;
    for (std::size_t j = 0; j < i; ++j) ASSERT_TRUE(intersect(p, pieces[j].part).empty()) << "pieces overlap";
  }
  for (std::size_t b = 0; b < boxes.size(); ++b) {
    const Vec3d s = boxes[b].size();
    EXPECT_DOUBLE_EQ(covered[b], s.x * s.y * s.z) << "box " << b;
  }
}

// Whether `order` lists the pieces `ray` meets in the order it enters them.
bool ray_agrees(const scene::Ray& ray, const partition::BoxOrder& order, const std::vector<int>& sequence,
                const volume::Grid& g) {
  std::vector<int> position(order.pieces().size());
  for (std::size_t i = 0; i < sequence.size(); ++i) position[static_cast<std::size_t>(sequence[i])] = static_cast<int>(i);
  std::vector<std::pair<double, int>> hits;
  for (std::size_t p = 0; p < order.pieces().size(); ++p) {
    const Box3d& b = order.pieces()[p].part;
    const double t = ray_entry(ray, {g.world(b.lo), g.world(b.hi)});
    if (std::isfinite(t)) hits.push_back({t, position[p]});
  }
  std::sort(hits.begin(), hits.end());
  for (std::size_t i = 1; i < hits.size(); ++i)
    if (hits[i - 1].second > hits[i].second) return false;
  return true;
}

void expect_right_for_every_ray(const volume::Grid& grid, const std::vector<Box3d>& boxes, const std::vector<int>& group,
                                std::mt19937& rng, int cameras) {
  const partition::BoxOrder order(grid, boxes, group);
  expect_pieces_tile(order, boxes);
  const Box3d bounds = grid.world_bounds();
  std::uniform_real_distribution<double> az(-180, 180), el(-80, 80), zoom(0.5, 6), u(0, 1);
  for (int i = 0; i < cameras; ++i) {
    scene::Camera cam;
    if (i % 4 == 3) {  // the eye inside the volume, looking anywhere
      const Vec3d eye{bounds.lo.x + u(rng) * (bounds.hi.x - bounds.lo.x), bounds.lo.y + u(rng) * (bounds.hi.y - bounds.lo.y),
                      bounds.lo.z + u(rng) * (bounds.hi.z - bounds.lo.z)};
      const Vec3d dir{u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5};
      cam = scene::Camera(eye, eye + dir, std::fabs(dir.y) > 0.9 * length(dir) ? Vec3d{1, 0, 0} : Vec3d{0, 1, 0}, 20, 20,
                          110, false, 1);
    } else {
      cam = scene::Camera::orbit(bounds, az(rng), el(rng), zoom(rng), {0, 1, 0}, 20, 20, 40, i % 4 == 0);
    }
    const std::vector<int> sequence = order.visibility_order(cam);
    ASSERT_EQ(sequence.size(), order.pieces().size());
    for (int y = 0; y < 20; y += 2)
      for (int x = 0; x < 20; x += 2)
        ASSERT_TRUE(ray_agrees(cam.pixel_ray(x, y), order, sequence, grid)) << "camera " << i << " pixel " << x << "," << y;
  }
}

TEST(BoxOrder, RightForEveryRayOnRandomTilings) {
  volume::Grid grid{{30, 26, 34}, {1, 1.3, 0.8}, {-2, 1, 3}};
  std::mt19937 rng(37);
  int split_tilings = 0;
  for (int t = 0; t < 40; ++t) {
    const std::vector<Box3i> tiling = testing::random_tiling(grid.dims - Vec3i{1, 1, 1}, 2 + t % 3, rng);
    std::vector<int> group(tiling.size());
    for (int& g : group) g = std::uniform_int_distribution<int>(0, 3)(rng);
    const std::vector<Box3d> boxes = as_boxes(tiling);
    expect_right_for_every_ray(grid, boxes, group, rng, 8);
    if (partition::BoxOrder(grid, boxes, group).pieces().size() > boxes.size()) ++split_tilings;
  }
  EXPECT_GT(split_tilings, 0) << "no random tiling needed a block split; the test would not exercise it";
}

TEST(BoxOrder, SplitsAPinwheelAndStaysRight) {
  volume::Grid grid{{31, 31, 12}, {1, 1, 1}, {0, 0, 0}};
  const std::vector<Box3d> boxes = as_boxes(testing::pinwheel(grid.dims - Vec3i{1, 1, 1}));
  const std::vector<int> group{0, 1, 2, 3, 0};
  const partition::BoxOrder order(grid, boxes, group);
  EXPECT_GT(order.pieces().size(), boxes.size()) << "no plane separates a pinwheel: some block must be split";
  std::mt19937 rng(5);
  expect_right_for_every_ray(grid, boxes, group, rng, 40);
}

TEST(BoxOrder, KeepsAGroupsBlocksTogetherWhereAPlaneSeparatesTheGroups) {
  // Four z-slabs, each of four blocks: every rank's blocks are consecutive in every order.
  volume::Grid grid{{17, 17, 33}, {1, 1, 1}, {0, 0, 0}};
  std::vector<Box3d> boxes;
  std::vector<int> group;
  for (int r = 0; r < 4; ++r)
    for (int q = 0; q < 4; ++q) {
      boxes.push_back({{8.0 * (q % 2), 8.0 * (q / 2), 8.0 * r}, {8.0 * (q % 2) + 8, 8.0 * (q / 2) + 8, 8.0 * r + 8}});
      group.push_back(r);
    }
  const partition::BoxOrder order(grid, boxes, group);
  ASSERT_EQ(order.pieces().size(), boxes.size());
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> az(-180, 180), el(-80, 80);
  for (int i = 0; i < 20; ++i) {
    const scene::Camera cam = scene::Camera::orbit(grid.world_bounds(), az(rng), el(rng), 1.5, {0, 1, 0}, 8, 8, 40, i % 2);
    int changes = 0, last = -1;
    for (int p : order.visibility_order(cam)) {
      const int g = group[static_cast<std::size_t>(order.pieces()[static_cast<std::size_t>(p)].box)];
      if (g != last) ++changes;
      last = g;
    }
    EXPECT_EQ(changes, 4) << "camera " << i;
  }
}

TEST(BoxOrder, RefusesOverlappingBlocks) {
  volume::Grid grid{{9, 9, 9}, {1, 1, 1}, {0, 0, 0}};
  try {
    const partition::BoxOrder order(grid, std::vector<Box3d>{{{0, 0, 0}, {5, 8, 8}}, {{4, 0, 0}, {8, 8, 8}}},
                                    std::vector<int>{0, 1});
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("overlap"));
  }
}

}  // namespace
}  // namespace scrim

namespace scrim {
namespace {

TEST(BoxOrder, OrdersThousandsOfBlocks) {
  // 8,192 blocks (1,024 ranks × 8, as at scale): a regular lattice of them needs no split, and
  // every rank's 2 × 2 × 2 blocks stay together in the order.
  volume::Grid grid{{129, 129, 257}, {1, 1, 1}, {0, 0, 0}};
  std::vector<Box3d> boxes;
  std::vector<int> group;
  for (int k = 0; k < 32; ++k)
    for (int j = 0; j < 16; ++j)
      for (int i = 0; i < 16; ++i) {
        boxes.push_back({{8.0 * i, 8.0 * j, 8.0 * k}, {8.0 * i + 8, 8.0 * j + 8, 8.0 * k + 8}});
        group.push_back((k / 2) * 64 + (j / 2) * 8 + i / 2);
      }
  const partition::BoxOrder order(grid, boxes, group);
  ASSERT_EQ(order.pieces().size(), boxes.size());
  const scene::Camera cam = scene::Camera::orbit(grid.world_bounds(), 30, 20, 1, {0, 1, 0}, 8, 8, 40, false);
  int changes = 0, last = -1;
  for (int p : order.visibility_order(cam)) {
    const int g = group[static_cast<std::size_t>(order.pieces()[static_cast<std::size_t>(p)].box)];
    changes += g != last;
    last = g;
  }
  EXPECT_EQ(changes, 1024);
}

}  // namespace
}  // namespace scrim
