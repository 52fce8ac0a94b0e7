// DSRB: Dynamically Scheduled Region-Based compositing (Grosset, Knoll, Hansen 2016;
// dissertation ch. 6, Algorithms 4–6), and dsrb-tod, its hybrid with TOD-Tree (ch. 7's future
// work; see docs/dsrb.md for the design and the measurements).
//
// One rank schedules; the others composite. The image is cut into regions (strips of rows of
// what the ranks can cover); each region has a chain of the ranks that may cover it, in
// visibility order (comm/dsrb_scheduler.hpp holds Algorithms 4 and 5). Algorithm 6, on every
// compositing rank, as soon as its own render is done:
//
//   tell the scheduler the rect it rendered (first contact)
//   until every region it covers is finished:
//     wait for the scheduler's message: every merge this rank takes part in, each with its
//       members (neighbours in one chain, front to back), their rects and the receiver
//     a sender sends its image of the region to the receiver (asynchronously) and is done there;
//     the receiver blends what arrives on the right side of its own, in visibility order;
//     in the hybrid, a group of three or more first exchanges pieces among all its members,
//       each blending one strip of the region, then gathers the strips on the receiver;
//     a receiver whose merge was the last of its region blends the background, drops alpha
//       over an opaque background, and sends the region to the display rank; otherwise it
//       tells the scheduler it is ready again.
//
// The display rank posts the receives of every region into the final image before anything
// else (Alg. 4: "create a buffer for final receive"); a region the scheduler finds empty
// arrives as a message of no pixels and is filled with the background there.
//
// Overlap with rendering: start() runs before the render (the display's receives, the
// scheduler's chains from the expected rects); while a colocated scheduler's rank renders,
// progress() serves the scheduler between tiles. No rank polls faster than it must: every wait
// loop yields the core when nothing arrived, which matters when ranks share cores.
#include <sched.h>

#include <chrono>
#include <list>
#include <optional>
#include <thread>

#include "exchange.hpp"
#include "wire.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/fault.hpp"
#include "scrim/base/simulation.hpp"
#include "scrim/base/timer.hpp"
#include "scrim/comm/dsrb_scheduler.hpp"
#include "scrim/comm/request.hpp"
#include "scrim/composite/compositor.hpp"
#include "scrim/image/blend.hpp"

namespace scrim::composite {

namespace {

using comm::DsrbMerge;
using image::Image;

int control_tag(int frame) { return comm::kDsrbControl + frame % 2; }
int exchange_tag(int region, int step) { return comm::kDsrbExchange + 2 * region + step; }
int final_tag(int region, int frame) { return comm::kDsrbFinal + 2 * region + frame % 2; }
int header_tag(int frame) { return comm::kDsrbFinalHeader + frame % 2; }

// Messages to the scheduler: [kind, x0, y0, x1, y1, regions…].
enum Kind : int { kFirstContact = 0, kReady = 1 };

// A decision for one rank, as ints: [merges, then per merge: region, receiver, last, mode,
// members, then per member: rank, x0, y0, x1, y1].
std::vector<int> encode(const std::vector<DsrbMerge>& merges) {
  std::vector<int> out{static_cast<int>(merges.size())};
  for (const DsrbMerge& m : merges) {
    out.insert(out.end(), {m.region, m.receiver, m.last ? 1 : 0, static_cast<int>(m.mode), static_cast<int>(m.members.size())});
    for (const DsrbMerge::Member& mb : m.members) out.insert(out.end(), {mb.rank, mb.rect.x0, mb.rect.y0, mb.rect.x1, mb.rect.y1});
  }
  return out;
}

std::vector<DsrbMerge> decode(const std::vector<int>& in) {
  std::size_t at = 0;
  auto next = [&] {
    if (at >= in.size()) throw InternalError("DSRB: a scheduler message ended early");
    return in[at++];
  };
  std::vector<DsrbMerge> merges(static_cast<std::size_t>(next()));
  for (DsrbMerge& m : merges) {
    m.region = next();
    m.receiver = next();
    m.last = next() != 0;
    m.mode = static_cast<DsrbMerge::Mode>(next());
    m.members.resize(static_cast<std::size_t>(next()));
    for (DsrbMerge::Member& mb : m.members) {
      mb.rank = next();
      mb.rect.x0 = next();
      mb.rect.y0 = next();
      mb.rect.x1 = next();
      mb.rect.y1 = next();
    }
  }
  return merges;
}

// What every rank computes alike from the context.
struct Plan {
  std::vector<Rect> regions;     // strips of rows of what the expected rects cover
  std::vector<int> compositing;  // compositing ranks, front to back
  std::vector<Rect> expected;    // their expected rects, by position in `compositing`
  std::vector<bool> reachable;   // by region: some expected rect meets it
  int scheduler = 0;             // the scheduler's rank
};

// The scheduler, on its rank: takes in messages, decides, sends each rank its merges.
class SchedulerHost {
 public:
  SchedulerHost(const Context& ctx, const Plan& plan, int frame, int group, Stats& stats)
      : ctx_(ctx), frame_(frame), batch_(group > 2), stats_(stats), scheduler_([&] {
          Stopwatch clock;
          comm::DsrbScheduler s(plan.compositing, plan.expected, plan.regions,
                                {.group = group, .spread_collectors = ctx.options.dsrb.collectors == DsrbCollectors::spread});
          stats.figures["scheduler build s"] = clock.seconds();
          return s;
        }()) {}

