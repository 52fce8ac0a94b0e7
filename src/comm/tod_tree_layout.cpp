#include "scrim/comm/tod_tree_layout.hpp"

#include <algorithm>

#include "scrim/base/error.hpp"

namespace scrim::comm {

TodTreeLayout::TodTreeLayout(int p, int r, int k) : p_(p), r_(r), k_(k) {
  if (p < 1) throw Error(cat("TOD-Tree needs at least one rank, got ", p));
  if (r < 1) throw Error(cat("--r ", r, ": TOD-Tree needs at least one region per locality (r ≥ 1)"));
  if (k < 2) throw Error(cat("--k ", k, ": the tree stage needs groups of at least 2 (k ≥ 2)"));
  const int full = p / r, rest = p % r;
  for (int l = 0; l < full; ++l) localities_.push_back({l * r, r, r});
  if (rest > 0) {
    if (full > 0 && 2 * rest <= r)
      localities_.back().size += rest;  // extraneous senders at the back of the last locality
    else
      localities_.push_back({full * r, rest, rest});
  }
  for (long long reach = 1; reach < static_cast<long long>(localities_.size()); reach *= k) ++rounds_;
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
