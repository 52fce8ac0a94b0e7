// What every rank can compute about a TOD-Tree frame before anything is sent: r and k, the
// layout, the regions and every locality's rects. The driver (tod_tree_driver.hpp) runs the
// stages over it, for host memory (composite/tod_tree.cpp) and device memory
// (gpu/device_tod_tree.cpp) alike.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "scrim/base/rect.hpp"
#include "scrim/comm/tod_tree_layout.hpp"
#include "scrim/composite/compositor.hpp"

namespace scrim::composite {

// r and k for the context: --r/--k, the Edison preset, or the cost model, told the groups of
// `in_place_group` ranks that read each other's stage-1 pieces in place (tod_in_place_group for
// the host's TOD-Tree with its node window; 0 where every piece travels, as on devices). Throws
// Error for bad values (the messages of --r, --k, --tod-preset).
std::pair<int, int> tod_tree_parameters(int ranks, int width, int height, const Options& options, int in_place_group);
std::pair<int, int> tod_tree_parameters(const Context& ctx, int in_place_group);
// "r=4 k=2 (cost model; 1 tree rounds)".
std::string describe_tod_tree_parameters(const Context& ctx, int in_place_group);

struct TodTreePlan {
  comm::TodTreeLayout layout;
  std::vector<Rect> strips;             // region i's rows
  std::vector<Rect> rects;              // active rect by visibility position
  std::vector<std::vector<Rect>> held;  // held[l][i]: locality l's image of region i after stage 1
  // The display's locality: the root of every region's tree, so that the finished regions reach
  // the display from its own locality (on its node, where localities are nodes).
  int root = 0;

  // The rect of what tree participant t of region i holds once it merged participants
  // [t, t + span).
  Rect merged(int region, int t, long long span) const;
  // The locality holding what the localities [first, first + span) merged: the root where it is
  // among them, else the first.
  int holder(long long first, long long span) const { return root >= first && root < first + span ? root : static_cast<int>(first); }
  // The rect of region i once the tree merged every locality: what its last holder finishes.
  Rect final_rect(int region) const { return merged(region, 0, static_cast<long long>(held.size())); }
};

// The plan for the context's ranks; `whole_regions`: every rank's rect is the whole screen
// (--tod-dense).
// The regions cut what some rank covers, not the whole screen: over sparse images (a brick that
// fills a corner) the owners then get equal shares of the pixels that exist.
TodTreePlan make_tod_tree_plan(const Context& ctx, bool whole_regions, int in_place_group);

// The cost model of the TOD-Tree that runs with these parameters (eq. 4.1–4.4, and the whole
// rounds over the localities it forms).
model::Estimate tod_tree_estimate(const CostQuery& query);

// Whether TOD-Tree's stage 1 reads the pieces of ranks on its node in place (its node window):
// float32 uncompressed pieces, not whole regions, an MPI communicator (the same on every rank).
bool tod_tree_uses_node_window(const Context& ctx);

// Under the node window, the size g of the blocks of consecutive ranks of the visibility order
// (from the first) that each lie on one node, and so read each other's pieces in place: the
// greatest common divisor of the lengths of the order's runs on one node (the k-d decomposition
// keeps a node's ranks, a subtree, side by side for node sizes that are powers of two); 0 where
// it is 1 or nodes are not known. All ranks on one node: P. The same on every rank.
int tod_in_place_group(const Context& ctx);

// Message tags of stage 1 (per region) and stage 2 (per region and round).
int tod_stage1_tag(int region);
int tod_stage2_tag(int region, int round);

}  // namespace scrim::composite
