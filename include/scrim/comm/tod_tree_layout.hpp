// The layout of TOD-Tree (dissertation sec. 4.2.1) for p ranks, r regions and a k-ary tree, as a
// value every rank computes alike and the cost model prices.
//
// Ranks are numbered by visibility position (0 = front). Stage 1 cuts them into localities of
// r consecutive ranks; in each, the image's r horizontal strips ("regions") are owned by the
// locality's members, region i by member i mod owners. Where p is not a multiple of r:
//   - a remainder of at most r/2 ranks joins the last locality as "extraneous" members, which
//     send their pieces to the owners but own nothing (Fig. 4.1: 25 ranks, r = 4);
//   - a larger remainder forms a last, smaller locality whose members own several regions each
//     (as does the single locality when p < r).
// Stage 2 is, per region, a k-ary tree over the owners of that region, one per locality, in
// visibility order: ⌈log_k(localities)⌉ rounds, in each of which one of every group of k
// receives the others' images and blends them (the first, or the display's locality where it is
// in the group: composite/tod_tree_plan.hpp's holder).
#pragma once

#include <string>
#include <vector>

namespace scrim::comm {

struct Locality {
  int first;   // visibility position of its first member
  int size;    // members, extraneous ones included
  int owners;  // members that own regions (the first `owners`)
};

// The counts the cost model prices, computed without building the localities (the search for
// the best r and k prices thousands of layouts per frame under `--compositor auto`).
struct TodTreeShape {
  int localities;        // stage 1's groups
  int largest_locality;  // members, extraneous ones included
  int rounds;            // the k-ary tree's
  // The busiest owner's load. In a full locality an owner receives one piece from every other
  // member (extraneous ones included); in the smaller last locality (or the one locality when
  // p < r) a member owns up to ⌈r / members⌉ regions and receives a piece of each from every
  // other member, and carries that many regions through the tree and the gather. An owner never
  // sends more pieces in stage 1 than it receives, so these bound its link both ways.
  int stage1_pieces;     // most pieces one owner receives (and blends) in stage 1
  int tree_regions;      // most regions one owner carries through the tree (1 with full localities)
  int gather_regions;    // most regions one owner sends to the display (the single locality's where p < r)
};
// Throws Error for r < 1, k < 2 or p < 1, as TodTreeLayout does.
TodTreeShape tod_tree_shape(int p, int r, int k);

class TodTreeLayout {
 public:
  // Throws Error for r < 1, k < 2 or p < 1.
  TodTreeLayout(int p, int r, int k);

  int ranks() const { return p_; }
  int regions() const { return r_; }
  int k() const { return k_; }
  const std::vector<Locality>& localities() const { return localities_; }
  int locality_of(int position) const;
  // Visibility position of the owner of `region` in locality `l`.
  int owner(int l, int region) const;
  // Regions owned by the rank at `position` (empty for extraneous ranks).
  std::vector<int> regions_of(int position) const;
  // Rounds of the k-ary tree stage: the smallest t with k^t ≥ localities.
  int tree_rounds() const { return rounds_; }
  // Largest locality size (the members a stage-1 exchange waits for, extraneous ones included).
  int largest_locality() const;
  std::string describe() const;

 private:
  int p_, r_, k_, rounds_ = 0;
  std::vector<Locality> localities_;
};

}  // namespace scrim::comm
