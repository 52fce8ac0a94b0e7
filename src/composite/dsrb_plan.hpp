// What every rank of a DSRB frame computes alike from the context before anything is sent
// (composite-internal; dsrb.cpp): the regions, the compositing ranks and their expected rects,
// and where the scheduler runs.
#pragma once

#include <vector>

#include "scrim/base/rect.hpp"
#include "scrim/composite/compositor.hpp"

namespace scrim::composite::dsrb {

struct Plan {
  std::vector<Rect> regions;     // strips of rows of what the expected rects cover
  std::vector<int> compositing;  // compositing ranks, front to back
  std::vector<Rect> expected;    // their expected rects, by position in `compositing`
  std::vector<bool> reachable;   // by region: some expected rect meets it
  int scheduler = 0;             // the scheduler's rank
};

// The rank DSRB's dedicated scheduler runs on (the last), or −1 (colocated, or one rank).
int reserved_rank(int ranks, const Options& options);

Plan make_plan(const Context& ctx);

}  // namespace scrim::composite::dsrb
