// `--compositor auto` (ch. 7's general solution): every frame, the compositor, its parameters and
// the encoding that model::choose_compositor predicts to finish first — from α, β, γ, the
// all-gathered active rects, last frame's render times and active fraction, and what it has
// measured — composite the frame (the policy and its bounds: docs/auto.md).
//
// Agreement: every rank's render time, compose time and active pixels of a frame are reduced over
// the ranks into a summary of fixed size, on its way between frames (comm::DeferredReduction);
// with the context's rects every rank then computes the same choice. DSRB must start before
// rendering: the frame after the model picks it is overlapped (start()); a frame that was not
// started composites with the best of the others.
//
// Learning: each frame's measured time (from the slowest render's end to the last rank's end of
// compositing) goes to model::AutoPolicy for what ran — its compositor's first frame, which warms
// its buffers, as a cold one that counts in its trial only; the policy trusts those times over
// the model and bounds the regret.
// Deterministic: every rank sees the same measurements.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <utility>
#include <vector>

#include "exchange.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/simulation.hpp"
#include "scrim/base/timer.hpp"
#include "scrim/comm/node_window.hpp"
#include "scrim/composite/compositor.hpp"
#include "scrim/composite/tod_tree_plan.hpp"
#include "scrim/image/sparse_image.hpp"
#include "scrim/model/auto_policy.hpp"
#include "scrim/model/compositor_choice.hpp"

namespace scrim::composite {

namespace {

using image::Image;

// What the next frame's choice needs of every rank's last frame, reduced over the ranks in one
// all-reduce whose size does not grow with P (an all-gather of P reports grows as P², and at
// thousands of ranks outweighs the image: BENCHMARKS.md, "`--compositor auto` at scale"). Maxima, minima and
// integer sums: the same result on every rank in any order of combining.
struct Summary {
  double slowest_render;  // the longest render, s
  double least_render;    // the shortest (negative: some rank does not know its render time)
  double last_end;        // the latest end of compositing, from the frame's start: [start()] + render + compose
  double longest_call;    // the longest compose, from a rank's render's end (or its compose call)
  int64_t render_ns;      // the renders' sum, ns (an integer: exact in any order)
  int64_t active, sampled;  // active pixels among every kSampledRow-th row, and the pixels sampled
  int64_t slowest_rank;   // whose render was slowest (the lowest rank of a tie)
};

void combine(const Summary& in, Summary& into) {
  if (in.slowest_render > into.slowest_render ||
      (in.slowest_render == into.slowest_render && in.slowest_rank < into.slowest_rank)) {
    into.slowest_render = in.slowest_render;
    into.slowest_rank = in.slowest_rank;
  }
  into.least_render = std::min(into.least_render, in.least_render);
  into.last_end = std::max(into.last_end, in.last_end);
  into.longest_call = std::max(into.longest_call, in.longest_call);
  into.render_ns += in.render_ns;
  into.active += in.active;
  into.sampled += in.sampled;
}

using SummaryReduction = comm::DeferredReduction<Summary, combine>;

// The active fraction only chooses an encoding, and is summed over every rank: a row in 32 is
// enough, and the count is in the frame's time.
constexpr int kSampledRow = 32;


class AutoCompositor final : public Compositor {
 public:
  explicit AutoCompositor(CompositorFactory make) : make_(std::move(make)) {}
  std::string name() const override { return "auto"; }
  std::string parameters(const Context&) const override { return last_.empty() ? "" : "chose " + last_; }
  bool overlaps_rendering() const override { return next_overlaps_; }

  void start(const Context& ctx, Stats& stats) override {
    const double t0 = seconds_now();
    gather_reports();  // here, where all ranks have just met, not after the render: DSRB's fast ranks must not wait
    started_ctx_ = configured(ctx, planned_);
    started_as_ = planned_;
    started_ = true;
    delegate_for(planned_).start(started_ctx_, stats);
    start_seconds_ = seconds_now() - t0;
  }
  // The last frame's choice does its own work before the frame (TOD-Tree copies the image into its
  // node window), outside the frame as the caller gives it: this frame's choice comes in compose(),
  // and is most often the same. Another choice prepares there, inside the frame. A frame started
  // before rendering (DSRB) composites with what started, which needs nothing prepared.
  void prepare(const Image& mine, const Context& ctx) override {
    prepared_ = {};
    prepare_called_ = seconds_now();
    // After a DSRB frame, a frame not started before rendering runs the best of the others.
    const model::Candidate& next = ran_.compositor == "dsrb" ? fallback_ : ran_;
    if (started_ || next.compositor.empty()) return;
    Compositor& c = delegate_for(next);
    c.prepare(mine, configured(ctx, next));
    prepared_ = {&c, &mine};
  }

  void progress() override {
    if (started_) delegate_for(started_as_).progress();
  }