  // Everything that has arrived; false when nothing had.
  bool poll() {
    bool any = false;
    while (std::optional<comm::Arrival> a = comm::probe(*ctx_.comm, comm::kAnySource, control_tag(frame_))) {
      const std::vector<int> msg = comm::receive_ints(*ctx_.comm, *a);
      fault_point("scheduler", ctx_.comm->rank());
      Stopwatch clock;
      if (msg.size() < 5) throw InternalError(cat("DSRB: a message of ", msg.size(), " ints to the scheduler"));
      if (msg[0] == kFirstContact)
        scheduler_.first_contact(a->source, Rect{msg[1], msg[2], msg[3], msg[4]});
      else
        scheduler_.ready(a->source, std::vector<int>(msg.begin() + 5, msg.end()));
      ++messages_;
      any = true;
      if (!batch_) send(scheduler_.decide());  // as published: one decision per message
      busy_s_ += clock.seconds();
    }
    if (batch_ && any) {  // the hybrid: one decision for everything that had arrived
      Stopwatch clock;
      send(scheduler_.decide());
      busy_s_ += clock.seconds();
    }
    outgoing_.remove_if([](Outgoing& o) { return o.request.test(); });
    return any;
  }

  bool done() const { return scheduler_.done(); }

  void finish() {
    for (Outgoing& o : outgoing_) o.request.wait();
    outgoing_.clear();
    stats_.figures["scheduler messages"] = messages_;
    stats_.figures["scheduler decisions"] = decisions_;
    stats_.figures["scheduler busy s"] = busy_s_;
    stats_.figures["scheduler response s"] = messages_ ? busy_s_ / messages_ : 0;
  }

 private:
  struct Outgoing {
    std::vector<int> data;
    comm::Request request;
  };

  void send(const comm::DsrbDecision& d) {
    if (d.empty()) return;
    ++decisions_;
    for (const auto& [rank, merges] : d.merges) {
      Outgoing& o = outgoing_.emplace_back();
      o.data = encode(merges);
      o.request = comm::Request::send(*ctx_.comm, std::span<const int>(o.data), rank, comm::kDsrbInstruction);
    }
    for (int region : d.empty_regions) {  // an empty rect: the display fills the background
      Outgoing& o = outgoing_.emplace_back();
      o.data = {region, 0, 0, 0, 0, 0};  // region, rect, finished pixels (see finish_region)
      o.request = comm::Request::send(*ctx_.comm, std::span<const int>(o.data), ctx_.display_rank, header_tag(frame_));
    }
  }

  const Context& ctx_;
  int frame_;
  bool batch_;
  Stats& stats_;
  comm::DsrbScheduler scheduler_;
  std::list<Outgoing> outgoing_;
  int messages_ = 0, decisions_ = 0;
  double busy_s_ = 0;
};

// Pauses a wait loop that found nothing to do, so that ranks sharing cores let each other run.
// After a few empty polls it sleeps a little: on a node whose cores the ranks share, a rank
// spinning on its probes would take the core from one that has blending to do. Simulated, the
// pause is simulated time (as long as the sleep would be), not a sleep of the one host thread
// that runs every simulated rank.
void idle(int& empty_polls) {
  if (++empty_polls < 32) {
    if (!sim::available()) sched_yield();
    return;
  }
  const double pause_s = empty_polls < 256 ? 10e-6 : 50e-6;
  if (sim::available())
    sim::compute(pause_s);
  else
    std::this_thread::sleep_for(std::chrono::duration<double>(pause_s));
}

class Dsrb final : public Compositor {
 public:
  explicit Dsrb(bool hybrid) : hybrid_(hybrid) {}

