#include "dsrb_rank.hpp"

#include <algorithm>

#include "dsrb_messages.hpp"
#include "exchange.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/fault.hpp"
#include "scrim/base/timer.hpp"
#include "scrim/image/blend.hpp"

namespace scrim::composite::dsrb {

using comm::DsrbMerge;
using image::Image;

namespace {

// Alg. 6, "else receive image; blend with image on node": the receiver of a pair takes its
// neighbour's image of the region and blends it on the side it lies, in one pass — in place
// where this rank's image is its own (a merge made it) and holds the piece's rect, else into a
// new image over both rects.
class PairMerge final : public PendingMerge {
 public:
  PairMerge(CompositingRank& rank, const DsrbMerge& m, int self) : rank_(rank), m_(m), behind_(self == 0) {}

  void arrived(int, int, Piece piece) override {
    blend(std::move(piece));
    rank_.merge_complete(m_);
  }

 private:
  void blend(Piece arrived) {
    const Context& ctx = rank_.ctx();
    TraceScope scope(rank_.stats().trace, "blend");
    Stopwatch clock;
    CompositingRank::RegionImage& h = rank_.held(m_.region);
    if (arrived.empty()) {
    } else if (h.owned && intersect(h.rect, arrived.rect()) == arrived.rect()) {
      if (behind_)
        accumulate_under(*h.owned, arrived, ctx.threads);
      else
        accumulate_in_front(*h.owned, arrived, ctx.threads);
    } else if (arrived.is_sparse) {
      // This rank's part laid out in a new image over both rects, the runs blended into it
      // (cheaper than laying the runs out dense for the one-pass blend below).
      Image both(ctx.width, ctx.height, bounding(h.rect, arrived.rect()), Image::Uninitialised{});
      start_from(both, *h.base, h.rect);
      if (behind_)
        accumulate_under(both, arrived, ctx.threads);
      else
        accumulate_in_front(both, arrived, ctx.threads);
      rank_.adopt(m_.region, std::move(both));
    } else {
      const Image piece = arrived.take_dense();
      rank_.adopt(m_.region, behind_ ? image::over_parts(*h.base, h.rect, piece, piece.rect(), ctx.threads)
                                     : image::over_parts(piece, piece.rect(), *h.base, h.rect, ctx.threads));
    }
    rank_.stats().blend_seconds += clock.seconds();
  }