  Image compose(const Image& mine, const Context& ctx, Stats& stats) override {
    const bool overlapped = started_;
    started_ = false;
    if (ctx.size() == 1) return final_image(mine, ctx);
    Stopwatch clock;
    model::ChoiceInputs in;
    in.machine = ctx.options.machine;
    in.width = ctx.width;
    in.height = ctx.height;
    in.rects = ctx.rects;
    gather_reports();
    // The decision in words where someone reads it: the display rank (--explain, the timings, the
    // viewer); every rank decides the same, and words cost each rank time in every frame.
    words_ = ctx.rank() == ctx.display_rank;
    in.words = words_;
    in.in_place_group = tod_in_place_group(ctx);
    in.ranks_per_core = ctx.ranks_per_core;
    if (gathered_) {  // the last frame's
      const Summary all = *gathered_;
      gathered_.reset();
      learn(all);
      if (all.least_render >= 0)
        in.renders = {all.slowest_render, 1e-9 * static_cast<double>(all.render_ns) / ctx.size(),
                      static_cast<int>(all.slowest_rank)};
      in.active_fraction = all.sampled > 0 ? static_cast<double>(all.active) / static_cast<double>(all.sampled) : -1;
    }
    // The model prices the candidates; the policy picks one from them and what it measured. Its
    // incumbent is the last decision, not what ran: when DSRB was decided, the frame ran
    // something else while DSRB waited to start, and measuring DSRB must not lose it the choice.
    const model::Choice priced = model::choose_compositor(in);
    const model::AutoPolicy::Pick pick = policy_.choose(priced.candidates);
    decided_ = pick.best;
    // DSRB must have started before rendering: if it wins, it runs from the next frame on, and
    // this frame (unless started as planned) takes the best of the others.
    next_overlaps_ = decided_.compositor == "dsrb";
    if (next_overlaps_) planned_ = decided_;
    fallback_ = best_not_overlapped(priced.candidates);
    if (overlapped)
      ran_ = started_as_;
    else if (decided_.compositor != "dsrb")
      ran_ = decided_;
    else
      ran_ = fallback_;
    last_ = ran_.describe();
    stats.decision = last_;
    if (words_) {
      char predicted[48];
      std::snprintf(predicted, sizeof predicted, " predicted %.2f ms", 1e3 * decided_.predicted_s);
      std::string why = priced.situation + ": " + decided_.describe() + predicted + pick.describe();
      if (overlapped)
        why = "started before rendering as planned; now: " + why;
      else if (decided_.compositor == "dsrb")
        why += "; until DSRB can start before rendering (next frame): " + ran_.describe();
      stats.decision += " — " + why + last_measured_;
    }
    if (ctx.options.explain && ctx.rank() == ctx.display_rank) {
      std::fprintf(stderr, "scrim: auto, frame %d: %s\n", frame_, stats.decision.c_str());
      std::string priced_text;  // every candidate: the model's figure, and the estimate it was judged by
      for (const model::Candidate& c : priced.candidates) {
        char text[64];
        std::snprintf(text, sizeof text, ": model %.2f ms, estimate %.2f ms, %zu measured", 1e3 * c.model_s,
                      1e3 * policy_.estimate(c), policy_.samples(c.key()));
        priced_text += (priced_text.empty() ? "" : "; ") + c.describe() + text;
      }
      std::fprintf(stderr, "scrim: auto, frame %d, candidates: %s\n", frame_, priced_text.c_str());
    }
    ++frame_;
    Image out;
    double prepared_in_frame = 0;  // this rank's preparation of what ran, inside compose()
    const Prepared prepared = std::exchange(prepared_, Prepared{});
    if (overlapped) {
      out = delegate_for(ran_).compose(mine, started_ctx_, stats);
    } else {
      const Context frame_ctx = configured(ctx, ran_);
      Compositor& c = delegate_for(ran_);
      c.validate(frame_ctx);
      if (prepared.compositor != &c || prepared.image != &mine) {
        const double t0 = seconds_now();
        c.prepare(mine, frame_ctx);
        prepared_in_frame = seconds_now() - t0;
      }
      out = c.compose(mine, frame_ctx, stats);
    }
    // A caller that prepares before the time it measures from (composite-bench: before the
    // frame's barrier; a caller that gives no render end: before compose) would not have counted
    // this preparation in a steady run of what ran, so what auto learns leaves it out: else the
    // frame after a switch (TOD-Tree's copy into its window, after a DSRB frame) teaches that
    // TOD-Tree is slower than it is in steady runs. A caller that prepares after the render's end
    // (scrim render) counts it in every frame, and so does auto.
    const bool prepared_before_measure = prepare_called_ >= 0 && (ctx.render_end < 0 || prepare_called_ < ctx.render_end);
    prepare_called_ = -1;
    // What the next frame's choice learns from: timed from the render's end where the caller says
    // when that was, since a compositor that starts after rendering also made this rank wait for
    // the slowest one, as the user does; and with start()'s time for one started before the
    // render (DSRB), which is in what the user waits for too.
    const double render = ctx.render_seconds;
    const double call = (ctx.render_end >= 0 ? seconds_now() - ctx.render_end : clock.seconds()) -
                        (prepared_before_measure ? prepared_in_frame : 0.0);
    const double before_render = overlapped ? start_seconds_ : 0.0;
    Summary me{render, render, before_render + render + call, call, std::llround(1e9 * std::max(0.0, render)), 0, 0,
               ctx.rank()};
    // The active share: counted while rendering where the caller did, else a sample of rows.
    const image::ActivePixels active = ctx.active_pixels >= 0 && !sim::timing_only()
                                           ? image::ActivePixels{ctx.active_pixels, mine.rect().area(), -1}
                                           : image::count_active(mine, mine.rect(), kSampledRow);
    me.active = active.active;
    me.sampled = active.seen;
    in_flight_.emplace(*ctx.comm, me);
    return out;
  }