  std::string name() const override { return hybrid_ ? "dsrb-tod" : "dsrb"; }
  bool overlaps_rendering() const override { return true; }

  int reserved_rank(int ranks, const Options& o) const override {
    return o.dsrb.scheduler == DsrbScheduler::dedicated && ranks > 1 ? ranks - 1 : -1;
  }

  void validate(const Context& ctx) const override {
    const Options& o = ctx.options;
    const int reserved = reserved_rank(ctx.size(), o);
    if (reserved >= 0 && !ctx.rects[static_cast<std::size_t>(reserved)].empty())
      throw Error(cat("DSRB's dedicated scheduler runs on rank ", reserved,
                      ", which must hold no image (scrim render and composite-bench leave it out of the "
                      "decomposition); use --scheduler colocated to composite on every rank"));
  }

  std::string parameters(const Context& ctx) const override {
    const Plan plan = make_plan(ctx);
    std::string p = cat("regions=", plan.regions.size(), " scheduler ", name_of(ctx.options.dsrb.scheduler), " (rank ",
                        plan.scheduler, ") collectors ", name_of(ctx.options.dsrb.collectors));
    if (hybrid_) p += cat(" group=", ctx.options.dsrb.group);
    return p;
  }

  void start(const Context& ctx, Stats& stats) override {
    fault_point("start", ctx.comm->rank());
    ++frame_;
    started_ = true;
    plan_ = make_plan(ctx);
    ctx_ = &ctx;
    stats_ = &stats;
    landing_.clear();
    regions_left_ = 0;
    out_ = Image();
    if (ctx.size() == 1) return;
    const comm::Communicator& comm = *ctx.comm;
    if (comm.rank() == ctx.display_rank) prepare_final_image(ctx, stats);
    host_.reset();
    if (comm.rank() == plan_.scheduler) host_.emplace(ctx, plan_, frame_, hybrid_ ? ctx.options.dsrb.group : 2, stats);
  }

  // While this rank renders: the scheduler (when it is here) answers, and the display takes in
  // the regions that are done.
  void progress() override {
    if (host_) host_->poll();
    serve_display();
  }

  Image compose(const Image& mine, const Context& ctx, Stats& stats) override {
    if (ctx.size() == 1) return finish_alone(mine, ctx);
    if (!started_) start(ctx, stats);
    started_ = false;
    Frame f(*this, ctx, mine, stats);
    f.run();
    host_.reset();
    return std::move(out_);
  }

 private:
  // One frame on one rank: Algorithm 6, the display's receives and the scheduler's loop.
  class Frame {
   public:
    Frame(Dsrb& d, const Context& ctx, const Image& mine, Stats& stats)
        : d_(d), ctx_(ctx), comm_(*ctx.comm), mine_(mine), stats_(stats), opaque_(ctx.background.a == 1.0f && !ctx.options.keep_alpha) {}

    void run() {
      const Plan& plan = d_.plan_;
      const int me = comm_.rank();
      const bool compositing = std::find(plan.compositing.begin(), plan.compositing.end(), me) != plan.compositing.end();
      if (compositing) begin();
      TraceScope loop(stats_.trace, "dsrb: compositing");
      int empty_polls = 0;
      double waiting_since = -1;  // trace: since when this rank waits with nothing in flight
      while (true) {
        // Waiting for the scheduler (not for data): the timeline shows it apart.
        if (stats_.trace) {
          const bool waiting = active_ > 0 && arrivals_.empty();
          if (waiting && waiting_since < 0) waiting_since = stats_.trace->now();
          if (!waiting && waiting_since >= 0) {
            stats_.trace->add("dsrb: wait for the scheduler", stats_.trace->category(), waiting_since, stats_.trace->now());
            waiting_since = -1;
          }
        }
        bool progressed = false;
        if (d_.host_) progressed |= d_.host_->poll();
        if (active_ > 0) progressed |= take_instructions();
        progressed |= take_arrivals();
        progressed |= d_.serve_display();
        if (!ready_.empty()) report_ready();
        const bool finished = active_ == 0 && arrivals_.empty() && finals_pending() == 0 && (!d_.host_ || d_.host_->done());
        if (finished) break;
        if (progressed)
          empty_polls = 0;
        else
          idle(empty_polls);
      }
      {
        TraceScope waiting(stats_.trace, "send completion");
        for (Pending& s : sends_) s.request.wait();
        outbox_.wait_all();
        if (d_.host_) d_.host_->finish();
      }
    }

