#include "scrim/partition/box_order.hpp"

#include <algorithm>
#include <cstdlib>
#include <map>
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
  std::tuple<int64_t, int64_t, int64_t> cost{};
};

// How many of the sorted values lie below `at`, and how many above it.
int64_t count_below(const std::vector<double>& sorted, double at) {
  return std::lower_bound(sorted.begin(), sorted.end(), at) - sorted.begin();
}
int64_t count_above(const std::vector<double>& sorted, double at) {
  return sorted.end() - std::upper_bound(sorted.begin(), sorted.end(), at);
}

// Every face strictly inside the pieces' bounds is a candidate. A piece lies below a plane at `at`
// when lo < at, above when hi > at, both (it is cut) when both hold: every piece is on one side
// at least, so cut = below + above − n. Likewise a group straddles the plane when its lowest lo
// lies below it and its highest hi above it. Sorted ends make each candidate O(log n).
Cut best_cut(const std::vector<BoxPiece>& pieces, const std::vector<int>& group) {
  Cut best;
  const auto n = static_cast<int64_t>(pieces.size());
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<double> los, his;
    std::map<int, std::pair<double, double>> span;  // group → its lowest lo, highest hi
    for (const BoxPiece& p : pieces) {
      los.push_back(p.part.lo[axis]);
      his.push_back(p.part.hi[axis]);
      const int g = group[static_cast<std::size_t>(p.box)];
      auto [it, fresh] = span.try_emplace(g, p.part.lo[axis], p.part.hi[axis]);
      if (!fresh) it->second = {std::min(it->second.first, p.part.lo[axis]), std::max(it->second.second, p.part.hi[axis])};
    }
    std::vector<double> group_los, group_his;
    for (const auto& [g, lh] : span) {
      group_los.push_back(lh.first);
      group_his.push_back(lh.second);
    }
    for (auto* v : {&los, &his, &group_los, &group_his}) std::sort(v->begin(), v->end());
    std::vector<double> faces = los;
    faces.insert(faces.end(), his.begin(), his.end());
    std::sort(faces.begin(), faces.end());
    faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
    const auto groups = static_cast<int64_t>(group_los.size());
    for (double at : faces) {
      if (at <= los.front() || at >= his.back()) continue;
      const int64_t below = count_below(los, at), above = count_above(his, at);
      const int64_t shared = count_below(group_los, at) + count_above(group_his, at) - groups;
      const std::tuple<int64_t, int64_t, int64_t> cost{below + above - n, shared, std::abs(below - above)};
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
