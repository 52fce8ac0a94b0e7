// dsrb-tod, DSRB whose runs of ready neighbours merge by TOD-Tree's grouped direct send (ch. 7's
// hybrid; docs/dsrb.md). Its scheduler (comm/dsrb_scheduler, group > 2) decides once for every
// report that has arrived, so that neighbours ready together merge as one group of up to
// `--group` ranks instead of pair after pair. The group's merge, on every member:
//
//   cut the union of the members' rects into one strip per member;
//   send every other member the part of this rank's image inside its strip;
//   blend the parts of this rank's strip as they arrive, in visibility order (OrderedAccumulator);
//   send the blended strip to the receiver — which gathers every member's strip into its new
//   image of the region and then goes on as after any merge (ready again, or the region's last
//   holder).
#include <algorithm>
#include <optional>

#include "dsrb_messages.hpp"
#include "dsrb_rank.hpp"
#include "exchange.hpp"
#include "scrim/comm/schedule.hpp"
#include "scrim/composite/compositor.hpp"

namespace scrim::composite {

namespace dsrb {

namespace {

using comm::DsrbMerge;
using image::Image;

class GroupedMerge final : public PendingMerge {
 public:
  GroupedMerge(CompositingRank& rank, const DsrbMerge& m, int self) : rank_(rank), m_(m), self_(self) {
    const int n = static_cast<int>(m.members.size());
    Rect all;
    for (const DsrbMerge::Member& mb : m.members) all = bounding(all, mb.rect);
    strips_ = comm::split_rows(all, n);
    blended_.resize(static_cast<std::size_t>(n));  // what member t holds after blending strip t
    for (int t = 0; t < n; ++t)
      for (const DsrbMerge::Member& mb : m.members) blended_[at(t)] = bounding(blended_[at(t)], intersect(mb.rect, strips_[at(t)]));
  }

  void start() {
    const int n = static_cast<int>(m_.members.size());
    const CompositingRank::RegionImage& h = rank_.held(m_.region);
    for (int t = 0; t < n; ++t)
      if (t != self_) rank_.send_piece(*h.base, intersect(h.rect, strips_[at(t)]), rank_at(t), exchange_tag(m_.region, 0));
    if (self_ == m_.receiver) {
      Rect result;
      for (const Rect& b : blended_) result = bounding(result, b);
      gathered_.emplace(rank_.ctx().width, rank_.ctx().height, result);
      gathering_ = n;
    }
    const Rect& strip = strips_[at(self_)];
    if (blended_[at(self_)].empty()) {
      strip_blended(Image());
    } else {
      accumulated_.emplace(*h.base, intersect(h.rect, strip), blended_[at(self_)], self_, n, rank_.ctx().threads);
      for (int t = 0; t < n; ++t)
        if (t != self_)
          rank_.receive(intersect(m_.members[at(t)].rect, strip), rank_at(t), exchange_tag(m_.region, 0), *this, 0, t);
    }
    if (self_ == m_.receiver)
      for (int t = 0; t < n; ++t)
        if (t != self_) rank_.receive(blended_[at(t)], rank_at(t), exchange_tag(m_.region, 1), *this, 1, t);
  }

  void arrived(int step, int member, Piece piece) override {
    if (step == 1) return gather(piece);
    accumulated_->arrive(member, std::move(piece), rank_.stats());
    if (accumulated_->complete() && !strip_done_) strip_blended(accumulated_->take());
  }

 private:
  // This rank's strip is blended: into the receiver's new image, or sent there.
  void strip_blended(Image part) {
    strip_done_ = true;
    if (self_ == m_.receiver) {
      Piece own;
      own.dense = std::move(part);
      return gather(own);
    }
    if (!part.rect().empty()) {
      const Image& kept = rank_.keep(std::move(part));
      rank_.send_piece(kept, kept.rect(), rank_at(m_.receiver), exchange_tag(m_.region, 1));
    }
    rank_.leave_region();
  }

  // The receiver: one member's blended strip in place; once all are, the region's new image.
  void gather(const Piece& part) {
    copy_into(*gathered_, part);
    if (--gathering_ > 0) return;
    rank_.adopt(m_.region, std::move(*gathered_));
    rank_.merge_complete(m_);
  }

  static std::size_t at(int t) { return static_cast<std::size_t>(t); }
  int rank_at(int t) const { return m_.members[at(t)].rank; }

  CompositingRank& rank_;
  const DsrbMerge m_;
  const int self_;
  std::vector<Rect> strips_, blended_;
  std::optional<OrderedAccumulator> accumulated_;  // this rank's strip, as the members' parts land
  bool strip_done_ = false;
  std::optional<Image> gathered_;  // the receiver's new image of the region
  int gathering_ = 0;              // strips it still waits for
};

}  // namespace

std::unique_ptr<PendingMerge> start_grouped_direct_send(CompositingRank& rank, const DsrbMerge& m, int self) {
  auto merge = std::make_unique<GroupedMerge>(rank, m, self);
  merge->start();
  return merge;
}

}  // namespace dsrb

std::unique_ptr<Compositor> make_dsrb_of(bool hybrid);
std::unique_ptr<Compositor> make_dsrb_tod() { return make_dsrb_of(true); }

}  // namespace scrim::composite