   private:
    // This rank's pixels of one region: in its rendered image until a merge made a new one.
    struct Held {
      const Image* base = nullptr;
      Image* owned = nullptr;  // base, when a merge made it (kept_ holds it)
      Rect rect;
      std::span<const float> floats() const { return piece_floats(*base, rect); }
    };
    // A receive in flight and what to do when it lands.
    struct Arrival {
      IncomingPiece piece;
      comm::Request request;
      std::function<void(Piece)> then;
    };
    struct Pending {
      comm::Request request;
    };
    // An ordered accumulation that is taken exactly once, when complete.
    struct Accumulation {
      Accumulation(const Image& image, const Rect& piece, const Rect& rect, int self, int members, int threads)
          : acc(image, piece, rect, self, members, threads) {}
      bool take_once() {
        if (taken || !acc.complete()) return false;
        taken = true;
        return true;
      }
      OrderedAccumulator acc;
      bool taken = false;
    };

    void begin() {
      const Plan& plan = d_.plan_;
      const int me = comm_.rank();
      const Rect& expected = ctx_.rects[static_cast<std::size_t>(me)];
      const Rect rendered = mine_.rect();
      if (!rendered.empty() && intersect(rendered, expected) != rendered)
        throw Error(cat("DSRB: rank ", me, " rendered ", rendered, ", outside the rect it was expected to cover (", expected,
                        "); the expected rects must hold the rendered ones"));
      held_.resize(plan.regions.size());
      for (int i : comm::dsrb_regions_of(rendered, plan.regions)) {
        held_[static_cast<std::size_t>(i)] = {&mine_, nullptr, intersect(rendered, plan.regions[static_cast<std::size_t>(i)])};
        ++active_;
      }
      bool in_a_chain = false;
      for (const Rect& g : plan.regions) in_a_chain |= !intersect(expected, g).empty();
      if (!in_a_chain) return;  // the scheduler expects nothing from a rank that can cover nothing
      first_contact_ = {kFirstContact, rendered.x0, rendered.y0, rendered.x1, rendered.y1};
      sends_.push_back({comm::Request::send(comm_, std::span<const int>(first_contact_), plan.scheduler, control_tag(d_.frame_))});
    }

    bool take_instructions() {
      std::optional<comm::Arrival> a = comm::probe(comm_, d_.plan_.scheduler, comm::kDsrbInstruction);
      if (!a) return false;
      TraceScope scope(stats_.trace, "dsrb: start merges");
      for (const DsrbMerge& m : decode(comm::receive_ints(comm_, *a))) start_merge(m);
      return true;
    }

