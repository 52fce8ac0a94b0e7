#include "scrim/partition/box_order.hpp"

#include <algorithm>
#include <cstdlib>
#include <set>
#include <tuple>

#include "scrim/base/error.hpp"
#include "scrim/base/strings.hpp"

namespace scrim::partition {

namespace {

bool overlap(const Box3d& a, const Box3d& b) { return !intersect(a, b).empty(); }

// A candidate plane and what cutting there costs: boxes cut, groups on both sides, imbalance.
struct Cut {
  int axis = -1;
  double at = 0;
  std::tuple<int, int, int> cost{};
};

Cut best_cut(const std::vector<BoxPiece>& pieces, const std::vector<int>& group) {
  Cut best;
  for (int axis = 0; axis < 3; ++axis) {
    double lo = pieces.front().part.lo[axis], hi = pieces.front().part.hi[axis];
    std::set<double> faces;
    for (const BoxPiece& p : pieces) {
      lo = std::min(lo, p.part.lo[axis]);
      hi = std::max(hi, p.part.hi[axis]);
      faces.insert(p.part.lo[axis]);
      faces.insert(p.part.hi[axis]);
    }
    for (double at : faces) {
      if (at <= lo || at >= hi) continue;
      int cut = 0, below = 0, above = 0;
      std::set<int> groups_below, groups_above;
      for (const BoxPiece& p : pieces) {
        const int g = group[static_cast<std::size_t>(p.box)];
        if (p.part.hi[axis] > at) {
          ++above;
          groups_above.insert(g);
        }
        if (p.part.lo[axis] < at) {
          ++below;
          groups_below.insert(g);
        }
        if (p.part.lo[axis] < at && at < p.part.hi[axis]) ++cut;
      }
      int shared = 0;
      for (int g : groups_below) shared += static_cast<int>(groups_above.count(g));
      const std::tuple<int, int, int> cost{cut, shared, std::abs(below - above)};
      if (best.axis < 0 || cost < best.cost) best = {axis, at, cost};
    }
  }
  return best;
}

}  // namespace

BoxOrder::BoxOrder(const volume::Grid& grid, const std::vector<Box3d>& boxes, const std::vector<int>& group)
    : grid_(grid) {
  SCRIM_CHECK(boxes.size() == group.size());
  std::vector<BoxPiece> all;
  for (std::size_t i = 0; i < boxes.size(); ++i)
    if (!boxes[i].empty()) all.push_back({static_cast<int>(i), boxes[i]});
  for (std::size_t i = 0; i < all.size(); ++i)
    for (std::size_t j = i + 1; j < all.size(); ++j)
      if (overlap(all[i].part, all[j].part))
        throw Error(cat("blocks ", all[i].box, " ", all[i].part, " and ", all[j].box, " ", all[j].part,
                        " overlap; the blocks of all ranks must tile the grid without overlap"));
  if (!all.empty()) build(std::move(all), group);
}

int BoxOrder::build(std::vector<BoxPiece> pieces, const std::vector<int>& group) {
  const int index = static_cast<int>(nodes_.size());
  nodes_.push_back({});
  if (pieces.size() == 1) {
    nodes_[static_cast<std::size_t>(index)].piece = static_cast<int>(pieces_.size());
    pieces_.push_back(pieces.front());
    return index;
  }
  // Non-overlapping boxes always have a face strictly inside their bounds on some axis.
  const Cut cut = best_cut(pieces, group);
  SCRIM_CHECK(cut.axis >= 0);
  std::vector<BoxPiece> below, above;
  for (const BoxPiece& p : pieces) {
    if (p.part.lo[cut.axis] < cut.at) {
      BoxPiece b = p;
      b.part.hi[cut.axis] = std::min(b.part.hi[cut.axis], cut.at);
      below.push_back(b);
    }
    if (p.part.hi[cut.axis] > cut.at) {
      BoxPiece a = p;
      a.part.lo[cut.axis] = std::max(a.part.lo[cut.axis], cut.at);
      above.push_back(a);
    }
  }
  const int left = build(std::move(below), group);
  const int right = build(std::move(above), group);
  nodes_[static_cast<std::size_t>(index)] = {cut.axis, cut.at, left, right, -1};
  return index;
}

std::vector<int> BoxOrder::visibility_order(const scene::Camera& camera) const {
  std::vector<int> order;
  order.reserve(pieces_.size());
  if (!nodes_.empty()) traverse(0, camera, grid_.index(camera.centre_of_projection()), order);
  return order;
}

void BoxOrder::traverse(int index, const scene::Camera& camera, const Vec3d& eye_index, std::vector<int>& out) const {
  const Node& n = nodes_[static_cast<std::size_t>(index)];
  if (n.axis < 0) {
    out.push_back(n.piece);
    return;
  }
  const bool left_first = camera.orthographic() ? camera.ray_direction()[n.axis] > 0 : eye_index[n.axis] < n.split;
  traverse(left_first ? n.left : n.right, camera, eye_index, out);
  traverse(left_first ? n.right : n.left, camera, eye_index, out);
}

}  // namespace scrim::partition
