// KdTree: the decomposition of a volume into P bricks, one per MPI rank, and the visibility
// order of those bricks for a camera.
//
// The whole volume's sample box [0, dims − 1) (global voxel coordinates) is cut recursively:
// each node splits the longest axis of its box (in world units) at a whole voxel index, in
// proportion to the rank counts of its two halves (P/2 and P − P/2), so any P ≥ 1 works, not
// only powers of two. Leaves are numbered depth first, left (lower coordinates) before right:
// brick r belongs to rank r.
//
// Visibility order is a traversal of the tree against the eye: at every split the half on the
// eye's side comes first (for orthographic views, the half the view direction enters first). A
// ray crosses a split plane at most once, from the eye's side to the other, so this order is
// right for every ray — which sorting bricks by the distance of their centres is not.
#pragma once

#include <vector>

#include "scrim/base/box.hpp"
#include "scrim/scene/camera.hpp"
#include "scrim/volume/volume.hpp"

namespace scrim::partition {

struct KdNode {
  Box3d box;          // the node's part of the sample box, global voxel coordinates
  int axis = -1;      // split axis; −1 for a leaf
  double split = 0;   // split position along axis (a whole voxel index)
  int left = -1, right = -1;  // child nodes
  int first_brick = 0, brick_count = 1;
};

class KdTree {
 public:
  // Throws Error when the grid cannot be cut into `bricks` bricks at least one voxel interval
  // thick on every axis.
  KdTree(const volume::Grid& grid, int bricks);

  int brick_count() const { return static_cast<int>(bricks_.size()); }
  // The owned (half-open) box of brick r, in global voxel coordinates.
  const Box3d& brick(int r) const { return bricks_[static_cast<std::size_t>(r)]; }
  const std::vector<KdNode>& nodes() const { return nodes_; }

  // Bricks front to back for `camera`. Deterministic: every rank computes the same order.
  std::vector<int> visibility_order(const scene::Camera& camera) const;

 private:
  int build(const Box3d& box, int first, int count);
  void traverse(int node, const scene::Camera& camera, const Vec3d& eye_index, std::vector<int>& out) const;

  volume::Grid grid_;
  std::vector<KdNode> nodes_;
  std::vector<Box3d> bricks_;
};

}  // namespace scrim::partition