    void start_merge(const DsrbMerge& m) {
      const int me = comm_.rank();
      fault_point("merge", me);
      int j = -1;
      for (std::size_t u = 0; u < m.members.size(); ++u)
        if (m.members[u].rank == me) j = static_cast<int>(u);
      if (j < 0 || m.region < 0 || m.region >= static_cast<int>(held_.size()))
        throw InternalError(cat("DSRB: rank ", me, " got a merge of region ", m.region, " it is not a member of"));
      Held& h = held_[static_cast<std::size_t>(m.region)];
      const int m_count = static_cast<int>(m.members.size());
      Rect all;
      for (const DsrbMerge::Member& mb : m.members) all = bounding(all, mb.rect);
      if (m_count == 1) {  // a region that is complete on this rank
        finish_region(m.region);
        return;
      }
      if (m.mode == DsrbMerge::kToReceiver) {
        if (j != m.receiver) {
          outbox_.send(*h.base, h.rect, m.members[static_cast<std::size_t>(m.receiver)].rank, exchange_tag(m.region, 0));
          --active_;
          return;
        }
        if (m_count == 2) {  // a pair: one pass, in place where this rank's own image can hold the result
          const int t = 1 - j;
          receive(m.members[static_cast<std::size_t>(t)].rect, m.members[static_cast<std::size_t>(t)].rank, exchange_tag(m.region, 0),
                  [this, m, t](Piece piece) {
                    pair_blend(m.region, std::move(piece), t == 1);
                    merged(m);
                  });
          return;
        }
        auto acc = std::make_shared<Accumulation>(*h.base, h.rect, all, j, m_count, ctx_.threads);
        auto done = [this, acc, m] {
          if (!acc->take_once()) return;
          adopt(m.region, acc->acc.take());
          merged(m);
        };
        for (int t = 0; t < m_count; ++t) {
          if (t == j) continue;
          receive(m.members[static_cast<std::size_t>(t)].rect, m.members[static_cast<std::size_t>(t)].rank, exchange_tag(m.region, 0),
                  [this, acc, t, done](Piece piece) {
                    acc->acc.arrive(t, std::move(piece), stats_);
                    done();
                  });
        }
        done();
        return;
      }
      // The hybrid's grouped direct send: member t blends strip t of the merged rect.
      const std::vector<Rect> strips = comm::split_rows(all, m_count);
      for (int t = 0; t < m_count; ++t)
        if (t != j) outbox_.send(*h.base, intersect(h.rect, strips[static_cast<std::size_t>(t)]), m.members[static_cast<std::size_t>(t)].rank,
                                 exchange_tag(m.region, 0));
      std::vector<Rect> blended(static_cast<std::size_t>(m_count));  // what member t holds after blending strip t
      for (int t = 0; t < m_count; ++t)
        for (const DsrbMerge::Member& mb : m.members)
          blended[static_cast<std::size_t>(t)] = bounding(blended[static_cast<std::size_t>(t)], intersect(mb.rect, strips[static_cast<std::size_t>(t)]));
      const Rect& strip = strips[static_cast<std::size_t>(j)];
      const bool receiver = j == m.receiver;
      // The receiver gathers every member's blended strip into its new image of the region.
      std::shared_ptr<Image> gathered;
      std::shared_ptr<int> gathering = std::make_shared<int>(m_count);
      if (receiver) {
        Rect result;
        for (const Rect& b : blended) result = bounding(result, b);
        gathered = std::make_shared<Image>(ctx_.width, ctx_.height, result);
      }
      auto gathered_one = [this, gathered, gathering, m](const Piece& part) {
        copy_into(*gathered, part);
        if (--*gathering > 0) return;
        adopt(m.region, std::move(*gathered));
        merged(m);
      };
      const int to = m.members[static_cast<std::size_t>(m.receiver)].rank;
      auto own_strip_done = [this, receiver, to, m, gathered_one](Image part) {
        if (receiver) {
          Piece own;
          own.dense = std::move(part);
          gathered_one(own);
          return;
        }
        if (!part.rect().empty()) {
          kept_.push_back(std::move(part));
          outbox_.send(kept_.back(), kept_.back().rect(), to, exchange_tag(m.region, 1));
        }
        --active_;
      };
      if (blended[static_cast<std::size_t>(j)].empty()) {
        own_strip_done(Image());
      } else {
        auto acc = std::make_shared<Accumulation>(*h.base, intersect(h.rect, strip), blended[static_cast<std::size_t>(j)], j,
                                                  m_count, ctx_.threads);
        auto check = [acc, own_strip_done] {
          if (acc->take_once()) own_strip_done(acc->acc.take());
        };
        for (int t = 0; t < m_count; ++t) {
          if (t == j) continue;
          receive(intersect(m.members[static_cast<std::size_t>(t)].rect, strip), m.members[static_cast<std::size_t>(t)].rank,
                  exchange_tag(m.region, 0), [this, acc, t, check](Piece piece) {
                    acc->acc.arrive(t, std::move(piece), stats_);
                    check();
                  });
        }
        check();
      }
      if (receiver)
        for (int t = 0; t < m_count; ++t)
          if (t != j)
            receive(blended[static_cast<std::size_t>(t)], m.members[static_cast<std::size_t>(t)].rank, exchange_tag(m.region, 1),
                    [gathered_one](Piece part) { gathered_one(part); });
    }