 private:
  // The ranks' summary of the last frame, at the first point of this frame where every rank is
  // (start() of a frame overlapped with rendering, else compose()).
  void gather_reports() {
    if (!in_flight_) return;
    gathered_ = in_flight_->wait();
    in_flight_.reset();
  }

  // The context for `c`: the caller's, with the candidate's parameters and encoding, and DSRB's
  // scheduler on a compositing rank (auto sets no rank aside).
  static Context configured(const Context& ctx, const model::Candidate& c) {
    Context into = ctx;
    into.options.dsrb.scheduler = DsrbScheduler::colocated;
    into.options.tod.r = c.r;
    into.options.tod.k = c.k;
    into.options.tod.choice = TodTreeOptions::Choice::cost_model;
    into.options.radix = c.radix;
    into.options.wire.encoding = from_name<Encoding>(c.encoding).value();  // the model's names are the command line's
    return into;
  }

  Compositor& delegate_for(const model::Candidate& c) {
    std::unique_ptr<Compositor>& d = delegates_[c.compositor];
    if (!d) d = make_(c.compositor);  // kept: DSRB counts frames for its tags
    return *d;
  }

  // The previous frame's measured time against what was predicted for what ran.
  void learn(const Summary& all) {
    last_measured_.clear();
    if (ran_.compositor.empty() || ran_.model_s <= 0) return;
    // The time from the slowest render's end to the last rank's end of compositing (ranks start
    // a frame together): what a user waits, and what DSRB shortens by working during renders —
    // a rank's own compose call also holds its wait for the others.
    const double measured = all.least_render >= 0 ? all.last_end - all.slowest_render : all.longest_call;
    // A compositor's first frame warms its buffers (fresh pages, cold caches): not a measurement.
    // Its other encodings reuse them, and are measured from their first frame.
    if (measured <= 0) return;
    const bool warming = ++runs_[ran_.compositor] < 2;
    if (words_) {
      char text[160];
      std::snprintf(text, sizeof text, "; last frame %s took %.2f ms (the model's %.2f)%s", ran_.describe().c_str(),
                    1e3 * measured, 1e3 * ran_.model_s, warming ? ", its first: cold, counted in its trial only" : "");
      last_measured_ = text;
    }
    if (warming) {
      policy_.record_cold(ran_, measured);
      return;
    }
    policy_.record(ran_, measured);
  }

  // The candidate estimated cheapest of those that need not start before rendering.
  model::Candidate best_not_overlapped(const std::vector<model::Candidate>& candidates) const {
    const model::Candidate* best = nullptr;
    for (const model::Candidate& c : candidates)
      if (c.compositor != "dsrb" && (!best || policy_.estimate(c) < policy_.estimate(*best))) best = &c;
    model::Candidate out = *best;  // the model prices three that are not DSRB
    out.predicted_s = policy_.estimate(out);
    return out;
  }

  CompositorFactory make_;
  std::map<std::string, std::unique_ptr<Compositor>> delegates_;
  model::AutoPolicy policy_;
  std::map<std::string, int> runs_;  // frames each compositor has run
  model::Candidate planned_, started_as_, ran_, decided_;
  model::Candidate fallback_;  // the best of those that start after rendering, as of the last choice
  struct Prepared {
    Compositor* compositor = nullptr;
    const Image* image = nullptr;
  } prepared_;  // what prepare() ran, for this frame's compose()
  double prepare_called_ = -1;  // when the caller last called prepare() (seconds_now()), −1: not this frame
  std::optional<SummaryReduction> in_flight_;  // the ranks' summary of the last frame, on its way
  std::optional<Summary> gathered_;  // the ranks', until this frame's choice learns from them
  Context started_ctx_;
  double start_seconds_ = 0;  // this rank's last start(), s
  bool started_ = false, next_overlaps_ = false;
  int frame_ = 0;
  std::string last_;
  std::string last_measured_;  // what the last frame took, for the decision's text
  bool words_ = true;          // this rank puts the decision in words (the display rank)
};

}  // namespace

std::unique_ptr<Compositor> make_auto(CompositorFactory make) { return std::make_unique<AutoCompositor>(std::move(make)); }

}  // namespace scrim::composite
