#include "scrim/partition/kd_tree.hpp"

#include <cmath>

#include "scrim/base/error.hpp"

namespace scrim::partition {

KdTree::KdTree(const volume::Grid& grid, int bricks) : grid_(grid) {
  if (bricks < 1) throw Error(cat("cannot split a volume into ", bricks, " bricks; use one rank or more"));
  bricks_.resize(static_cast<std::size_t>(bricks));
  Box3d all{{0, 0, 0}, Vec3d(grid.dims - Vec3i{1, 1, 1})};
  if (all.empty() && bricks > 1)
    throw Error(cat("a ", grid.dims.x, "×", grid.dims.y, "×", grid.dims.z,
                    " volume spans no cell on some axis and cannot be split over ", bricks, " ranks"));
  build(all, 0, bricks);
}

int KdTree::build(const Box3d& box, int first, int count) {
  const int index = static_cast<int>(nodes_.size());
  nodes_.push_back({box, -1, 0, -1, -1, first, count});
  if (count == 1) {
    bricks_[static_cast<std::size_t>(first)] = box;
    return index;
  }
  // The longest axis in world units among those that can still be cut (at least 2 voxel
  // intervals long).
  int axis = -1;
  double longest = -1;
  for (int a = 0; a < 3; ++a) {
    double cells = box.hi[a] - box.lo[a];
    double world = cells * grid_.spacing[a];
    if (cells >= 2 && world > longest) {
      longest = world;
      axis = a;
    }
  }
  if (axis < 0)
    throw Error(cat("cannot split the ", grid_.dims.x, "×", grid_.dims.y, "×", grid_.dims.z,
                    " volume into ", bricks_.size(), " bricks: a part of ", box.hi.x - box.lo.x + 1, "×",
                    box.hi.y - box.lo.y + 1, "×", box.hi.z - box.lo.z + 1, " voxels would still have to be cut ",
                    count, " ways; use fewer ranks (at most about one per 2×2×2 voxels)"));
  const int left_count = count / 2;
  const double cells = box.hi[axis] - box.lo[axis];
  double split = box.lo[axis] + std::round(cells * left_count / count);
  split = std::clamp(split, box.lo[axis] + 1, box.hi[axis] - 1);
  Box3d left = box, right = box;
  left.hi[axis] = split;
  right.lo[axis] = split;
  const int l = build(left, first, left_count);
  const int r = build(right, first + left_count, count - left_count);
  KdNode& node = nodes_[static_cast<std::size_t>(index)];
  node.axis = axis;
  node.split = split;
  node.left = l;
  node.right = r;
  return index;
}

std::vector<int> KdTree::visibility_order(const scene::Camera& camera) const {
  std::vector<int> order;
  order.reserve(bricks_.size());
  traverse(0, camera, grid_.index(camera.centre_of_projection()), order);
  return order;
}

void KdTree::traverse(int index, const scene::Camera& camera, const Vec3d& eye_index, std::vector<int>& out) const {
  const KdNode& n = nodes_[static_cast<std::size_t>(index)];
  if (n.axis < 0) {
    out.push_back(n.first_brick);
    return;
  }
  // Perspective: the half holding the eye first. Orthographic: rays travel along ray_direction(), so
  // the half with the smaller coordinate comes first when forward points up that axis.
  const bool left_first = camera.orthographic() ? camera.ray_direction()[n.axis] > 0 : eye_index[n.axis] < n.split;
  traverse(left_first ? n.left : n.right, camera, eye_index, out);
  traverse(left_first ? n.right : n.left, camera, eye_index, out);
}

}  // namespace scrim::partition