    // This rank's image of `region` and `piece`, its neighbour's (behind it, or in front): the
    // two blended in one pass. In place when this rank's image is its own (a merge made it) and
    // holds the piece's rect — no send reads it any more — else into a new image.
    void pair_blend(int region, Piece arrived, bool behind) {
      TraceScope scope(stats_.trace, "blend");
      Stopwatch clock;
      Held& h = held_[static_cast<std::size_t>(region)];
      if (arrived.empty()) {
      } else if (h.owned && intersect(h.rect, arrived.rect()) == arrived.rect()) {
        if (behind)
          accumulate_under(*h.owned, arrived, ctx_.threads);
        else
          accumulate_in_front(*h.owned, arrived, ctx_.threads);
      } else if (arrived.is_sparse) {
        // A new image over both rects: this rank's part laid out in it, the runs blended into it
        // (cheaper than laying the runs out dense for the one-pass blend below).
        Image both(ctx_.width, ctx_.height, bounding(h.rect, arrived.rect()), Image::Uninitialised{});
        start_from(both, *h.base, h.rect);
        if (behind)
          accumulate_under(both, arrived, ctx_.threads);
        else
          accumulate_in_front(both, arrived, ctx_.threads);
        adopt(region, std::move(both));
      } else {
        // A new image over both rects, in one pass.
        const Image piece = arrived.take_dense();
        adopt(region, behind ? image::over_parts(*h.base, h.rect, piece, piece.rect(), ctx_.threads)
                             : image::over_parts(piece, piece.rect(), *h.base, h.rect, ctx_.threads));
      }
      stats_.blend_seconds += clock.seconds();
    }

    // The receiver's merge is complete: the region's image on this rank is new.
    void merged(const DsrbMerge& m) {
      if (m.last) {
        finish_region(m.region);
        return;
      }
      ready_.push_back(m.region);
    }

    // This rank now holds `image` for `region`; the image it replaces may still be going out.
    void adopt(int region, Image image) {
      kept_.push_back(std::move(image));
      held_[static_cast<std::size_t>(region)] = {&kept_.back(), &kept_.back(), kept_.back().rect()};
    }

    // The last holder of a region: background behind it, alpha dropped over an opaque one. The
    // display first learns the region's rect (a header), then its pixels land in place there.
    void finish_region(int region) {
      TraceScope scope(stats_.trace, "dsrb: background, to display");
      Held& h = held_[static_cast<std::size_t>(region)];
      const image::Rgba bg = ctx_.background;
      Stopwatch clock;
      // With a sparse encoding, a mostly transparent region may travel as the wire's pieces
      // before the background (where that pays: final_runs); the display blends it.
      std::optional<OutgoingPiece> runs;
      if (comm_.rank() != ctx_.display_rank) runs = final_runs(*h.base, h.rect, opaque_ ? 3 : 4, ctx_, stats_);
      std::vector<int>& header =
          headers_.emplace_back(std::vector<int>{region, h.rect.x0, h.rect.y0, h.rect.x1, h.rect.y1, runs ? 1 : 0});
      sends_.push_back({comm::Request::send(comm_, std::span<const int>(header), ctx_.display_rank, header_tag(d_.frame_))});
      std::span<const float> data;
      if (runs) {
        data = final_runs_.emplace_back(std::move(*runs)).words();
        stats_.dense_bytes_sent += int64_t{4} * (opaque_ ? 3 : 4) * h.rect.area() - static_cast<int64_t>(data.size_bytes());
      } else if (opaque_) {  // colour over the background, alpha dropped: a quarter less to send
        finals_out_.emplace_back(static_cast<std::size_t>(3 * h.rect.area()), AlignedBuffer<float>::Pixels{});
        float* o = finals_out_.back().data();
        for (int y = h.rect.y0; y < h.rect.y1; ++y) {
          const float* px = h.base->row(y) + 4 * (h.rect.x0 - h.base->rect().x0);
          for (int x = 0; x < h.rect.width(); ++x, o += 3) {
            const float t = 1 - px[4 * x + 3];
            o[0] = px[4 * x + 0] + t * bg.r;
            o[1] = px[4 * x + 1] + t * bg.g;
            o[2] = px[4 * x + 2] + t * bg.b;
          }
        }
        data = finals_out_.back().span();
      } else if (bg.r == 0 && bg.g == 0 && bg.b == 0 && bg.a == 0) {  // over nothing: as it is
        data = h.floats();
      } else {  // RGBA over the background: in place where the image is this rank's own
        if (!h.owned) adopt(region, image::over_parts(*h.base, h.rect, *h.base, Rect{}, ctx_.threads));
        blend_background(*h.owned, ctx_, stats_);
        data = h.floats();
      }
      stats_.blend_seconds += clock.seconds();
      fault_point("gather", comm_.rank());
      send(data, ctx_.display_rank, final_tag(region, d_.frame_));
      --active_;
    }

    void report_ready() {
      std::vector<int>& msg = ready_messages_.emplace_back(std::vector<int>{kReady, 0, 0, 0, 0});
      msg.insert(msg.end(), ready_.begin(), ready_.end());
      ready_.clear();
      sends_.push_back({comm::Request::send(comm_, std::span<const int>(msg), d_.plan_.scheduler, control_tag(d_.frame_))});
    }

