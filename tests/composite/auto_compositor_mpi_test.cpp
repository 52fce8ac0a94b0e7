// --compositor auto over several frames: every frame's image equals the serial reference
// whatever it chose, every rank records the same choice, and strongly skewed render times make it
// run DSRB overlapped with "rendering" (started before the frame, as the callers do); what it
// learns runs from the render's end, and counts a preparation as its caller does.
#include <gtest/gtest.h>

#include <cstdio>
#include <functional>

#include "partial_images.hpp"
#include "scrim/base/simulation.hpp"
#include "scrim/composite/compositor.hpp"

namespace scrim {
namespace {

using image::Image;
using testing::kScenarios;
using testing::Scenario;

struct Frames {
  float worst_error = 0;
  std::vector<std::string> decisions;  // the display rank's, per frame
};

// What a test watches of the delegates auto runs (Slowed, below, reports into it): preparations
// made while a compositor started before rendering runs the frame (work for one that does not
// composite it), and those made inside auto's compose right after a DSRB frame (which its
// prepare() could have made before the frame).
struct Watch {
  bool started = false, last_was_dsrb = false, in_compose = false;
  int prepared_while_started = 0, prepared_in_compose_after_dsrb = 0;
};

// `frames` frames of auto on scenario `s`, this rank "rendering" for render_s(rank) seconds; its
// render ended `waited_s` before the compose call (as when a caller waits for the slowest rank).
// With `new_images`, every frame has images of its own (the scenario reseeded), as a renderer gives.
Frames run_frames(const Scenario& s, int frames, const std::function<double(int)>& render_s, double waited_s = 0,
                  composite::CompositorFactory make = composite::make_compositor, bool new_images = false,
                  Watch* watch = nullptr) {
  comm::Communicator world = comm::Communicator::world();
  const int P = world.size(), me = world.rank();
  std::vector<Image> images;
  Image reference;
  auto make_frame = [&](unsigned seed) {
    Scenario seeded = s;
    seeded.seed = seed;
    images = testing::make_images(seeded, P);
    testing::punch_holes(images);
    std::vector<Image> in_order;
    for (int r : testing::make_order(s, P)) in_order.push_back(images[static_cast<std::size_t>(r)]);
    reference = composite::serial_reference(in_order, s.background);
  };
  make_frame(s.seed);
  const std::vector<int> order = testing::make_order(s, P);
  const int display = s.display < 0 ? P - 1 : s.display;
  std::unique_ptr<composite::Compositor> c = composite::make_auto(std::move(make));
  Frames run;
  for (int frame = 0; frame < frames; ++frame) {
    if (new_images && frame > 0) make_frame(s.seed + 17u * static_cast<unsigned>(frame));
    composite::Context ctx = composite::make_context(world, order, images[static_cast<std::size_t>(me)].rect(), s.width,
                                                     s.height, s.background, display, {}, 1);
    ctx.render_seconds = render_s(me);
    if (waited_s > 0) ctx.render_end = sim::now() - waited_s;
    composite::Stats stats;
    if (c->overlaps_rendering()) {
      c->start(ctx, stats);
      c->progress();
    }
    c->prepare(images[static_cast<std::size_t>(me)], ctx);
    if (watch) watch->in_compose = true;
    const Image out = c->compose(images[static_cast<std::size_t>(me)], ctx, stats);
    if (watch) watch->in_compose = false;
    float error = 0;
    if (me == display) {
      error = out.rect() == out.full_rect() ? image::max_abs_difference(out, reference) : 1.0f;
      run.decisions.push_back(stats.decision);
    }
    run.worst_error = std::max(run.worst_error, static_cast<float>(world.max(error)));
    // Every rank chose the same: the decision names the choice first (then, on the display rank
    // alone, its reasons in words).
    const std::string choice = stats.decision.substr(0, stats.decision.find(" — "));
    EXPECT_FALSE(choice.empty());
    EXPECT_EQ(stats.decision.find(" — ") != std::string::npos, me == display) << stats.decision;
    const uint64_t mine = std::hash<std::string>{}(choice);
    for (uint64_t h : world.allgather(mine)) EXPECT_EQ(h, mine) << "frame " << frame << ": ranks chose differently";
  }
  return run;
}

TEST(AutoCompositor, EveryFrameEqualsTheSerialReference) {
  if (comm::Communicator::world().size() < 2) GTEST_SKIP() << "one rank composites nothing";
  for (const Scenario& s : kScenarios) {
    const Frames run = run_frames(s, 12, [](int) { return 0.01; });
    EXPECT_LE(run.worst_error, 1e-5f) << s.name;
  }
}

// New images every frame, as a renderer gives them: prepare() runs the last frame's choice's own
// preparation (TOD-Tree copies the image into its node window), and a frame must never composite
// an earlier frame's pixels, whichever it chooses.
TEST(AutoCompositor, ChangingImagesEveryFrameEqualTheirReferences) {
  if (comm::Communicator::world().size() < 2) GTEST_SKIP() << "one rank composites nothing";
  for (const Scenario& s : {kScenarios[0], kScenarios[4]}) {
    const Frames run = run_frames(s, 10, [](int) { return 0.01; }, 0, composite::make_compositor, true);
    EXPECT_LE(run.worst_error, 1e-5f) << s.name;
  }
}

TEST(AutoCompositor, SkewedRendersRunDsrbOverlapped) {
  // With 3 ranks DSRB's predicted gain is within the model's noise (it merges the slow rank's
  // whole image where radix-k moves two thirds of one); from 4 on it is clear.
  if (comm::Communicator::world().size() < 4) GTEST_SKIP() << "needs at least 4 ranks for DSRB to pay";
  // Full 512² images: large enough that bandwidth, not latency, decides.
  Scenario big = kScenarios[4];
  big.width = big.height = 512;
  const Frames run = run_frames(big, 6, [](int rank) { return rank == 1 ? 1.0 : 0.01; });
  EXPECT_LE(run.worst_error, 1e-5f);
  if (comm::Communicator::world().rank() != (big.display < 0 ? comm::Communicator::world().size() - 1 : big.display)) return;
  ASSERT_EQ(run.decisions.size(), 6u);
  EXPECT_EQ(run.decisions[0].rfind("dsrb", 0), std::string::npos) << "frame 0 has no render times: " << run.decisions[0];
  bool overlapped = false;
  for (const std::string& d : run.decisions)
    overlapped |= d.rfind("dsrb", 0) == 0 && d.find("started before rendering") != std::string::npos;
  EXPECT_TRUE(overlapped) << "never ran DSRB started before rendering; last: " << run.decisions.back();
}

// The ranks' render times reach every rank's choice reduced (the slowest over the mean), exactly:
// the decision text states the wait, from frame 1 on (frame 0 has no render times yet).
TEST(AutoCompositor, TheChoiceSeesTheSlowestRenderOverTheMean) {
  const int P = comm::Communicator::world().size();
  if (P < 2) GTEST_SKIP() << "one rank composites nothing";
  const Scenario& s = kScenarios[0];
  // Rank r renders (r + 1) ms, the last rank 100 ms: the wait is 100 ms less the mean.
  auto render_s = [P](int rank) { return rank == P - 1 ? 0.1 : 1e-3 * (rank + 1); };
  double mean = 0;
  for (int r = 0; r < P; ++r) mean += render_s(r) / P;
  const Frames run = run_frames(s, 3, render_s);
  if (comm::Communicator::world().rank() != (s.display < 0 ? P - 1 : s.display)) return;
  char expected[64];
  std::snprintf(expected, sizeof expected, "slowest render %.2f ms after the mean one", 1e3 * (0.1 - mean));
  EXPECT_NE(run.decisions[0].find("render times not known yet"), std::string::npos) << run.decisions[0];
  for (std::size_t f = 1; f < run.decisions.size(); ++f)
    EXPECT_NE(run.decisions[f].find(expected), std::string::npos) << "frame " << f << ": " << run.decisions[f];
}

// What auto learns is the time a user waits: from the render's end, not from the compose call —
// for a compositor that starts after rendering, the wait for the slowest rank counts.
TEST(AutoCompositor, LearnsTheTimeFromTheRenderEnd) {
  if (comm::Communicator::world().size() < 2) GTEST_SKIP() << "one rank composites nothing";
  const Scenario& s = kScenarios[0];
  auto last_prediction_ms = [](const Frames& run) {
    const std::string& d = run.decisions.back();
    const std::size_t at = d.find(" predicted ");
    return at == std::string::npos ? -1.0 : std::stod(d.substr(at + 11));
  };
  const Frames prompt = run_frames(s, 8, [](int) { return 0.01; });
  const Frames waited = run_frames(s, 8, [](int) { return 0.01; }, 0.5);  // half a second before compose
  if (comm::Communicator::world().rank() != (s.display < 0 ? comm::Communicator::world().size() - 1 : s.display)) return;
  EXPECT_GT(last_prediction_ms(prompt), 0) << prompt.decisions.back();
  EXPECT_LT(last_prediction_ms(prompt), 100) << prompt.decisions.back();
  EXPECT_GT(last_prediction_ms(waited), 100) << waited.decisions.back();
}

// A compositor whose start() or prepare() takes longer by the seconds given: the work a
// compositor started before rendering does before the render begins, and the work done on this
// rank's own image before compose (TOD-Tree's copy into its node window). It reports into a
// Watch shared by every delegate, where one is given.
class Slowed final : public composite::Compositor {
 public:
  struct Extra {
    double start = 0, prepare = 0;
  };
  Slowed(std::unique_ptr<composite::Compositor> inner, Extra extra, Watch* watch = nullptr)
      : inner_(std::move(inner)), extra_(extra), watch_(watch) {}
  std::string name() const override { return inner_->name(); }
  Image compose(const Image& mine, const composite::Context& ctx, composite::Stats& stats) override {
    if (watch_) {
      if (inner_->overlaps_rendering()) watch_->started = false;
      watch_->last_was_dsrb = name() == "dsrb";
    }
    return inner_->compose(mine, ctx, stats);
  }
  void validate(const composite::Context& ctx) const override { inner_->validate(ctx); }
  void prepare(const Image& mine, const composite::Context& ctx) override {
    if (watch_ && watch_->started) ++watch_->prepared_while_started;
    if (watch_ && watch_->in_compose && watch_->last_was_dsrb) ++watch_->prepared_in_compose_after_dsrb;
    inner_->prepare(mine, ctx);
    sim::compute(extra_.prepare);
  }
  std::string parameters(const composite::Context& ctx) const override { return inner_->parameters(ctx); }
  bool overlaps_rendering() const override { return inner_->overlaps_rendering(); }
  void start(const composite::Context& ctx, composite::Stats& stats) override {
    if (watch_) watch_->started = true;
    inner_->start(ctx, stats);
    sim::compute(extra_.start);
  }
  void progress() override { inner_->progress(); }

