// BoxOrder: a visibility order for any set of non-overlapping axis-aligned boxes (a simulation's
// own blocks, in any arrangement) and any camera, perspective included.
//
// A binary space partition over the boxes' faces, built once: each node cuts its boxes with an
// axis-aligned plane through one of their faces. A plane that cuts no box is always preferred,
// then one that keeps each group (an owner rank) on one side, then the most even cut. Where no
// plane separates the boxes without cutting one (a pinwheel of blocks has none), the cut box is
// split into two pieces, and each piece is rendered and ordered on its own. Leaves hold one piece.
//
// The order is a traversal against the eye, as KdTree's: at every node the side holding the
// centre of projection comes first (orthographic: the side the view direction enters first). A
// ray crosses each plane at most once, so the order is right for every ray; every rank computes
// the same one from the same boxes.
#pragma once

#include <vector>

#include "scrim/base/box.hpp"
#include "scrim/scene/camera.hpp"
#include "scrim/volume/volume.hpp"

namespace scrim::partition {

// A part of box `box`: the whole box, or a piece of it where the partition had to cut it.
struct BoxPiece {
  int box = 0;
  Box3d part;
};

class BoxOrder {
 public:
  // `boxes` in global voxel coordinates (half-open, non-overlapping; empty ones get no piece);
  // `group[i]`: box i's owner, whose boxes the partition tries to keep together. Throws Error
  // when two boxes overlap.
  BoxOrder(const volume::Grid& grid, const std::vector<Box3d>& boxes, const std::vector<int>& group);

  // Every piece, in the order the partition made them (the same on every rank).
  const std::vector<BoxPiece>& pieces() const { return pieces_; }
  // Piece indices front to back for `camera`.
  std::vector<int> visibility_order(const scene::Camera& camera) const;

 private:
  struct Node {
    int axis = -1;     // −1: a leaf, holding piece `piece`
    double split = 0;  // the plane's position along axis
    int left = -1, right = -1, piece = -1;
  };
  int build(std::vector<BoxPiece> pieces, const std::vector<int>& group);
  void traverse(int node, const scene::Camera& camera, const Vec3d& eye_index, std::vector<int>& out) const;

  volume::Grid grid_;
  std::vector<Node> nodes_;
  std::vector<BoxPiece> pieces_;
};

}  // namespace scrim::partition
