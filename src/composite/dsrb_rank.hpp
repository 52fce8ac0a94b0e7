// Algorithm 6 on a compositing rank of DSRB (composite-internal; dsrb.cpp): report to the
// scheduler, take the merges it answers with, send or receive and blend, report ready again,
// until every region this rank covers is finished. Each merge kind is a function (or, where it
// waits for pieces, a PendingMerge) named after its line of Alg. 6; the hybrid's grouped direct
// send is in dsrb_tod.cpp.
#pragma once

#include <list>
#include <memory>
#include <vector>

#include "dsrb_plan.hpp"
#include "exchange.hpp"
#include "wire.hpp"
#include "scrim/comm/dsrb_scheduler.hpp"
#include "scrim/comm/request.hpp"
#include "scrim/composite/compositor.hpp"

namespace scrim::composite::dsrb {

// A merge this rank waits in for pieces of its members' images: told of each as it lands.
class PendingMerge {
 public:
  virtual ~PendingMerge() = default;
  // Member `member`'s piece (an empty one when it has nothing to send) arrived at `step` (0: the
  // members' images; 1: the hybrid's blended strips, gathered on the receiver).
  virtual void arrived(int step, int member, Piece piece) = 0;
};

class CompositingRank {
 public:
  CompositingRank(const Context& ctx, const Plan& plan, int frame, const image::Image& mine, Stats& stats);
  CompositingRank(const CompositingRank&) = delete;
  CompositingRank& operator=(const CompositingRank&) = delete;

  // Alg. 6's first lines: the regions this rank's image covers, its extents to the scheduler.
  void begin();
  // One pass of the loop: the scheduler's instructions, the pieces that landed, the ready
  // report. False when nothing happened.
  bool step();
  // No region left to finish and nothing in flight ("if no active regions left then exit loop").
  bool done() const { return active_ == 0 && arrivals_.empty(); }
  // Waiting for the scheduler, not for pieces (for the timeline).
  bool waiting_for_scheduler() const { return active_ > 0 && arrivals_.empty(); }
  // Waits for every send of the frame to complete.
  void finish();

  // What the merges use.
  //
  // This rank's image of `region`: a rect of its rendered image until a merge made a new one.
  struct RegionImage {
    const image::Image* base = nullptr;
    image::Image* owned = nullptr;  // base, when a merge made it: this rank's own to blend into
    Rect rect;
    std::span<const float> floats() const { return piece_floats(*base, rect); }
  };
  RegionImage& held(int region) { return held_[static_cast<std::size_t>(region)]; }
  const Context& ctx() const { return ctx_; }
  Stats& stats() { return stats_; }
  // Sends the part of `image` inside `rect` (it must stay alive until finish(): held images and
  // kept ones do).
  void send_piece(const image::Image& image, const Rect& rect, int to, int tag) { outbox_.send(image, rect, to, tag); }
  // Keeps `image` alive until the frame's sends are done.
  const image::Image& keep(image::Image image);
  // Posts a receive of `rect` from rank `from`; `merge` is told when it lands (at once, with an
  // empty piece, when the rect is empty: the member sends nothing).
  void receive(const Rect& rect, int from, int tag, PendingMerge& merge, int step, int member);
  // This rank now holds `image` for `region`; the image it replaces may still be going out.
  void adopt(int region, image::Image image);
  // This rank's part in a region ends: it sent its image there.
  void leave_region() { --active_; }
  // The receiver's merge is complete: finish the region if it was the last, else report ready.
  void merge_complete(const comm::DsrbMerge& m);

 private:
  void start_merge(const comm::DsrbMerge& m);
  void send_to_neighbor(const comm::DsrbMerge& m, int self);
  void finish_region(int region);
  void report_ready();
  bool take_instructions();
  bool take_arrivals();
  void send(std::span<const float> data, int to, int tag);

  // A receive in flight and the merge it is for.
  struct Arrival {
    IncomingPiece piece;
    comm::Request request;
    PendingMerge* merge;
    int step, member;
  };

  const Context& ctx_;
  const Plan& plan_;
  const int frame_;
  const comm::Communicator& comm_;
  const image::Image& mine_;
  Stats& stats_;
  const bool opaque_;
  int active_ = 0;  // regions this rank has yet to finish ("countActiveRegions")
  std::vector<RegionImage> held_;
  std::list<image::Image> owned_images_;  // what merges made (and blended strips): alive until the frame's sends are done
  std::list<std::unique_ptr<PendingMerge>> merges_;  // alive for the frame: arrivals point to them
  std::list<AlignedBuffer<float>> finals_out_;
  std::list<OutgoingPiece> final_runs_;  // final regions sent as runs, alive until sent
  std::list<std::vector<int>> messages_;  // reports and headers, alive until sent
  std::vector<int> ready_;  // regions whose merge completed since the last report
  std::list<Arrival> arrivals_;
  std::vector<comm::Request> sends_;
  Outbox outbox_;  // pieces of images, in the wire encoding
};

// The hybrid's merge (dsrb_tod.cpp): `m.members` exchange pieces of the region by TOD-Tree's
// grouped direct send, each blending one strip, and the strips are gathered on the receiver.
std::unique_ptr<PendingMerge> start_grouped_direct_send(CompositingRank& rank, const comm::DsrbMerge& m, int self);

}  // namespace scrim::composite::dsrb
