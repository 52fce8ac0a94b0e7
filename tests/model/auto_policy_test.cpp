// The policy of --compositor auto on fake timings: the first choice is the model's best; it
// converges to the fastest of the candidates it tries within a bounded number of frames even when
// the model ranks them wrongly; it does not flip-flop between near ties on noisy times; it leaves
// an incumbent that has become slower than the runner-up's measurement.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <map>

#include "scrim/model/auto_policy.hpp"

namespace scrim::model {
namespace {

Candidate fake(const std::string& compositor, double model_s) {
  Candidate c;
  c.compositor = compositor;
  c.encoding = "dense";
  c.model_s = model_s;
  return c;
}

// Multiplicative noise, uniform in [1 − spread, 1 + spread], from a fixed seed.
class Noise {
 public:
  explicit Noise(double spread) : spread_(spread) {}
  double operator()() {
    state_ = state_ * 6364136223846793005ull + 1442695040888963407ull;
    const double unit = static_cast<double>(state_ >> 11) / static_cast<double>(1ull << 53);
    return 1 + spread_ * (2 * unit - 1);
  }

 private:
  double spread_;
  uint64_t state_ = 42;
};

// `frames` frames: each the policy's choice, timed `truth[its compositor] × noise`. The choices, by frame.
std::vector<std::string> run(AutoPolicy& policy, const std::vector<Candidate>& candidates,
                             const std::map<std::string, double>& truth, int frames, Noise noise) {
  std::vector<std::string> chosen;
  for (int f = 0; f < frames; ++f) {
    const Candidate c = policy.choose(candidates).best;
    chosen.push_back(c.compositor);
    policy.record(c, truth.at(c.compositor) * noise());
  }
  return chosen;
}

TEST(AutoPolicy, TheFirstChoiceIsTheModelsBest) {
  AutoPolicy policy;
  const std::vector<Candidate> candidates = {fake("b", 1.0), fake("a", 1.1), fake("c", 2.0)};
  const AutoPolicy::Pick first = policy.choose(candidates);
  EXPECT_EQ(first.best.compositor, "b");
  EXPECT_EQ(first.why, AutoPolicy::Why::model);
  EXPECT_DOUBLE_EQ(first.best.predicted_s, 1.0);  // nothing learned: the model's figure
  EXPECT_EQ(policy.choose(candidates).best.compositor, "b") << "still nothing measured";
}

// The model ranks a, b, c, d; the truth is c, a, b, d (d far behind). Every candidate within the
// exploration margin is tried at most trial_samples frames (d, far behind after one, only once);
// from then on it runs c.
TEST(AutoPolicy, ConvergesToTheBestItTriedWithinABoundedNumberOfFrames) {
  const std::vector<Candidate> candidates = {fake("a", 1.0), fake("b", 1.05), fake("c", 1.1), fake("d", 1.2)};
  const std::map<std::string, double> truth = {{"a", 1.0}, {"b", 1.2}, {"c", 0.8}, {"d", 3.0}};
  AutoPolicy policy;
  const std::vector<std::string> chosen = run(policy, candidates, truth, 40, Noise(0.05));
  const int explored = 3 * 2 + 1;  // a, b, c twice, d once
  int d_frames = 0;
  for (int f = 0; f < 40; ++f) {
    d_frames += chosen[static_cast<std::size_t>(f)] == "d";
    if (f >= explored) {
      EXPECT_EQ(chosen[static_cast<std::size_t>(f)], "c") << "frame " << f;
    }
  }
  EXPECT_EQ(d_frames, 1);
  EXPECT_EQ(chosen.front(), "a");
}

// The exploration margin of the compositors that start after rendering is a quarter: b, 1.2×
// behind the measured best by the corrected model, is tried; c, 1.28× behind once b's factor is
// learned, is not, although it would have been fastest — the price of not spending frames on
// candidates the model puts well behind (on one node, binary swap and radix-k at twice TOD-Tree's
// time were tried for four frames at half).
TEST(AutoPolicy, OnlyCandidatesWithinAQuarterOfTheBestMeasuredAreTried) {
  const std::vector<Candidate> candidates = {fake("a", 1.0), fake("b", 1.2), fake("c", 1.4)};
  AutoPolicy policy;
  const std::vector<std::string> chosen = run(policy, candidates, {{"a", 1.0}, {"b", 1.1}, {"c", 0.9}}, 20, Noise(0));
  EXPECT_EQ(std::count(chosen.begin(), chosen.end(), "b"), 2) << "b tried for its two frames";
  EXPECT_EQ(std::count(chosen.begin(), chosen.end(), "c"), 0) << "c outside the margin";
  EXPECT_EQ(chosen.back(), "a");
}

// Switches, after the first five frames, of the policy's choices among `candidates`.
int switches(const std::vector<std::string>& chosen) {
  int n = 0;
  for (std::size_t f = 6; f < chosen.size(); ++f) n += chosen[f] != chosen[f - 1];
  return n;
}

// A tie under ±15 % noise a frame, 200 frames: the hysteresis keeps the choice (two switches at
// most; without it, the same times switch more often). A near tie (3 % apart): what it runs stays
// within the bound (10 %) of the faster one on average.
TEST(AutoPolicy, DoesNotFlipFlopOnNoise) {
  const std::vector<Candidate> candidates = {fake("a", 1.0), fake("b", 1.0)};
  const int frames = 200;
  AutoPolicy policy;
  EXPECT_LE(switches(run(policy, candidates, {{"a", 1.0}, {"b", 1.0}}, frames, Noise(0.15))), 2);
  AutoPolicy::Settings none;
  none.least = none.most = none.unjudged = 0;
  AutoPolicy without(none);
  EXPECT_GT(switches(run(without, candidates, {{"a", 1.0}, {"b", 1.0}}, frames, Noise(0.15))), 2);

  const std::map<std::string, double> near = {{"a", 1.03}, {"b", 1.0}};
  AutoPolicy again;
  const std::vector<std::string> chosen = run(again, candidates, near, frames, Noise(0.15));
  double mean = 0;
  for (std::size_t f = 5; f < chosen.size(); ++f) mean += near.at(chosen[f]) / static_cast<double>(chosen.size() - 5);
  EXPECT_LE(mean, 1.10);
  EXPECT_LE(switches(chosen), 2);
}

// A steady case changes: the incumbent becomes twice as slow. Once its median shows it (three of
// its five last frames), the runner-up, measured faster, runs.
TEST(AutoPolicy, LeavesAnIncumbentSlowerThanTheRunnerUpsMeasurement) {
  const std::vector<Candidate> candidates = {fake("a", 1.0), fake("b", 1.1)};
  AutoPolicy policy;
  const std::vector<std::string> before = run(policy, candidates, {{"a", 1.0}, {"b", 1.3}}, 20, Noise(0));
  ASSERT_EQ(before.back(), "a");
  const std::vector<std::string> after = run(policy, candidates, {{"a", 2.0}, {"b", 1.3}}, 5, Noise(0));
  EXPECT_EQ(after[0], "a");
  EXPECT_EQ(after[2], "a");  // its median still the old time
  EXPECT_EQ(after[3], "b");
  EXPECT_EQ(after[4], "b");
}

// Measurements are trusted over the model: a candidate measured slower than the model says
// loses to one measured faster, whatever the model predicts now; one never run borrows its
// compositor's factor from another encoding.
TEST(AutoPolicy, EstimatesAreMeasuredTimesElseTheModelTimesAFactor) {
  AutoPolicy policy;
  Candidate a = fake("a", 1.0), a_sparse = fake("a", 0.5), b = fake("b", 2.0), c = fake("c", 4.0);
  a_sparse.encoding = "sparse";
  policy.record(a, 3.0);
  policy.record(a, 2.0);
  policy.record(b, 1.0);
  EXPECT_DOUBLE_EQ(policy.estimate(a), 2.0);         // the lower median of its times
  EXPECT_DOUBLE_EQ(policy.estimate(a_sparse), 1.0);  // the model's 0.5 × a's factor 2
  EXPECT_DOUBLE_EQ(policy.estimate(b), 1.0);
  EXPECT_DOUBLE_EQ(policy.estimate(c), 2.0);         // never run: the least factor learned, b's 0.5
}

// Under render imbalance DSRB's measured time is well below its model's (it composites while the
// slowest rank still renders); that factor lent to the others made them look as fast, and auto
// spent frames trying them (64 simulated ranks, uniform:0,40: 5 of 16 frames at 1.7× DSRB's).
TEST(AutoPolicy, AFactorLearnedByDsrbIsNotLentToCompositorsThatDoNotOverlapRendering) {
  Candidate dsrb = fake("dsrb", 4.4), tod = fake("tod-tree", 4.5), radix = fake("radix-k", 4.4);
  dsrb.overlaps_rendering = true;
  AutoPolicy policy;
  policy.record(dsrb, 2.5);
  EXPECT_DOUBLE_EQ(policy.estimate(tod), 4.5);  // not 4.5 × 2.5 / 4.4
  policy.record(tod, 9.0);                       // a factor of 2, lent to radix-k but not to DSRB
  EXPECT_DOUBLE_EQ(policy.estimate(radix), 8.8);
  Candidate other_dsrb = dsrb;
  other_dsrb.encoding = "sparse";
  EXPECT_DOUBLE_EQ(policy.estimate(other_dsrb), 4.4 * 2.5 / 4.4);  // its own compositor's factor
  // A DSRB never run borrows the least factor of the others (optimism, as between the others).
  AutoPolicy others_only;
  others_only.record(tod, 2.25);
  EXPECT_DOUBLE_EQ(others_only.estimate(dsrb), 4.4 * 0.5);

  // DSRB measured best from its first trial: the others, 1.8× slower by their model, are never tried.
  AutoPolicy fresh;
  const std::vector<Candidate> candidates{dsrb, radix, tod};
  const std::vector<std::string> chosen =
      run(fresh, candidates, {{"dsrb", 2.5}, {"radix-k", 4.4}, {"tod-tree", 4.5}}, 16, Noise(0.05));
  for (const std::string& c : chosen) EXPECT_EQ(c, "dsrb");
}

// A compositor's first frame is cold (here 2.5× its warm ones): it counts in the trial, so a
// trial is that frame and one warm one; the estimate is the warm time once there is one; and a
// cold frame alone, however slow, ends no trial — the best compositor, slow cold, still wins.
TEST(AutoPolicy, AColdFirstFrameCountsInTheTrialButDoesNotJudgeIt) {
  const std::vector<Candidate> candidates = {fake("a", 1.0), fake("b", 1.05), fake("c", 1.1)};
  const std::map<std::string, double> truth = {{"a", 1.0}, {"b", 1.2}, {"c", 0.8}};
  AutoPolicy policy;
  std::map<std::string, int> runs;
  std::vector<std::string> chosen;
  for (int f = 0; f < 20; ++f) {
    const Candidate c = policy.choose(candidates).best;
    chosen.push_back(c.compositor);
    if (runs[c.compositor]++ == 0) {
      policy.record_cold(c, 2.5 * truth.at(c.compositor));
      EXPECT_DOUBLE_EQ(policy.estimate(c), 2.5 * truth.at(c.compositor)) << "until a warm frame, the cold one";
    } else {
      policy.record(c, truth.at(c.compositor));
    }
  }
  const std::vector<std::string> expected_start = {"a", "a", "b", "b", "c", "c"};  // two frames a trial
  for (std::size_t f = 0; f < expected_start.size(); ++f) EXPECT_EQ(chosen[f], expected_start[f]) << "frame " << f;
  for (std::size_t f = expected_start.size(); f < chosen.size(); ++f) EXPECT_EQ(chosen[f], "c") << "frame " << f;
  EXPECT_DOUBLE_EQ(policy.estimate(candidates[2]), 0.8) << "the warm times, not the cold one";
}

// On 2 shared cores the models were off by about 3×, and ranked DSRB 2.2× behind TOD-Tree where it
// was 1.2× ahead: a model shown to be off by a factor e prices DSRB (an assumption) no better, so
// DSRB's margin before it has run widens with e (up to most_explore_margin), and DSRB gets its
// trial. The others' margin stays: binary swap, 1.8× behind by the corrected model, is not tried
// (widening it for every candidate explored too much on that machine). Where the model has been
// right (the factors near 1), DSRB 2.2× behind is not tried either.
TEST(AutoPolicy, DsrbsExplorationMarginWidensWithTheModelsError) {
  Candidate tod = fake("tod-tree", 7.8), radix = fake("radix-k", 7.8), swap = fake("binary-swap", 14.0),
            dsrb = fake("dsrb", 17.0);
  dsrb.overlaps_rendering = true;
  const std::vector<Candidate> candidates{tod, radix, swap, dsrb};
  auto frames_of = [&](double factor) {
    AutoPolicy policy;
    const std::map<std::string, double> truth = {{"tod-tree", 7.8 * factor}, {"radix-k", 7.8 * factor * 1.05},
                                                 {"binary-swap", 7.8 * factor * 1.1}, {"dsrb", 7.8 * factor * 0.85}};
    const std::vector<std::string> chosen = run(policy, candidates, truth, 20, Noise(0.02));
    EXPECT_NEAR(policy.model_error(), factor, 0.1 * factor);
    return std::make_pair(std::count(chosen.begin(), chosen.end(), "dsrb"),
                          std::count(chosen.begin(), chosen.end(), "binary-swap"));
  };
  const auto [dsrb_off, swap_off] = frames_of(3.0);
  EXPECT_GE(dsrb_off, 14) << "off by 3×: DSRB tried, and then kept";
  EXPECT_EQ(swap_off, 0) << "the others' margin does not widen";
  EXPECT_EQ(frames_of(1.0).first, 0) << "a calibrated model: DSRB, 2.2× behind by it, is not tried";
  AutoPolicy far_off;
  far_off.record(tod, 7.8 * 100);
  EXPECT_DOUBLE_EQ(far_off.exploration_margin(), AutoPolicy::Settings{}.most_explore_margin) << "capped";
}

}  // namespace
}  // namespace scrim::model