    void send(std::span<const float> data, int to, int tag) {
      if (data.empty()) return;
      sends_.push_back({comm::Request::send(comm_, data, to, tag)});
      stats_.bytes_sent += static_cast<int64_t>(data.size_bytes());
      stats_.dense_bytes_sent += static_cast<int64_t>(data.size_bytes());  // final regions travel as they are
      ++stats_.messages_sent;
    }

    // A piece of `rect` from `from`; `then` gets it when it lands (an empty image at once when
    // the rect is empty: the member sends nothing).
    void receive(const Rect& rect, int from, int tag, std::function<void(Piece)> then) {
      if (rect.empty()) {
        then(Piece());
        return;
      }
      Arrival& a = arrivals_.emplace_back();
      a.piece = IncomingPiece(ctx_, rect);
      a.request = a.piece.receive(from, tag, ctx_, stats_);
      a.then = std::move(then);
    }

    bool take_arrivals() {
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
        a.then(a.piece.take(stats_));  // may add arrivals (at the end: the iteration sees them next time)
        any = true;
      }
      return any;
    }

    int finals_pending() const { return comm_.rank() == ctx_.display_rank ? d_.regions_left_ : 0; }

    Dsrb& d_;
    const Context& ctx_;
    const comm::Communicator& comm_;
    const Image& mine_;
    Stats& stats_;
    const bool opaque_;
    int active_ = 0;  // regions this rank has yet to finish
    std::vector<Held> held_;
    std::list<Image> kept_;  // merged images and blended strips, alive until their sends are done
    std::list<AlignedBuffer<float>> finals_out_;
    std::list<OutgoingPiece> final_runs_;  // final regions sent as runs, alive until sent
    std::list<std::vector<int>> ready_messages_, headers_;
    std::vector<int> first_contact_;
    std::vector<int> ready_;  // regions whose merge completed since the last report
    std::list<Arrival> arrivals_;
    std::vector<Pending> sends_;
    Outbox outbox_{ctx_, stats_};  // pieces of images, in the wire encoding
  };

  // A region's pixels on their way into the display's final image.
  // A final region in flight to the display: finished pixels landing in place (type), or the
  // wire's pieces of the blend buffer before the background (piece), blended over it on arrival.
  struct Landing {
    std::optional<comm::Datatype> type;
    comm::Request request;
    std::optional<IncomingPiece> piece;
  };

  Plan make_plan(const Context& ctx) const {
    Plan plan;
    const int reserved = reserved_rank(ctx.size(), ctx.options);
    Rect all;
    for (int r : ctx.order) {
      if (r == reserved) continue;
      plan.compositing.push_back(r);
      plan.expected.push_back(ctx.rects[static_cast<std::size_t>(r)]);
      all = bounding(all, plan.expected.back());
    }
    // Regions cut what the ranks can cover (not the screen), at most one row each.
    plan.regions = comm::split_rows(all, std::max(1, std::min(ctx.options.dsrb.regions, std::max(1, all.height()))));
    for (const Rect& g : plan.regions) {
      bool reached = false;
      for (const Rect& e : plan.expected) reached |= !intersect(e, g).empty();
      plan.reachable.push_back(reached);
    }
    if (reserved >= 0) {
      plan.scheduler = reserved;
    } else {
      // Colocated: on the rank expected to cover the least, which is likely to render first.
      int best = 0;
      for (std::size_t u = 1; u < plan.compositing.size(); ++u)
        if (plan.expected[u].area() < plan.expected[static_cast<std::size_t>(best)].area()) best = static_cast<int>(u);
      plan.scheduler = plan.compositing.empty() ? 0 : plan.compositing[static_cast<std::size_t>(best)];
    }
    return plan;
  }

  // The display: each region's header names its rect; its pixels are then received in place
  // and the rest of its strip is background. False when nothing happened.
  bool serve_display() {
    if (!ctx_ || ctx_->comm->rank() != ctx_->display_rank || ctx_->size() == 1) return false;
    const comm::Communicator& comm = *ctx_->comm;
    bool any = false;
    while (std::optional<comm::Arrival> a = comm::probe(comm, comm::kAnySource, header_tag(frame_))) {
      const std::vector<int> h = comm::receive_ints(comm, *a);
      if (h.size() != 6) throw InternalError(cat("DSRB: a region header of ", h.size(), " ints"));
      land_region(h[0], Rect{h[1], h[2], h[3], h[4]}, h[5] == 1, a->source, *stats_);
      any = true;
    }
    for (auto it = landing_.begin(); it != landing_.end();) {
      int64_t words = 0;
      if (!it->request.test(it->piece ? &words : nullptr)) {
        ++it;
        continue;
      }
      if (it->piece) {  // over the background, which the region's rect already holds
        it->piece->arrived(words);
        const Piece piece = it->piece->take(*stats_);
        Stopwatch clock;
        accumulate_in_front(out_, piece, ctx_->threads);
        stats_->blend_seconds += clock.seconds();
      }
      it = landing_.erase(it);
      --regions_left_;
      any = true;
    }
    return any;
  }

