#include "scrim/comm/tod_tree_layout.hpp"

#include <algorithm>

#include "scrim/base/error.hpp"

namespace scrim::comm {

namespace {

void check(int p, int r, int k) {
  if (p < 1) throw Error(cat("TOD-Tree needs at least one rank, got ", p));
  if (r < 1) throw Error(cat("--r ", r, ": TOD-Tree needs at least one region per locality (r ≥ 1)"));
  if (k < 2) throw Error(cat("--k ", k, ": the tree stage needs groups of at least 2 (k ≥ 2)"));
}

// A remainder of at most r/2 ranks joins the last full locality; a larger one forms its own.
bool remainder_joins(int full, int rest, int r) { return full > 0 && 2 * rest <= r; }

int rounds_over(long long localities, int k) {
  int rounds = 0;
  for (long long reach = 1; reach < localities; reach *= k) ++rounds;
  return rounds;
}

}  // namespace

TodTreeShape tod_tree_shape(int p, int r, int k) {
  check(p, r, k);
  const int full = p / r, rest = p % r;
  TodTreeShape s{full, full > 0 ? r : rest, 0, r - 1, 1, 1};
  if (rest > 0) {
    if (remainder_joins(full, rest, r)) {
      s.largest_locality = r + rest;
      s.stage1_pieces = r + rest - 1;
    } else {
      ++s.localities;
      const int most = (r + rest - 1) / rest;  // regions of the smaller locality's busiest member
      s.tree_regions = most;
      if (full == 0) {
        s.stage1_pieces = most * (rest - 1);
        s.gather_regions = most;
      } else {
        s.stage1_pieces = std::max(r - 1, most * (rest - 1));
      }
    }
  }
  s.rounds = rounds_over(s.localities, k);
  return s;
}

TodTreeLayout::TodTreeLayout(int p, int r, int k) : p_(p), r_(r), k_(k) {
  check(p, r, k);
  const int full = p / r, rest = p % r;
  for (int l = 0; l < full; ++l) localities_.push_back({l * r, r, r});
  if (rest > 0) {
    if (remainder_joins(full, rest, r))
      localities_.back().size += rest;  // extraneous senders at the back of the last locality
    else
      localities_.push_back({full * r, rest, rest});
  }
  rounds_ = rounds_over(static_cast<long long>(localities_.size()), k);
}

int TodTreeLayout::locality_of(int position) const {
  for (int l = 0; l < static_cast<int>(localities_.size()); ++l) {
    const Locality& L = localities_[static_cast<std::size_t>(l)];
    if (position >= L.first && position < L.first + L.size) return l;
  }
  throw InternalError(cat("position ", position, " is in no locality of ", describe()));
}

int TodTreeLayout::owner(int l, int region) const {
  const Locality& L = localities_[static_cast<std::size_t>(l)];
  return L.first + region % L.owners;
}

std::vector<int> TodTreeLayout::regions_of(int position) const {
  const Locality& L = localities_[static_cast<std::size_t>(locality_of(position))];
  std::vector<int> mine;
  const int member = position - L.first;
  if (member >= L.owners) return mine;
  for (int region = member; region < r_; region += L.owners) mine.push_back(region);
  return mine;
}

int TodTreeLayout::largest_locality() const {
  int most = 0;
  for (const Locality& L : localities_) most = std::max(most, L.size);
  return most;
}

std::string TodTreeLayout::describe() const {
  int extraneous = 0;
  for (const Locality& L : localities_) extraneous += L.size - L.owners;
  return cat("TOD-Tree over ", p_, " ranks: r = ", r_, ", k = ", k_, ", ", localities_.size(), " localities",
             extraneous ? cat(" (", extraneous, " extraneous)") : std::string(), ", ", rounds_, " tree round",
             rounds_ == 1 ? "" : "s");
}

}  // namespace scrim::comm
