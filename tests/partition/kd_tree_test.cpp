// The k-d decomposition tiles the volume's sample box with P bricks (any P, split in proportion
// to the rank counts of the halves), and its visibility order is right for every ray: for random
// cameras, perspective and orthographic, from outside and inside the volume, the bricks a pixel's
// ray passes through appear in the order the ray enters them — which sorting by the distance of
// brick centres gets wrong.
#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <algorithm>
#include <numeric>
#include <random>

#include "scrim/base/error.hpp"
#include "scrim/partition/kd_tree.hpp"
#include "ray_entry.hpp"

namespace scrim {
namespace {

using testing::ray_entry;

Box3d world_box(const volume::Grid& g, const Box3d& index_box) { return {g.world(index_box.lo), g.world(index_box.hi)}; }

TEST(KdTree, BricksTileTheVolumeForAnyP) {
  volume::Grid grid{{66, 40, 93}, {1, 1.5, 0.7}, {0, 0, 0}};
  for (int p = 1; p <= 40; ++p) {
    partition::KdTree tree(grid, p);
    ASSERT_EQ(tree.brick_count(), p);
    double volume = 0;
    for (int r = 0; r < p; ++r) {
      const Box3d& b = tree.brick(r);
      ASSERT_FALSE(b.empty()) << "P=" << p << " brick " << r;
      for (int a = 0; a < 3; ++a) EXPECT_EQ(b.lo[a], std::floor(b.lo[a])) << "bricks end on whole voxels";
      Vec3d s = b.size();
      volume += s.x * s.y * s.z;
      for (int q = 0; q < r; ++q) EXPECT_TRUE(intersect(b, tree.brick(q)).empty()) << "bricks overlap";
    }
    EXPECT_DOUBLE_EQ(volume, 65.0 * 39 * 92);
  }
}

TEST(KdTree, SplitsTheLongestWorldAxisInProportion) {
  // 7 ranks: 3 and 4. The world's longest axis is y (40 × 3 = 120 against 66).
  volume::Grid grid{{67, 41, 11}, {1, 3, 1}, {0, 0, 0}};
  partition::KdTree tree(grid, 7);
  const partition::KdNode& root = tree.nodes()[0];
  EXPECT_EQ(root.axis, 1);
  EXPECT_EQ(root.split, std::round(40.0 * 3 / 7));
  EXPECT_EQ(tree.nodes()[static_cast<std::size_t>(root.left)].brick_count, 3);
  EXPECT_EQ(tree.nodes()[static_cast<std::size_t>(root.right)].brick_count, 4);
}

TEST(KdTree, RefusesMoreBricksThanTheVolumeHasCells) {
  volume::Grid grid{{3, 3, 3}, {1, 1, 1}, {0, 0, 0}};
  EXPECT_NO_THROW(partition::KdTree(grid, 8));
  try {
    partition::KdTree tree(grid, 9);
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("use fewer ranks"));
  }
  EXPECT_THROW(partition::KdTree(grid, 0), Error);
}

// Brick indices in the order `ray` enters them, for the bricks it meets.
std::vector<int> entered_by(const scene::Ray& ray, const partition::KdTree& tree, const volume::Grid& g) {
  std::vector<std::pair<double, int>> hits;
  for (int r = 0; r < tree.brick_count(); ++r) {
    double t = ray_entry(ray, world_box(g, tree.brick(r)));
    if (std::isfinite(t)) hits.push_back({t, r});
  }
  std::sort(hits.begin(), hits.end());
  std::vector<int> out;
  for (auto& h : hits) out.push_back(h.second);
  return out;
}

// True when `order` lists the bricks of `sequence` in the same relative order.
bool respects(const std::vector<int>& order, const std::vector<int>& sequence) {
  std::vector<int> position(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) position[static_cast<std::size_t>(order[i])] = static_cast<int>(i);
  for (std::size_t i = 1; i < sequence.size(); ++i)
    if (position[static_cast<std::size_t>(sequence[i - 1])] > position[static_cast<std::size_t>(sequence[i])]) return false;
  return true;
}

TEST(KdTree, VisibilityOrderIsTheOrderEveryRayEntersTheBricks) {
  volume::Grid grid{{65, 49, 81}, {1, 1.2, 0.8}, {-3, 2, 5}};
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> az(-180, 180), el(-80, 80), zoom(0.5, 6);
  for (int p : {2, 3, 7, 8, 12, 17}) {
    partition::KdTree tree(grid, p);
    for (int i = 0; i < 40; ++i) {
      bool ortho = i % 3 == 0;
      // Large zooms put the eye inside the volume, among the split planes.
      scene::Camera cam = scene::Camera::orbit(grid.world_bounds(), az(rng), el(rng), zoom(rng), {0, 1, 0}, 24, 24, 40, ortho);
      std::vector<int> order = tree.visibility_order(cam);
      ASSERT_EQ(static_cast<int>(order.size()), p);
      for (int y = 0; y < 24; y += 3)
        for (int x = 0; x < 24; x += 3)
          ASSERT_TRUE(respects(order, entered_by(cam.pixel_ray(x, y), tree, grid)))
              << "P=" << p << " camera " << i << " pixel " << x << "," << y;
    }
  }
}

TEST(KdTree, SortingByCentreDistanceWouldBeWrong) {
  // The check above is strong enough to catch the classic mistake: with the eye among the split
  // planes and bricks of unequal size (P = 3: one brick and two halves of the other half),
  // ordering bricks by the distance of their centres breaks some ray's order.
  volume::Grid grid{{129, 65, 33}, {1, 1, 1}, {0, 0, 0}};
  partition::KdTree tree(grid, 3);
  bool caught = false;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> x(1, 127), y(1, 63), z(1, 31), d(-1, 1);
  for (int i = 0; i < 200 && !caught; ++i) {
    Vec3d eye{x(rng), y(rng), z(rng)};
    Vec3d dir{d(rng), d(rng), d(rng)};
    if (length(dir) < 0.1) continue;
    scene::Camera cam(eye, eye + dir, std::fabs(dir.y) > 0.9 * length(dir) ? Vec3d{1, 0, 0} : Vec3d{0, 1, 0}, 32, 32,
                      100, false, 1);
    std::vector<int> by_centre(3);
    std::iota(by_centre.begin(), by_centre.end(), 0);
    std::sort(by_centre.begin(), by_centre.end(), [&](int a, int b) {
      return length((tree.brick(a).lo + tree.brick(a).hi) * 0.5 - eye) < length((tree.brick(b).lo + tree.brick(b).hi) * 0.5 - eye);
    });
    for (int py = 0; py < 32 && !caught; py += 2)
      for (int px = 0; px < 32 && !caught; px += 2)
        if (!respects(by_centre, entered_by(cam.pixel_ray(px, py), tree, grid))) caught = true;
    // The k-d order is right for the same camera.
    for (int py = 0; py < 32; py += 4)
      for (int px = 0; px < 32; px += 4)
        EXPECT_TRUE(respects(tree.visibility_order(cam), entered_by(cam.pixel_ray(px, py), tree, grid)));
  }
  EXPECT_TRUE(caught) << "no camera showed centre sorting wrong; the per-ray check would not catch it";
}

}  // namespace
}  // namespace scrim
