#include "scrim/composite/tod_tree_plan.hpp"

#include <algorithm>
#include <numeric>

#include "scrim/base/error.hpp"
#include "scrim/base/strings.hpp"
#include "scrim/comm/node_window.hpp"
#include "scrim/comm/request.hpp"
#include "scrim/comm/schedule.hpp"
#include "scrim/model/cost_model.hpp"

namespace scrim::composite {

std::pair<int, int> tod_tree_parameters(int ranks, int width, int height, const Options& options, int in_place_group) {
  const TodTreeOptions& o = options.tod;
  int r = o.r, k = o.k;
  if (r == 0 || k == 0) {
    const model::TodParameters chosen =
        o.choice == TodTreeOptions::Choice::edison
            ? model::edison_preset(ranks)
            : model::best_tod_parameters(ranks, double(width) * height, options.machine, std::min(ranks, height),
                                         in_place_group);
    if (r == 0) r = chosen.r;
    if (k == 0) k = chosen.k;
  }
  if (r > height) throw Error(cat("--r ", r, " regions cannot be cut from an image ", height, " rows high; use r ≤ ", height));
  comm::TodTreeLayout check(ranks, r, k);  // throws for r < 1
  (void)check;
  return {r, k};
}

std::pair<int, int> tod_tree_parameters(const Context& ctx, int in_place_group) {
  return tod_tree_parameters(ctx.size(), ctx.width, ctx.height, ctx.options, in_place_group);
}

std::string describe_tod_tree_parameters(const Context& ctx, int in_place_group) {
  const auto [r, k] = tod_tree_parameters(ctx, in_place_group);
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

TodTreePlan make_tod_tree_plan(const Context& ctx, bool whole_regions, int in_place_group) {
  const int P = ctx.size();
  const auto [r, k] = tod_tree_parameters(ctx, in_place_group);
  TodTreePlan plan{comm::TodTreeLayout(P, r, k), {}, {}, {}, 0};
  plan.root = plan.layout.locality_of(ctx.position(ctx.display_rank));
  Rect everything;
  for (int u = 0; u < P; ++u) {
    plan.rects.push_back(whole_regions ? Rect{0, 0, ctx.width, ctx.height}
                               : ctx.rects[static_cast<std::size_t>(ctx.order[static_cast<std::size_t>(u)])]);
    everything = bounding(everything, plan.rects.back());
  }
  plan.strips = comm::split_rows(everything, r, ctx.row_work);
  for (const comm::Locality& L : plan.layout.localities()) {
    Rect all;
    for (int u = L.first; u < L.first + L.size; ++u) all = bounding(all, plan.rects[static_cast<std::size_t>(u)]);
    std::vector<Rect> per_region;
    for (const Rect& strip : plan.strips) per_region.push_back(intersect(all, strip));
    plan.held.push_back(std::move(per_region));
  }
  return plan;
}

model::Estimate tod_tree_estimate(const CostQuery& q) {
  const auto [r, k] = tod_tree_parameters(q.ranks, q.width, q.height, q.options, 0);
  const double n = double(q.width) * q.height;
  const model::Machine& m = q.options.machine;
  model::Estimate e;
  e.equation = model::tod_tree(q.ranks, n, r, k, m, model::Rounds::Real);
  e.as_run = model::tod_tree(q.ranks, n, r, k, m, model::Rounds::Integer);
  const comm::TodTreeLayout layout(q.ranks, r, k);
  e.r = r;
  e.k = k;
  e.tree_rounds = layout.tree_rounds();
  e.localities = static_cast<int>(layout.localities().size());
  e.parameters = cat("r = ", r, ", k = ", k);
  const comm::TodTreeShape shape = comm::tod_tree_shape(q.ranks, r, k);
  const std::string busiest = shape.tree_regions > 1 ? cat("; the busiest member owns ", shape.tree_regions,
                                                          " regions and receives ", shape.stage1_pieces, " stage-1 pieces")
                                                     : std::string();
  e.summary = {{"sum of the stages (real log_k(p/r))", e.equation.stages_total, ""},
               {"eq. 4.4 as printed", e.equation.total, ""},
               {"integer rounds", e.as_run.stages_total,
                cat(e.localities, e.localities == 1 ? " locality, " : " localities, ", e.tree_rounds,
                    e.tree_rounds == 1 ? " tree round" : " tree rounds", busiest, ": what the implementation runs")}};
  return e;
}

bool tod_tree_uses_node_window(const Context& ctx) {
  const WireOptions& wire = ctx.options.wire;
  return ctx.options.tod.node_window && !ctx.options.tod.whole_regions && wire.pixels == image::PixelFormat::f32 &&
         wire.compression == Compression::none && comm::NodeWindow::supported(*ctx.comm);
}

int tod_in_place_group(const Context& ctx) {
  const int P = ctx.size();
  if (!tod_tree_uses_node_window(ctx) || static_cast<int>(ctx.nodes.size()) != P) return 0;
  // Blocks of g consecutive positions (from 0) each lie on one node exactly when every change of
  // node along the order falls on a multiple of g: g divides every run's length.
  auto node_at = [&](int u) { return ctx.nodes[static_cast<std::size_t>(ctx.order[static_cast<std::size_t>(u)])]; };
  int group = 0;
  for (int start = 0, u = 1; u <= P; ++u)
    if (u == P || node_at(u) != node_at(start)) {
      group = std::gcd(group, u - start);
      start = u;
    }
  return group > 1 ? group : 0;
}

int tod_stage1_tag(int region) { return comm::kTodStage1 + region % 16384; }
int tod_stage2_tag(int region, int round) { return comm::kTodStage2 + (region % 4096) * 32 + round % 32; }

}  // namespace scrim::composite
