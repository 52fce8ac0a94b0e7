#include "scrim/composite/tod_tree_plan.hpp"

#include <algorithm>

#include "scrim/base/error.hpp"
#include "scrim/base/strings.hpp"
#include "scrim/comm/request.hpp"
#include "scrim/comm/schedule.hpp"
#include "scrim/model/cost_model.hpp"

namespace scrim::composite {

std::pair<int, int> tod_tree_parameters(const Context& ctx) {
  const TodTreeOptions& o = ctx.options.tod;
  int r = o.r, k = o.k;
  if (r == 0 || k == 0) {
    const model::TodParameters chosen =
        o.choice == TodTreeOptions::Choice::edison
            ? model::edison_preset(ctx.size())
            : model::best_tod_parameters(ctx.size(), double(ctx.width) * ctx.height, ctx.options.machine,
                                         std::min(ctx.size(), ctx.height));
    if (r == 0) r = chosen.r;
    if (k == 0) k = chosen.k;
  }
  if (r > ctx.height) throw Error(cat("--r ", r, " regions cannot be cut from an image ", ctx.height, " rows high; use r ≤ ", ctx.height));
  comm::TodTreeLayout check(ctx.size(), r, k);  // throws for r < 1
  (void)check;
  return {r, k};
}

std::string describe_tod_tree_parameters(const Context& ctx) {
  const auto [r, k] = tod_tree_parameters(ctx);
  const TodTreeOptions& o = ctx.options.tod;
  const char* how = o.r && o.k ? "given" : o.choice == TodTreeOptions::Choice::edison ? "Edison preset" : "cost model";
  return cat("r=", r, " k=", k, " (", how, "; ", comm::TodTreeLayout(ctx.size(), r, k).tree_rounds(), " tree rounds)");
}

Rect TodTreePlan::merged(int region, int t, long long span) const {
  Rect r;
  const int n = static_cast<int>(held.size());
  for (int l = t; l < std::min<long long>(n, t + span); ++l)
    r = bounding(r, held[static_cast<std::size_t>(l)][static_cast<std::size_t>(region)]);
  return r;
}

TodTreePlan make_tod_tree_plan(const Context& ctx, bool whole_regions) {
  const int P = ctx.size();
  const auto [r, k] = tod_tree_parameters(ctx);
  TodTreePlan plan{comm::TodTreeLayout(P, r, k), {}, {}, {}};
  Rect everything;
  for (int u = 0; u < P; ++u) {
    plan.rects.push_back(whole_regions ? Rect{0, 0, ctx.width, ctx.height}
                               : ctx.rects[static_cast<std::size_t>(ctx.order[static_cast<std::size_t>(u)])]);
    everything = bounding(everything, plan.rects.back());
  }
  plan.strips = comm::split_rows(everything, r);
  for (const comm::Locality& L : plan.layout.localities()) {
    Rect all;
    for (int u = L.first; u < L.first + L.size; ++u) all = bounding(all, plan.rects[static_cast<std::size_t>(u)]);
    std::vector<Rect> per_region;
    for (const Rect& strip : plan.strips) per_region.push_back(intersect(all, strip));
    plan.held.push_back(std::move(per_region));
  }
  return plan;
}

int tod_stage1_tag(int region) { return comm::kTodStage1 + region % 16384; }
int tod_stage2_tag(int region, int round) { return comm::kTodStage2 + (region % 4096) * 32 + round % 32; }

}  // namespace scrim::composite
