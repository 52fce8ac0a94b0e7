#include "dsrb_plan.hpp"

#include <algorithm>

#include "scrim/comm/schedule.hpp"

namespace scrim::composite::dsrb {

int reserved_rank(int ranks, const Options& o) {
  return o.dsrb.scheduler == DsrbScheduler::dedicated && ranks > 1 ? ranks - 1 : -1;
}

Plan make_plan(const Context& ctx) {
  Plan plan;
  const int reserved = reserved_rank(ctx.size(), ctx.options);
  Rect all;
  for (int r : ctx.order) {
    if (r == reserved) continue;
    plan.compositing.push_back(r);
    plan.expected.push_back(ctx.rects[static_cast<std::size_t>(r)]);
    all = bounding(all, plan.expected.back());
  }
  // Regions cut what the ranks can cover (not the screen), at most one row each.
  plan.regions = comm::split_rows(all, std::max(1, std::min(ctx.options.dsrb.regions, std::max(1, all.height()))), ctx.row_work);
  for (const Rect& g : plan.regions) {
    bool reached = false;
    for (const Rect& e : plan.expected) reached |= !intersect(e, g).empty();
    plan.reachable.push_back(reached);
  }
  if (reserved >= 0) {
    plan.scheduler = reserved;
  } else {
    // Colocated: on the rank expected to cover the least, which is likely to render first.
    int best = 0;
    for (std::size_t u = 1; u < plan.compositing.size(); ++u)
      if (plan.expected[u].area() < plan.expected[static_cast<std::size_t>(best)].area()) best = static_cast<int>(u);
    plan.scheduler = plan.compositing.empty() ? 0 : plan.compositing[static_cast<std::size_t>(best)];
  }
  return plan;
}

}  // namespace scrim::composite::dsrb
