// DSRB: Dynamically Scheduled Region-Based compositing (Grosset, Knoll, Hansen 2016;
// dissertation ch. 6, Algorithms 4–6). Ordered, any P, sparse, and overlapped with rendering.
//
// One rank schedules; the others composite. The image is cut into regions (strips of rows of
// what the ranks can cover); each region has a chain of the ranks that may cover it, in
// visibility order. Ready neighbours in a chain merge, so that every blend combines images
// contiguous in visibility order, and a region is done when its chain is down to one rank.
//
//   Algorithm 4, initialise the scheduler   comm/dsrb_scheduler (the chains; no MPI), on the
//                                            scheduler's rank at start(); the display's final
//                                            image as the receive buffer (dsrb_display)
//   Algorithm 5, the scheduler               dsrb_scheduler_rank: reports in, merges out
//   Algorithm 6, the compositor              dsrb_rank: on every compositing rank, from the
//                                            moment its own render ends
//   the messages between them                dsrb_messages
//   the hybrid's grouped direct send         dsrb_tod.cpp (dsrb-tod)
//
// Where this departs from the published boxes:
//   - Collectors: a chain with fewer members than regions collects on its last member, as the
//     prose of sec. 6.2 says; Alg. 4's box has the test the other way round. By default a short
//     chain collects region i on member i mod its length instead (--collectors spread), which
//     spreads the last merges of short chains over their ranks (docs/dsrb.md).
//   - A finished region goes to the display as a header and its rect, not into a receive of the
//     whole strip posted in advance: regions cut from what ranks cover rarely fill their strips.
//   - The scheduler may run on a compositing rank (--scheduler colocated), served between the
//     render's tiles (progress()) and from the compositing loop.
//
// Overlap with rendering: start() runs before the render (the display's receive buffer, the
// scheduler's chains from the expected rects); compose() the moment this rank's render ends.
// No rank polls faster than it must: every wait loop yields the core when nothing arrived, which
// matters when ranks share cores.
#include <algorithm>
#include <optional>

#include "dsrb_display.hpp"
#include "dsrb_plan.hpp"
#include "dsrb_rank.hpp"
#include "dsrb_scheduler_rank.hpp"
#include "exchange.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/fault.hpp"
#include "scrim/comm/request.hpp"
#include "scrim/composite/compositor.hpp"

namespace scrim::composite {

namespace {

using image::Image;

class Dsrb final : public Compositor {
 public:
  explicit Dsrb(bool hybrid) : hybrid_(hybrid) {}

  std::string name() const override { return hybrid_ ? "dsrb-tod" : "dsrb"; }
  bool overlaps_rendering() const override { return true; }
  int reserved_rank(int ranks, const Options& o) const override { return dsrb::reserved_rank(ranks, o); }

  void validate(const Context& ctx) const override {
    const int reserved = reserved_rank(ctx.size(), ctx.options);
    if (reserved >= 0 && !ctx.rects[static_cast<std::size_t>(reserved)].empty())
      throw Error(cat("DSRB's dedicated scheduler runs on rank ", reserved,
                      ", which must hold no image (scrim render and composite-bench leave it out of the "
                      "decomposition); use --scheduler colocated to composite on every rank"));
  }

  std::string parameters(const Context& ctx) const override {
    const dsrb::Plan plan = dsrb::make_plan(ctx);
    std::string p = cat("regions=", plan.regions.size(), " scheduler ", name_of(ctx.options.dsrb.scheduler), " (rank ",
                        plan.scheduler, ") collectors ", name_of(ctx.options.dsrb.collectors));
    if (hybrid_) p += cat(" group=", ctx.options.dsrb.group);
    return p;
  }

  // Before the render: Algorithm 4 on the scheduler's rank, the final image on the display's.
  void start(const Context& ctx, Stats& stats) override {
    fault_point("start", ctx.comm->rank());
    ++frame_;
    started_ = true;
    plan_ = dsrb::make_plan(ctx);
    scheduler_.reset();
    display_.reset();
    if (ctx.size() == 1) return;
    const int me = ctx.comm->rank();
    if (me == ctx.display_rank) display_.emplace(ctx, plan_, frame_, stats);
    if (me == plan_.scheduler) scheduler_.emplace(ctx, plan_, frame_, hybrid_ ? ctx.options.dsrb.group : 2, stats);
  }

  // While this rank renders: the scheduler (when it is here) answers, the display takes in the
  // regions that are done.
  void progress() override {
    if (scheduler_) scheduler_->poll();
    if (display_) display_->serve();
  }

  // The moment this rank's render ends: Algorithm 6, with the scheduler and the display served
  // from the same loop.
  Image compose(const Image& mine, const Context& ctx, Stats& stats) override {
    if (ctx.size() == 1) return final_image(mine, ctx);
    if (!started_) start(ctx, stats);
    started_ = false;
    dsrb::CompositingRank rank(ctx, plan_, frame_, mine, stats);
    const bool compositing =
        std::find(plan_.compositing.begin(), plan_.compositing.end(), ctx.comm->rank()) != plan_.compositing.end();
    if (compositing) rank.begin();
    {
      TraceScope loop(stats.trace, "dsrb: compositing");
      WaitTrace waiting(stats.trace);
      comm::IdleBackoff backoff;
      while (true) {
        waiting.mark(rank.waiting_for_scheduler());
        bool progressed = false;
        if (scheduler_) progressed |= scheduler_->poll();
        progressed |= rank.step();
        if (display_) progressed |= display_->serve();
        if (rank.done() && (!display_ || display_->complete()) && (!scheduler_ || scheduler_->done())) break;
        progressed ? backoff.progressed() : backoff.nothing_happened();
      }
    }
    TraceScope waiting(stats.trace, "send completion");
    rank.finish();
    if (scheduler_) scheduler_->finish();
    scheduler_.reset();
    Image out = display_ ? display_->take() : Image();
    display_.reset();
    return out;
  }

 private:
  // The timeline's "waiting for the scheduler" spans: while this rank has regions left and no
  // piece in flight.
  class WaitTrace {
   public:
    explicit WaitTrace(Trace* trace) : trace_(trace) {}
    void mark(bool waiting) {
      if (!trace_) return;
      if (waiting && since_ < 0) since_ = trace_->now();
      if (!waiting && since_ >= 0) {
        trace_->add("dsrb: wait for the scheduler", trace_->category(), since_, trace_->now());
        since_ = -1;
      }
    }

   private:
    Trace* trace_;
    double since_ = -1;
  };

  bool hybrid_;
  int frame_ = 0;  // alternates the tags between frames
  bool started_ = false;
  dsrb::Plan plan_;
  std::optional<dsrb::SchedulerRank> scheduler_;  // on the scheduler's rank
  std::optional<dsrb::Display> display_;          // on the display rank
};

}  // namespace

std::unique_ptr<Compositor> make_dsrb_of(bool hybrid) { return std::make_unique<Dsrb>(hybrid); }
std::unique_ptr<Compositor> make_dsrb() { return make_dsrb_of(false); }

}  // namespace scrim::composite