  CompositingRank& rank_;
  const DsrbMerge m_;
  const bool behind_;  // the neighbour's image lies behind this rank's
};

}  // namespace

CompositingRank::CompositingRank(const Context& ctx, const Plan& plan, int frame, const Image& mine, Stats& stats)
    : ctx_(ctx),
      plan_(plan),
      frame_(frame),
      comm_(*ctx.comm),
      mine_(mine),
      stats_(stats),
      opaque_(ctx.background.a == 1.0f && !ctx.options.keep_alpha),
      outbox_(ctx, stats) {}

void CompositingRank::begin() {
  const int me = comm_.rank();
  const Rect& expected = ctx_.rects[static_cast<std::size_t>(me)];
  const Rect rendered = mine_.rect();
  if (!rendered.empty() && intersect(rendered, expected) != rendered)
    throw Error(cat("DSRB: rank ", me, " rendered ", rendered, ", outside the rect it was expected to cover (", expected,
                    "); the expected rects must hold the rendered ones"));
  // "Count the number of active regions covered by the image."
  held_.resize(plan_.regions.size());
  for (int i : comm::dsrb_regions_of(rendered, plan_.regions)) {
    held_[static_cast<std::size_t>(i)] = {&mine_, nullptr, intersect(rendered, plan_.regions[static_cast<std::size_t>(i)])};
    ++active_;
  }
  bool in_a_chain = false;
  for (const Rect& g : plan_.regions) in_a_chain |= !intersect(expected, g).empty();
  if (!in_a_chain) return;  // the scheduler expects nothing from a rank that can cover nothing
  // "If first time then send extents to the scheduler."
  const std::vector<int>& msg = messages_.emplace_back(encode(Report{Report::kFirstContact, rendered, {}}));
  sends_.push_back(comm::Request::send(comm_, std::span<const int>(msg), plan_.scheduler, control_tag(frame_)));
}

bool CompositingRank::step() {
  bool progressed = false;
  if (active_ > 0) progressed |= take_instructions();
  progressed |= take_arrivals();
  if (!ready_.empty()) report_ready();
  return progressed;
}

void CompositingRank::finish() {
  comm::wait_all(sends_);
  outbox_.wait_all();
}

// "Wait for scheduler to respond": every merge this rank takes part in, in one message.
bool CompositingRank::take_instructions() {
  std::optional<comm::Arrival> a = comm::probe(comm_, plan_.scheduler, comm::kDsrbInstruction);
  if (!a) return false;
  TraceScope scope(stats_.trace, "dsrb: start merges");
  for (const DsrbMerge& m : decode_merges(comm::receive_ints(comm_, *a))) start_merge(m);
  return true;
}

// "For each process to communicate with do …"
void CompositingRank::start_merge(const DsrbMerge& m) {
  const int me = comm_.rank();
  fault_point("merge", me);
  const auto it = std::find_if(m.members.begin(), m.members.end(), [&](const DsrbMerge::Member& mb) { return mb.rank == me; });
  if (it == m.members.end() || m.region < 0 || m.region >= static_cast<int>(held_.size()))
    throw InternalError(cat("DSRB: rank ", me, " got a merge of region ", m.region, " it is not a member of"));
  const int self = static_cast<int>(it - m.members.begin());
  if (m.members.size() == 1) return finish_region(m.region);  // "only one process in chain: send data to root"
  if (m.mode == DsrbMerge::kDirectSend) {                   // the hybrid (dsrb_tod.cpp)
    merges_.push_back(start_grouped_direct_send(*this, m, self));
    return;
  }
  if (m.members.size() != 2) throw InternalError(cat("DSRB: a merge of ", m.members.size(), " ranks that is not grouped"));
  if (self != m.receiver) return send_to_neighbor(m, self);  // "if send then async send to neighbor"
  // "Else receive image."
  const int other = 1 - self;
  PendingMerge& pair = *merges_.emplace_back(std::make_unique<PairMerge>(*this, m, self));
  receive(m.members[static_cast<std::size_t>(other)].rect, m.members[static_cast<std::size_t>(other)].rank,
          exchange_tag(m.region, 0), pair, 0, other);
}

// "If send then async send to neighbor; countActiveRegions −= 1."
void CompositingRank::send_to_neighbor(const DsrbMerge& m, int) {
  const RegionImage& h = held(m.region);
  send_piece(*h.base, h.rect, m.members[static_cast<std::size_t>(m.receiver)].rank, exchange_tag(m.region, 0));
  leave_region();
}

void CompositingRank::merge_complete(const DsrbMerge& m) {
  if (m.last) return finish_region(m.region);
  ready_.push_back(m.region);
}

// Alg. 6, "if last round": the region's last holder blends the background behind it, drops
// alpha over an opaque one, and sends the region to the display — first its rect (a header),
// then its pixels, which land in place there. Under a sparse encoding a mostly transparent
// region may travel instead as the wire's pieces before the background (where that pays:
// final_runs), blended over it on the display.
void CompositingRank::finish_region(int region) {
  TraceScope scope(stats_.trace, "dsrb: background, to display");
  RegionImage& h = held(region);
  const int channels = opaque_ ? 3 : 4;
  Stopwatch clock;
  std::optional<OutgoingPiece> runs;
  if (comm_.rank() != ctx_.display_rank) runs = final_runs(*h.base, h.rect, channels, ctx_, stats_);
  const std::vector<int>& header = messages_.emplace_back(encode(RegionHeader{region, h.rect, runs.has_value()}));
  sends_.push_back(comm::Request::send(comm_, std::span<const int>(header), ctx_.display_rank, header_tag(frame_)));
  std::span<const float> data;
  if (runs) {
    data = final_runs_.emplace_back(std::move(*runs)).words();
    stats_.dense_bytes_sent += int64_t{4} * channels * h.rect.area() - static_cast<int64_t>(data.size_bytes());
  } else if (opaque_) {  // colour over the background, alpha dropped: a quarter less to send
    AlignedBuffer<float>& rgb = finals_out_.emplace_back(static_cast<std::size_t>(3 * h.rect.area()), AlignedBuffer<float>::Pixels{});
    if (!h.rect.empty()) image::strip_alpha(h.floats().data(), rgb.data(), h.rect.area(), ctx_.background, ctx_.threads);
    data = rgb.span();
  } else if (ctx_.background.r == 0 && ctx_.background.g == 0 && ctx_.background.b == 0 && ctx_.background.a == 0) {
    data = h.floats();  // over nothing: as it is
  } else {  // RGBA over the background: in place where the image is this rank's own
    if (!h.owned) adopt(region, image::over_parts(*h.base, h.rect, *h.base, Rect{}, ctx_.threads));
    blend_background(*h.owned, ctx_, stats_);
    data = h.floats();
  }
  stats_.blend_seconds += clock.seconds();
  fault_point("gather", comm_.rank());
  send(data, ctx_.display_rank, final_tag(region, frame_));
  leave_region();
}

// "Tell scheduler that it is ready."
void CompositingRank::report_ready() {
  const std::vector<int>& msg = messages_.emplace_back(encode(Report{Report::kReady, Rect{}, ready_}));
  ready_.clear();
  sends_.push_back(comm::Request::send(comm_, std::span<const int>(msg), plan_.scheduler, control_tag(frame_)));
}

void CompositingRank::send(std::span<const float> data, int to, int tag) {
  if (data.empty()) return;
  sends_.push_back(comm::Request::send(comm_, data, to, tag));
  stats_.bytes_sent += static_cast<int64_t>(data.size_bytes());
  stats_.dense_bytes_sent += static_cast<int64_t>(data.size_bytes());  // final regions travel as they are
  ++stats_.messages_sent;
}

const Image& CompositingRank::keep(Image image) { return owned_images_.emplace_back(std::move(image)); }

void CompositingRank::adopt(int region, Image image) {
  Image& kept = owned_images_.emplace_back(std::move(image));
  held_[static_cast<std::size_t>(region)] = {&kept, &kept, kept.rect()};
}

void CompositingRank::receive(const Rect& rect, int from, int tag, PendingMerge& merge, int step, int member) {
  if (rect.empty()) return merge.arrived(step, member, Piece());
  Arrival& a = arrivals_.emplace_back();
  a.piece = IncomingPiece(ctx_, rect);
  a.request = a.piece.receive(from, tag, ctx_, stats_);
  a.merge = &merge;
  a.step = step;
  a.member = member;
}

bool CompositingRank::take_arrivals() {
  bool any = false;
  for (auto it = arrivals_.begin(); it != arrivals_.end();) {
    int64_t words = 0;
    if (!it->request.test(&words)) {
      ++it;
      continue;
    }
    Arrival a = std::move(*it);
    it = arrivals_.erase(it);
    a.piece.arrived(words);
    a.merge->arrived(a.step, a.member, a.piece.take(stats_));  // may add arrivals: at the end, seen next time
    any = true;
  }
  return any;
}

}  // namespace scrim::composite::dsrb
