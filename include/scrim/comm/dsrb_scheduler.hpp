// The scheduler of DSRB, Dynamically Scheduled Region-Based compositing (dissertation ch. 6,
// Algorithms 4 and 5), as plain code fed with events: no MPI in it, so that its decisions are
// unit-tested and the cost of building and running it is measured on its own.
//
// The image is cut into regions (strips of rows). Each region has a chain: the compositing
// ranks whose image may cover it, in visibility order (front to back). A rank that has rendered
// reports ready; ready neighbours in a chain merge — one sends its image of that region to the
// other, which blends it on its side — and the sender leaves the chain. A region is done when
// its chain is down to one rank that is ready: that rank blends the background and sends the
// region to the display. Because only neighbours in a chain merge, every blend combines images
// that are contiguous in visibility order: the result is exact.
//
// Chains are hash maps from rank to its neighbours in front and behind, so that every update is
// O(1) (sec. 6.2.1).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <unordered_map>
#include <vector>

#include "scrim/base/rect.hpp"

namespace scrim::comm {

// One merge the scheduler orders in one region: `members`, neighbours in the chain front to
// back, combine their images of `region` into `members[receiver]`'s. With two members, or in
// plain DSRB, every other member sends its image to the receiver (kToReceiver); a group of
// three or more in the hybrid first exchanges pieces of the region among all members, each
// blending one strip of it, and then gathers the strips on the receiver (kDirectSend, the
// grouped direct send of TOD-Tree). A single member is a region that is complete already.
// `last`: after this merge the receiver holds the whole region: it blends the background and
// sends the region to the display.
struct DsrbMerge {
  enum Mode : int { kToReceiver = 0, kDirectSend = 1 };
  struct Member {
    int rank;
    Rect rect;  // its image of the region (inside the region's strip; empty if it rendered nothing there)
    bool operator==(const Member&) const = default;
  };
  int region = 0;
  int receiver = 0;  // index into members
  bool last = false;
  Mode mode = kToReceiver;
  std::vector<Member> members;
  bool operator==(const DsrbMerge&) const = default;
};

// What one scheduler step decides: the merges each rank takes part in (one message per rank,
// sec. 6.2.1: "all the communication to a node from the scheduler is done in one step"), and
// the regions found empty (no rank covers them), which the display fills with the background.
struct DsrbDecision {
  std::map<int, std::vector<DsrbMerge>> merges;  // rank → merges it is a member of
  std::vector<int> empty_regions;
  bool empty() const { return merges.empty() && empty_regions.empty(); }
};

struct DsrbSchedulerOptions {
  // Largest group that merges in one step: 2 is DSRB as published (pairs of neighbours); more
  // is the TOD-Tree hybrid, which merges every run of up to `group` ready neighbours at once.
  int group = 2;
  // Collectors of a chain shorter than r: its last rank, as published, or the rank at position
  // i mod length for region i, which spreads the last merges of short chains over their ranks
  // instead of piling them on the rank behind everything.
  bool spread_collectors = true;
};

// The regions a rank whose image covers `rendered` takes part in: what it must finish before it
// may stop (rendered lies inside the rank's expected rect, so these are chains it is in).
std::vector<int> dsrb_regions_of(const Rect& rendered, const std::vector<Rect>& regions);

class DsrbScheduler {
 public:
  // Algorithm 4. `front_to_back`: the compositing ranks in visibility order; `expected[i]`:
  // the screen rect rank front_to_back[i] may cover (from the k-d tree and the camera);
  // `regions`: the strips, in order. Chains keep the ranks whose expected rect meets the strip;
  // collectors are the i-th rank of region i's chain and every r-th after it, or, where the
  // chain is shorter than r, its last rank (or the one at i mod length: spread_collectors).
  DsrbScheduler(const std::vector<int>& front_to_back, const std::vector<Rect>& expected,
                const std::vector<Rect>& regions, DsrbSchedulerOptions options = {});

  // Algorithm 5. The scheduler takes in messages, then decide() pairs the ranks that are ready.
  // DSRB as published decides after every message; the hybrid takes in every message that has
  // arrived first, so that ranks ready together merge in one group.
  //
  // First contact of `rank`: it has rendered, and `rendered` is the rect it actually covers
  // (inside its expected rect); chains it does not meet drop it.
  void first_contact(int rank, const Rect& rendered);
  // `rank` finished the merges it received for `regions` and is ready there again.
  void ready(int rank, const std::vector<int>& regions);
  // The merges and empty regions the messages taken in since the last call allow.
  DsrbDecision decide();

  bool done() const { return live_ == 0; }
  int regions() const { return static_cast<int>(chains_.size()); }

  // For tests and reports: region `region`'s chain front to back, and its collectors.
  std::vector<int> chain(int region) const;
  std::vector<int> collectors(int region) const;
  bool contacted(int rank) const;
  std::string describe(int region) const;

 private:
  enum class State { kRendering, kReady, kBusy };
  struct Node {
    int front = -1, back = -1;  // neighbours in the chain (ranks), −1 at the ends
    State state = State::kRendering;
    bool collector = false;
    Rect rect;
  };
  struct Chain {
    std::unordered_map<int, Node> nodes;
    int head = -1;  // frontmost rank
    bool erased = false;
  };

  void remove(Chain& c, int rank);
  // `rank` is ready in region `region`: merges it with ready neighbours if it can.
  void try_merge(int region, int rank, DsrbDecision& d);
  Node* find(int region, int rank);
  // A chain of one ready rank, or no rank, is complete.
  void finish_if_complete(int region, DsrbDecision& d);
  void add(DsrbDecision& d, const DsrbMerge& m) const;

  std::vector<Chain> chains_;
  std::vector<Rect> regions_;
  std::unordered_map<int, Rect> expected_;  // by rank; erased at first contact
  struct Pending {
    int region, rank;  // rank −1: only check whether the region is complete
  };
  std::vector<Pending> pending_;
  DsrbSchedulerOptions options_;
  int live_ = 0;  // chains not yet erased
};

}  // namespace scrim::comm
