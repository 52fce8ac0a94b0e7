// The choice of `--compositor auto` (ch. 7's general solution): from the machine's α, β, γ, the
// number of ranks, the all-gathered active rects, the render times and active fraction measured
// last frame, and what it has learned, which compositor, with which parameters and encoding, is
// predicted to finish first. A pure function: identical inputs give the identical choice on every
// rank, so the ranks agree without a message.
//
// The predictions (n = the mean active-rect area, every rank's share of the work):
//   tod-tree     eq. 4.1–4.2 with whole rounds, at the cost model's best r, k
//   radix-k      eq. 4.7 with IceT's factors (target k = 8)
//   binary-swap  eq. 4.6, plus one whole-image fold when P is not a power of two
//   dsrb         1.25 × binary swap's figure (it pairs whole held regions, not halves; an
//                assumption) plus a scheduler round trip (2α) per level, plus α for every
//                message its one scheduler takes in turn (a first contact from each rank that
//                covers anything, and about one ready message for every two entries of the
//                regions' chains), less what it can do while the slowest rank still renders
//                (its render time over the mean's),
//                but never less than merging the slowest rank's image: 3α + β·its rect + γ·its
//                rect / regions (its regions' holders blend side by side)
// plus, for each, the final gather: α + β·F·(h − 1)/h for h final holders (r, P, the regions;
// one latency, the holders send side by side, as eq. 4.3 charges) and F the pixels of the
// finished image (the bounds of every rect).
// Where ranks share cores (s ranks a core, on the node where most do), the phases in which every
// rank works — the all-to-all, swap and tree rounds, DSRB's pairings, the encoding's scan — take
// s times as long: each rank's critical path is priced on a core of its own, and s ranks' copies
// and blends take turns on one. The gather into the display and DSRB's tail (one rank working
// while the others wait) keep their time.
// Every other compositor starts once the last rank has rendered, so render imbalance adds
// nothing to its time after the slowest render. The encoding follows the active fraction f
// measured last frame: sparse below 0.35, dense above 0.75, else (and before any measurement)
// auto, each piece deciding by sampling; sparse scales the β and γ terms by f and adds a scan of
// every pixel (β/2 a pixel: reading it once). Dense is priced beside that encoding, so that
// learning can find where the bytes saved do not pay.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "scrim/base/rect.hpp"
#include "scrim/model/cost_model.hpp"

namespace scrim::model {

// The last frame's render times, summarised over the ranks: what the choice needs of them, of a
// size that does not grow with P (auto reduces every rank's report to it; an all-gather of the
// reports moved P² of them, at 2,048 simulated ranks more bytes than the image).
struct RenderSpread {
  double slowest = -1;    // the longest render, s (negative: not known)
  double mean = -1;       // over every rank, s
  int slowest_rank = -1;  // whose it was (the lowest rank of a tie)
  bool known() const { return slowest >= 0 && mean >= 0 && slowest_rank >= 0; }
};
// The spread of every rank's render time, by rank (not known if any is negative or none given).
RenderSpread render_spread(const std::vector<double>& seconds);

struct ChoiceInputs {
  Machine machine;
  bool words = true;  // the choice's reason and situation in words (only where someone reads them)
  int width = 0, height = 0;
  std::vector<Rect> rects;             // every rank's active rect, by rank
  RenderSpread renders;                // the last frame's render times over the ranks
  double active_fraction = -1;         // active pixels over rect pixels, last frame (−1: not known)
  // Measured over predicted time, per candidate key, from earlier frames; candidates without
  // their own use their compositor's in another encoding (dense, auto, sparse: the first found),
  // else `default_correction` (the auto compositor passes the most favourable factor learned so
  // far, so that a close contender that was never run gets tried).
  std::map<std::string, double> correction;
  double default_correction = 1;
  // The candidate chosen last frame (a key): it stays unless another is predicted to be faster
  // by more than `switch_margin` (a fraction), so that near ties do not flip every frame.
  std::string incumbent;
  double switch_margin = 0.05;
  // Once something has been measured, a candidate predicted within this fraction of the best
  // that has no measurement of its own is tried next (once each), so that learning sees it.
  // Half: on the development machine the learned factors of different compositors differ by up
  // to 2× (the α-β-γ models know nothing of memory bandwidth or oversubscription), and DSRB's
  // figure is an assumption; at 0.3 DSRB, the fastest there on balanced 2-rank frames, was never
  // measured.
  double explore_margin = 0.5;
  bool allow_overlap = true;  // whether DSRB (which must start before rendering) may be chosen
  // With TOD-Tree's node window on, the ranks come in groups of this many consecutive ranks of
  // the visibility order on one node each (0: not so, or not known; every rank on one node: all
  // of them): TOD-Tree's r is chosen knowing that a locality inside a group reads its stage-1
  // pieces where they lie, at their latency and their blend and no bandwidth (the tree's and the
  // gather's pieces still travel).
  int in_place_group = 0;
  // How many ranks share one core where most do (Context::ranks_per_core; at least 1).
  double ranks_per_core = 1;
};

struct Candidate {
  std::string compositor;         // a registry name
  std::string encoding;           // dense, sparse or auto
  int r = 0, k = 0;               // TOD-Tree's
  std::vector<int> radix;         // radix-k's factors
  double model_s = 0;             // the model's prediction
  double predicted_s = 0;         // after the learned correction
  bool overlaps_rendering = false;  // DSRB: composites while others still render
  std::string key() const { return compositor + "/" + encoding; }
  std::string describe() const;  // "tod-tree r=4 k=2, sparse"
};

struct Choice {
  Candidate best;
  std::vector<Candidate> candidates;  // every one priced, cheapest first
  std::string reason;                 // why, in a sentence: the inputs that decided it
  std::string situation;              // the reason's inputs alone (render spread, active fraction, rects)
};

Choice choose_compositor(const ChoiceInputs& in);

// The switch margin for an incumbent whose last measured-over-predicted ratios are `ratios`: half
// their spread over their median, at least 2 % and at most 50 %. On a shared machine single
// frames move by tens of per cent, and a fixed 5 % then switches on noise: the choice alternates
// between compositors that differ by less than the noise. Fewer than three ratios: 5 %.
// Deterministic runs (the simulation) get 2 %.
double switch_margin_for(const std::vector<double>& ratios);

}  // namespace scrim::model
