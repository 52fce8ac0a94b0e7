#include "scrim/composite/options.hpp"

#include "scrim/base/error.hpp"
#include "scrim/comm/request.hpp"

namespace scrim::composite {

std::vector<int> Options::fingerprint() const {
  std::vector<int> all = radix;
  all.insert(all.end(), {-1, static_cast<int>(balance), tod.r, tod.k, static_cast<int>(tod.choice), tod.whole_regions, tod.node_window, dsrb.regions,
                         static_cast<int>(dsrb.scheduler), static_cast<int>(dsrb.collectors), dsrb.group, keep_alpha,
                         static_cast<int>(wire.encoding), static_cast<int>(wire.pixels), static_cast<int>(wire.compression),
                         static_cast<int>(wire.sparse_below * 1e6)});
  return all;
}

void Options::check() const {
  if (tod.r < 0) throw Error(cat("--r ", tod.r, " must be at least 1 (regions per locality)"));
  if (tod.k == 1 || tod.k < 0) throw Error(cat("--k ", tod.k, " must be at least 2 (the tree's arity)"));
  if (tod.r == 0 && tod.k != 0 && tod.choice == TodTreeOptions::Choice::cost_model)
    throw Error(cat("--r ", tod.r, ": give TOD-Tree's regions r ≥ 1 together with --k, or neither (automatic)"));
  if (dsrb.regions < 1 || dsrb.regions > comm::kDsrbMaxRegions)
    throw Error(cat("--regions ", dsrb.regions, " must be between 1 and ", comm::kDsrbMaxRegions, " (DSRB's default is 16)"));
  if (dsrb.group < 2) throw Error(cat("--group ", dsrb.group, " must be at least 2 (the ranks one merge joins)"));
  if (!(wire.sparse_below >= 0 && wire.sparse_below <= 1))
    throw Error(cat("--sparse-below ", wire.sparse_below, " must be a fraction between 0 and 1"));
  if (!compression_available(wire.compression))
    throw Error(cat("--compress ", name_of(wire.compression), ": this scrim was built without it; install liblz4-dev and "
                    "libzstd-dev (scripts/setup does) and rebuild"));
}

}  // namespace scrim::composite