  // The display's final image is the receive buffer: every region lands in place, as RGB over
  // an opaque background or RGBA. What no rank can reach is background from the start.
  void prepare_final_image(const Context& ctx, Stats& stats) {
    TraceScope scope(stats.trace, "dsrb: final image");
    out_ = Image(ctx.width, ctx.height, Rect{0, 0, ctx.width, ctx.height}, Image::Uninitialised{});
    std::vector<Rect> reachable;  // (RGB lands where alpha must already be the background's 1)
    if (!opaque(ctx))
      for (std::size_t i = 0; i < plan_.regions.size(); ++i)
        if (plan_.reachable[i]) reachable.push_back(plan_.regions[i]);
    fill_uncovered(out_, reachable, ctx.background);
    regions_left_ = static_cast<int>(std::count(plan_.reachable.begin(), plan_.reachable.end(), true));
  }

  // Region `region`'s header arrived from `from`: its rect's pixels are received in place, the
  // rest of its strip is the background.
  void land_region(int region, const Rect& rect, bool runs, int from, Stats& stats) {
    if (region < 0 || region >= static_cast<int>(plan_.regions.size()))
      throw InternalError(cat("DSRB: a header for region ", region));
    const Rect& strip = plan_.regions[static_cast<std::size_t>(region)];
    const bool rgb = opaque(*ctx_);
    if (!rgb) {  // RGBA: background where the region's rect does not reach (and inside it, under runs)
      for (int y = strip.y0; y < strip.y1; ++y) {
        float* row = out_.row(y);
        const bool in = !rect.empty() && y >= rect.y0 && y < rect.y1;
        const int x0 = in && !runs ? rect.x0 : strip.x1, x1 = in && !runs ? rect.x1 : strip.x1;
        fill_pixels(row + 4 * strip.x0, x0 - strip.x0, ctx_->background);
        fill_pixels(row + 4 * x1, strip.x1 - x1, ctx_->background);
      }
    }
    if (rect.empty()) {
      --regions_left_;
      return;
    }
    if (runs) {
      Landing& l = landing_.emplace_back();
      l.piece.emplace(*ctx_, rect);
      l.request = l.piece->receive(from, final_tag(region, frame_), *ctx_, stats);
      return;
    }
    const int channels = rgb ? 3 : 4;
    Landing& l = landing_.emplace_back();
    l.type.emplace(comm::Datatype::pixels_in_rows(rect.height(), rect.width(), channels, int64_t{4} * out_.width()));
    l.request = comm::Request::receive(*ctx_->comm, out_.row(rect.y0) + 4 * rect.x0, *l.type, from, final_tag(region, frame_));
    stats.bytes_received += int64_t{4} * channels * rect.area();
    ++stats.messages_received;
  }

  static void fill_pixels(float* at, int pixels, image::Rgba v) {
    for (int x = 0; x < pixels; ++x, at += 4) {
      at[0] = v.r;
      at[1] = v.g;
      at[2] = v.b;
      at[3] = v.a;
    }
  }

  static bool opaque(const Context& ctx) { return ctx.background.a == 1.0f && !ctx.options.keep_alpha; }

  bool hybrid_;
  int frame_ = 0;
  bool started_ = false;
  Plan plan_;
  std::optional<SchedulerHost> host_;
  const Context* ctx_ = nullptr;
  Stats* stats_ = nullptr;  // the frame's (start() and compose() get the same)
  std::list<Landing> landing_;
  int regions_left_ = 0;  // display: regions not yet complete in out_
  Image out_;
};

}  // namespace

std::unique_ptr<Compositor> make_dsrb() { return std::make_unique<Dsrb>(false); }
std::unique_ptr<Compositor> make_dsrb_tod() { return std::make_unique<Dsrb>(true); }

}  // namespace scrim::composite