 private:
  std::unique_ptr<composite::Compositor> inner_;
  Extra extra_;
  Watch* watch_;
};

// What a compositor started before rendering spends in start() is in the time it is measured
// by: DSRB made to spend 60 ms there before every render is tried under skewed renders, and every
// DSRB frame auto learns from is stated as taking more than those 60 ms (left out, as before
// 2026-12-22, the same frames read 9–26 ms); after trying it, auto leaves it. A frame run by DSRB
// started before rendering prepares nothing for the others (until 2026-12-25 the last frame's
// compositor was prepared: TOD-Tree's copy into its window, for nothing), and the frame that
// leaves DSRB has its compositor prepared before compose, not inside it (where every rank copying
// at once after the frame's barrier slowed TOD-Tree's frames after DSRB ones by 3–7 ms).
TEST(AutoCompositor, LearnsWhatStartingBeforeTheRenderCosts) {
  if (comm::Communicator::world().size() < 4) GTEST_SKIP() << "needs at least 4 ranks for DSRB to be chosen";
  Scenario big = kScenarios[4];
  big.width = big.height = 512;
  Watch watch;
  auto slow_dsrb = [&](const std::string& name) {
    return std::make_unique<Slowed>(composite::make_compositor(name), Slowed::Extra{.start = name == "dsrb" ? 0.06 : 0},
                                    &watch);
  };
  const Frames run = run_frames(big, 16, [](int rank) { return rank == 1 ? 1.0 : 0.01; }, 0, slow_dsrb, false, &watch);
  EXPECT_LE(run.worst_error, 1e-5f);
  EXPECT_EQ(watch.prepared_while_started, 0);
  EXPECT_EQ(watch.prepared_in_compose_after_dsrb, 0);
  if (comm::Communicator::world().rank() != (big.display < 0 ? comm::Communicator::world().size() - 1 : big.display)) return;
  bool overlapped = false;
  for (const std::string& d : run.decisions)
    overlapped |= d.rfind("dsrb", 0) == 0 && d.find("started before rendering") != std::string::npos;
  EXPECT_TRUE(overlapped) << "DSRB was never tried started before rendering";
  // Every DSRB frame it learned from took the 60 ms before the render, and so says the next
  // frame's decision.
  int learned = 0;
  for (const std::string& d : run.decisions) {
    const std::size_t at = d.find("; last frame dsrb");
    if (at == std::string::npos || d.find("its first: cold", at) != std::string::npos) continue;
    ++learned;
    EXPECT_GT(std::stod(d.substr(d.find(" took ", at) + 6)), 60.0) << d;
  }
  EXPECT_GT(learned, 0) << "never learned from a DSRB frame";
  for (std::size_t f = run.decisions.size() - 4; f < run.decisions.size(); ++f)
    EXPECT_EQ(run.decisions[f].rfind("dsrb", 0), std::string::npos) << "frame " << f << " still chose DSRB: " << run.decisions[f];
}

// What auto learns of a frame counts the preparation as its caller's measure does in a steady
// run: every compositor made to spend half a second preparing, a caller that prepares before what
// it measures (no render end given, as composite-bench leaves its preparation out of the frame)
// teaches times under that, also for the frames in which auto prepares inside compose — always
// the first, with nothing run before; until 2026-12-25 a frame that switched taught TOD-Tree to
// be slower than it ran in steady frames (BENCHMARKS.md, "Ranks sharing cores, and the
// preparation `auto` learns"); a caller whose render ended before it prepared (scrim render)
// teaches more than that for every compositor that prepares.
TEST(AutoCompositor, LearnsThePreparationAsItsCallerMeasuresIt) {
  if (comm::Communicator::world().size() < 2) GTEST_SKIP() << "one rank composites nothing";
  constexpr double kPrepare = 0.5;  // more than a cold first frame takes on a loaded machine
  constexpr int kFrames = 6;
  const Scenario& s = kScenarios[0];
  auto slow_prepare = [](const std::string& name) {
    return std::make_unique<Slowed>(composite::make_compositor(name), Slowed::Extra{.prepare = kPrepare});
  };
  const Frames outside = run_frames(s, kFrames, [](int) { return 0.01; }, 0, slow_prepare);
  const Frames inside = run_frames(s, kFrames, [](int) { return 0.01; }, 1e-3, slow_prepare);
  if (comm::Communicator::world().rank() != (s.display < 0 ? comm::Communicator::world().size() - 1 : s.display)) return;
  // Every frame learned from, in order: its compositor and what it took (ms). Decision f tells of
  // frame f − 1.
  auto learned = [](const Frames& run) {
    std::vector<std::pair<std::string, double>> out;
    for (std::size_t f = 1; f < run.decisions.size(); ++f) {
      const std::string& d = run.decisions[f];
      const std::size_t at = d.find("; last frame ");
      if (at == std::string::npos) continue;
      const std::string& ran = run.decisions[f - 1];
      out.emplace_back(ran.substr(0, ran.find_first_of(" ,")), std::stod(d.substr(d.find(" took ", at) + 6)));
    }
    return out;
  };
  const auto before_measure = learned(outside);
  ASSERT_EQ(before_measure.size(), static_cast<std::size_t>(kFrames - 1));  // the first frame's included
  for (const auto& [compositor, ms] : before_measure) EXPECT_LT(ms, 1e3 * kPrepare) << compositor;
  int prepared = 0;
  for (const auto& [compositor, ms] : learned(inside)) {
    if (compositor == "dsrb") continue;  // started before rendering: nothing to prepare
    ++prepared;
    EXPECT_GT(ms, 1e3 * kPrepare) << compositor;
  }
  EXPECT_GT(prepared, 0);
}

}  // namespace
}  // namespace scrim
