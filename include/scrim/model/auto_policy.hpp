// Which of a frame's priced candidates `--compositor auto` runs, from what it has measured: a
// policy whose regret is bounded by design (docs/auto.md, "The policy and its bound").
//
// It keeps every candidate's measured times (the last `window` frames it ran) and trusts them
// over the model once it has them: a measured candidate is estimated by the median of its own
// times, one never run by the model times its compositor's learned factor (measured over
// predicted), or, for a compositor never run, the least factor learned so far (optimism: a close
// contender the model mis-ranks still gets tried) — but never DSRB's for a compositor that
// composites after every render: what DSRB hides of the render imbalance by overlapping it says
// nothing of how the model errs for those. Each frame:
//   1. nothing measured yet: the model's best (the first frames come from the model alone);
//   2. a trial in progress (the incumbent has fewer than `trial_samples` times, its cold first
//      frame counted) goes on while its estimate stays within `explore_margin` of the best
//      measured one, or while only its cold frame is measured;
//   3. else the cheapest untried candidate within that margin is tried (a second encoding only
//      of the leading compositor, whose own factor ranks the others well enough) — for DSRB
//      before it has run, whose figure is an assumption, `assumed_explore_margin` times the
//      model's error so far (the largest learned factor or its inverse, DSRB's excepted), at most
//      `most_explore_margin`;
//   4. else the cheapest estimate, unless the incumbent's is within the hysteresis of it: half
//      the spread of the incumbent's own times over their median, within [least, most]
//      (`unjudged` while it has fewer than three).
// Every candidate is tried at most `trial_samples` frames unless it measures best, so in a steady
// case exploration ends, and from then on the candidate run is within `most` of the best median
// measured. Deterministic: ranks that record the same times make the same choices.
#pragma once

#include <cstddef>
#include <deque>
#include <map>
#include <string>
#include <vector>

#include "scrim/model/compositor_choice.hpp"

namespace scrim::model {

class AutoPolicy {
 public:
  struct Settings {
    std::size_t window = 5;       // the times kept per candidate (its estimate is their median)
    std::size_t trial_samples = 2;  // a trial's measured frames: its compositor's cold first one and one warm
    // An untried candidate within this fraction of the best measured is tried. A quarter: the
    // models of the compositors that start after rendering rank them within a few per cent of
    // each other, and at half, on one node where the node window makes TOD-Tree twice as fast
    // as binary swap and radix-k, auto tried both for four frames (BENCHMARKS.md).
    double explore_margin = 0.25;
    // DSRB's before it has run (its figure is an assumption): this, times the model's error, up to
    // most_explore_margin.
    double assumed_explore_margin = 0.5;
    double most_explore_margin = 2.0;
    double least = 0.02, most = 0.10, unjudged = 0.05;  // the hysteresis's bounds, and before it can be judged
  };
  enum class Why { model, trying, best, kept };
  struct Pick {
    Candidate best;       // with predicted_s the estimate it was chosen on
    Why why = Why::model;
    double margin = 0;    // the hysteresis that applied (kept) or the exploration margin (trying)
    std::string against;  // what it was kept against (kept) or the runner-up (best)
    double against_s = 0;
    std::string describe() const;  // the clause the decision text gives
  };

  AutoPolicy() = default;
  explicit AutoPolicy(Settings s) : settings_(s) {}

  // A frame of `ran` (predicted model_s) took `seconds`.
  void record(const Candidate& ran, double seconds);
  // Its compositor's first frame (fresh buffers, cold caches) took `seconds`: it counts towards
  // the trial, but is the candidate's estimate only until a warm frame is measured, ends no
  // trial by itself and teaches no factor.
  void record_cold(const Candidate& ran, double seconds);
  // The candidate to run of `candidates`, priced by the model (model_s), the model's best first;
  // it becomes the incumbent.
  Pick choose(const std::vector<Candidate>& candidates);

  double estimate(const Candidate& c) const;  // its median time, else model × factor
  std::size_t samples(const std::string& key) const;
  double hysteresis() const;                  // the incumbent's, now
  double model_error() const;                 // how far the model has been off, a factor ≥ 1
  double exploration_margin() const;          // DSRB's before it has run: assumed_explore_margin × model_error(), capped
  const std::string& incumbent() const { return incumbent_; }

 private:
  double factor(const Candidate& c) const;

  Settings settings_;
  std::map<std::string, std::deque<double>> times_;              // by candidate key
  std::map<std::string, double> cold_;                           // a first frame, by candidate key
  std::map<std::string, std::deque<double>> ratios_;             // measured over model, by compositor
  std::map<std::string, bool> overlapping_;                      // each compositor run: does it overlap rendering
  std::string incumbent_;
};

}  // namespace scrim::model
