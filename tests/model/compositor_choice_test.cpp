// The choice of --compositor auto on constructed inputs: balanced full images choose a
// compositor that starts after rendering, strongly skewed renders choose DSRB, very
// sparse images a sparse encoding; identical inputs give identical choices; what it learns
// moves the choice; close untried contenders are tried; near ties keep the incumbent; on one
// node, TOD-Tree's pieces read in place cost no bandwidth; ranks sharing cores multiply the
// phases every rank works in.
#include <gtest/gtest.h>

#include <algorithm>

#include "scrim/model/compositor_choice.hpp"

namespace scrim::model {
namespace {

ChoiceInputs full_images(int P, int w, int h, const Machine& m) {
  ChoiceInputs in;
  in.machine = m;
  in.width = w;
  in.height = h;
  in.rects.assign(static_cast<std::size_t>(P), Rect{0, 0, w, h});
  return in;
}

// Even renders of full images: a compositor that starts after rendering (TOD-Tree, radix-k or
// binary swap — their α-β figures are within a few per cent of each other), not DSRB.
TEST(CompositorChoice, BalancedFullImagesChooseATreeOrSwapNotDsrb) {
  ChoiceInputs in = full_images(64, 2048, 2048, edison());
  in.renders = render_spread(std::vector<double>(64, 0.1));
  in.active_fraction = 1;
  const Choice c = choose_compositor(in);
  EXPECT_NE(c.best.compositor, "dsrb") << c.reason;
  EXPECT_EQ(c.best.encoding, "dense");
  EXPECT_EQ(c.best.predicted_s, c.candidates.front().predicted_s);
  for (const Candidate& o : c.candidates) EXPECT_LE(c.best.predicted_s, o.predicted_s) << o.describe();
}

// On one node with TOD-Tree's node window its stage-1 pieces are read in place: its price loses
// exactly that stage's bandwidth (the same stage priced with β = 0), every other candidate keeps
// its own, and TOD-Tree, which the node window made the fastest there, is the first choice.
TEST(CompositorChoice, PiecesReadInPlaceOnOneNodeCostNoBandwidth) {
  for (int P : {4, 8}) {
    ChoiceInputs in = full_images(P, 2048, 2048, default_machine());
    in.renders = render_spread(std::vector<double>(static_cast<std::size_t>(P), 0.01));
    in.active_fraction = 1;
    const Choice through_mpi = choose_compositor(in);
    EXPECT_NE(through_mpi.best.compositor, "tod-tree") << "priced through MPI: " << through_mpi.reason;
    in.in_place_group = P;  // every rank on one node
    const Choice in_place = choose_compositor(in);
    EXPECT_EQ(in_place.best.compositor, "tod-tree") << in_place.reason;
    ASSERT_EQ(through_mpi.candidates.size(), in_place.candidates.size());
    for (const Candidate& a : through_mpi.candidates) {
      const auto b = std::find_if(in_place.candidates.begin(), in_place.candidates.end(),
                                  [&](const Candidate& o) { return o.key() == a.key(); });
      ASSERT_NE(b, in_place.candidates.end()) << a.describe();
      EXPECT_EQ(std::pair(b->r, b->k), std::pair(a.r, a.k)) << a.describe();  // on one node r = P either way
      if (a.compositor != "tod-tree") {
        EXPECT_DOUBLE_EQ(b->model_s, a.model_s) << a.describe();
        continue;
      }
      Machine no_bandwidth = in.machine;
      no_bandwidth.beta = 0;
      const double n = 2048.0 * 2048.0;
      const double saved = tod_tree(P, n, a.r, a.k, in.machine, Rounds::Integer).terms.front().seconds -
                           tod_tree(P, n, a.r, a.k, no_bandwidth, Rounds::Integer).terms.front().seconds;
      EXPECT_GT(saved, 0) << a.describe();
      EXPECT_NEAR(b->model_s, a.model_s - saved, 1e-12) << a.describe();
    }
  }
}

// Where ranks share cores, the phases every rank works in take as many times longer as ranks
// share a core, and the gather into the display (one rank receiving) does not: eight ranks on two
// cores put binary swap and radix-k, which copy and blend on every rank all frame, further behind
// TOD-Tree, whose stage 1 reads in place — as measured there (BENCHMARKS.md, "Ranks sharing cores").
TEST(CompositorChoice, RanksSharingCoresMultiplyThePhasesEveryRankWorksIn) {
  constexpr int P = 8, W = 1024, H = 1024;
  ChoiceInputs in = full_images(P, W, H, default_machine());
  for (int i = 0; i < P; ++i) {  // bricks: two ranks over each quarter of the screen
    const int x = (i / 2) % 2 * W / 2, y = i / 4 * H / 2;
    in.rects[static_cast<std::size_t>(i)] = Rect{x, y, x + W / 2, y + H / 2};
  }
  in.renders = render_spread(std::vector<double>(P, 0.01));
  in.active_fraction = 1;
  in.in_place_group = P;
  in.allow_overlap = false;
  const Choice own_cores = choose_compositor(in);
  in.ranks_per_core = 4;
  const Choice shared = choose_compositor(in);
  ASSERT_EQ(own_cores.candidates.size(), shared.candidates.size());
  // Every candidate's final gather: P holders (TOD-Tree's r = P here) into the display.
  const double gather = in.machine.alpha + in.machine.beta * W * H * (P - 1) / P;
  auto find = [](const Choice& c, const std::string& key) {
    return *std::find_if(c.candidates.begin(), c.candidates.end(), [&](const Candidate& o) { return o.key() == key; });
  };
  for (const Candidate& a : own_cores.candidates) {
    const Candidate b = find(shared, a.key());
    EXPECT_NEAR(b.model_s - gather, 4 * (a.model_s - gather), 1e-12) << a.describe();
  }
  const double tod = find(shared, "tod-tree/dense").model_s;
  for (const char* other : {"binary-swap/dense", "radix-k/dense"}) {
    EXPECT_LT(find(own_cores, other).model_s, 1.25 * find(own_cores, "tod-tree/dense").model_s) << other;
    EXPECT_GT(find(shared, other).model_s, 1.25 * tod) << other;
  }
  EXPECT_EQ(shared.best.compositor, "tod-tree") << shared.reason;
  EXPECT_NE(shared.situation.find("4 ranks a core"), std::string::npos) << shared.situation;
  // DSRB's pairings are every rank's work too.
  in.allow_overlap = true;
  in.ranks_per_core = 1;
  const double dsrb_own = find(choose_compositor(in), "dsrb/dense").model_s;
  in.ranks_per_core = 4;
  EXPECT_GT(find(choose_compositor(in), "dsrb/dense").model_s - gather, 3.5 * (dsrb_own - gather));
}

TEST(CompositorChoice, StronglySkewedRendersChooseDsrb) {
  ChoiceInputs in = full_images(16, 1024, 1024, default_machine());
  std::vector<double> seconds(16, 0.05);
  seconds[5] = 0.5;  // one brick takes ten times as long
  in.renders = render_spread(seconds);
  in.active_fraction = 0.9;
  const Choice c = choose_compositor(in);
  EXPECT_EQ(c.best.compositor, "dsrb") << c.reason;
  // Without the imbalance it is not DSRB, and without overlap it cannot be.
  in.renders = render_spread(std::vector<double>(16, 0.05));
  EXPECT_NE(choose_compositor(in).best.compositor, "dsrb");
  in.renders = render_spread(seconds);
  in.allow_overlap = false;
  EXPECT_NE(choose_compositor(in).best.compositor, "dsrb");
}

// DSRB's one scheduler takes every rank's messages in turn: with even renders its prediction
// grows by at least α a rank (the first contacts alone), at 2,048 ranks enough that it is not
// among the contenders worth a try; a render spread that lasts longer hides that cost (the
// messages arrive while the others render).
TEST(CompositorChoice, DsrbsSchedulerCostsALatencyPerRankUnlessRendersHideIt) {
  Machine simulated = edison();
  simulated.alpha = 1.25e-6;  // `scrim calibrate` on the simulated Edison (platforms/calibration_edison.json)
  auto tiles = [&](int P) {  // 32² tiles side by side, rows of 64, even renders
    ChoiceInputs in;
    in.machine = simulated;
    in.width = in.height = 2048;
    for (int i = 0; i < P; ++i) {
      const int x = 32 * (i % 64), y = 32 * (i / 64 % 64);
      in.rects.push_back(Rect{x, y, x + 32, y + 32});
    }
    in.renders = render_spread(std::vector<double>(static_cast<std::size_t>(P), 0.01));
    in.active_fraction = 1;
    return in;
  };
  auto dsrb = [](const Choice& c) {
    return *std::find_if(c.candidates.begin(), c.candidates.end(), [](const Candidate& x) { return x.key() == "dsrb/dense"; });
  };
  const ChoiceInputs small = tiles(256), large = tiles(2048);
  const Choice many = choose_compositor(large);
  EXPECT_GE(dsrb(many).model_s - dsrb(choose_compositor(small)).model_s, (2048 - 256) * simulated.alpha);
  EXPECT_GT(dsrb(many).predicted_s, many.best.predicted_s * (1 + large.explore_margin)) << many.reason;
  ChoiceInputs late = large;  // one rank 100 ms late
  std::vector<double> seconds(2048, 0.01);
  seconds[7] = 0.11;
  late.renders = render_spread(seconds);
  const Choice waiting = choose_compositor(late);
  EXPECT_EQ(waiting.best.compositor, "dsrb") << waiting.reason;
  EXPECT_LT(dsrb(waiting).model_s, dsrb(many).model_s - 2048 * simulated.alpha);
}

TEST(CompositorChoice, TheRenderSpreadIsTheSlowestRankAndTheMean) {
  const RenderSpread s = render_spread({0.1, 0.4, 0.2, 0.4, 0.1});
  EXPECT_TRUE(s.known());
  EXPECT_DOUBLE_EQ(s.slowest, 0.4);
  EXPECT_EQ(s.slowest_rank, 1);  // the first of a tie
  EXPECT_DOUBLE_EQ(s.mean, 0.24);
  EXPECT_FALSE(render_spread({}).known());
  EXPECT_FALSE(render_spread({0.1, -1, 0.2}).known());  // a rank that does not know its render time
  // Not known: the choice is the one of no render times at all.
  ChoiceInputs in = full_images(8, 1024, 1024, default_machine());
  in.renders = render_spread({0.1, -1, 0.2, 0.1, 0.1, 0.1, 0.1, 0.1});
  EXPECT_NE(choose_compositor(in).reason.find("render times not known yet"), std::string::npos);
}

TEST(CompositorChoice, VerySparseImagesChooseTheSparseEncoding) {
  ChoiceInputs in = full_images(8, 1024, 1024, default_machine());
  in.active_fraction = 0.1;
  EXPECT_EQ(choose_compositor(in).best.encoding, "sparse");
  in.active_fraction = 0.95;
  EXPECT_EQ(choose_compositor(in).best.encoding, "dense");
  in.active_fraction = -1;  // not measured yet: each piece decides
  EXPECT_EQ(choose_compositor(in).best.encoding, "auto");
  // Sparse is predicted cheaper than the same compositor dense.
  in.active_fraction = 0.1;
  const double sparse = choose_compositor(in).best.predicted_s;
  in.active_fraction = 0.95;
  EXPECT_LT(sparse, choose_compositor(in).best.predicted_s);
}

// Between the thresholds the per-piece rule (auto) is the first guess, and dense is priced
// beside it: when the runs are measured slower (shared memory, where bytes are cheap), dense wins.
TEST(CompositorChoice, DenseStaysACandidateThatLearningCanChoose) {
  ChoiceInputs in = full_images(8, 1024, 1024, default_machine());
  in.active_fraction = 0.5;
  Choice c = choose_compositor(in);
  EXPECT_EQ(c.best.encoding, "auto") << c.reason;
  const auto dense = std::find_if(c.candidates.begin(), c.candidates.end(),
                                  [&](const Candidate& o) { return o.compositor == c.best.compositor && o.encoding == "dense"; });
  ASSERT_NE(dense, c.candidates.end());
  for (const Candidate& o : c.candidates) in.correction[o.key()] = o.encoding == "dense" ? 1.0 : 1.6;
  c = choose_compositor(in);
  EXPECT_EQ(c.best.encoding, "dense") << c.reason;
  // An encoding not measured yet takes its compositor's factor in the other one.
  in.correction.clear();
  in.correction[c.best.compositor + "/auto"] = 2.0;
  in.default_correction = 1.0;
  for (const Candidate& o : choose_compositor(in).candidates) {
    if (o.compositor == c.best.compositor) {
      EXPECT_DOUBLE_EQ(o.predicted_s, 2.0 * o.model_s) << o.describe();
    }
  }
  // Dense images have no other candidate encoding.
  in.active_fraction = 0.95;
  for (const Candidate& o : choose_compositor(in).candidates) EXPECT_EQ(o.encoding, "dense") << o.describe();
}

// What an encoding did to one compositor carries over to another measured in only one of them:
// the runs' scan and the bytes they save are the machine's, not the compositor's.
TEST(CompositorChoice, AnEncodingsEffectCarriesOverBetweenCompositors) {
  ChoiceInputs in = full_images(8, 1024, 1024, default_machine());
  in.active_fraction = 0.5;  // auto and dense are both candidates
  in.correction = {{"dsrb/auto", 2.0}, {"dsrb/dense", 1.0}, {"tod-tree/auto", 1.6}};
  for (const Candidate& c : choose_compositor(in).candidates) {
    if (c.key() == "tod-tree/dense") {
      EXPECT_DOUBLE_EQ(c.predicted_s, 0.8 * c.model_s);  // 1.6 × 1.0 / 2.0
    }
    if (c.key() == "radix-k/auto") {
      EXPECT_DOUBLE_EQ(c.predicted_s, in.default_correction * c.model_s);
    }
  }
}

// Exploration tries every compositor, but a second encoding only of the leading one: the others
// are ranked by the factor they borrow.
TEST(CompositorChoice, ASecondEncodingIsTriedOnlyForTheLeadingCompositor) {
  ChoiceInputs in = full_images(8, 1024, 1024, default_machine());
  in.active_fraction = 0.5;
  in.allow_overlap = false;
  const Choice base = choose_compositor(in);
  // Every compositor measured in the per-piece encoding, all as predicted; dense measured only
  // for the one that leads, a little faster: the others' dense is not tried.
  for (const Candidate& c : base.candidates)
    if (c.encoding == "auto") in.correction[c.key()] = 1.0;
  const std::string leader = base.best.compositor;
  in.correction[leader + "/dense"] = 0.9;
  Choice c = choose_compositor(in);
  EXPECT_EQ(c.best.key(), leader + "/dense") << c.reason;
  EXPECT_EQ(c.reason.find("trying"), std::string::npos) << c.reason;
  // Without the leader's dense measured, it is tried (the leader's, not another's): the two
  // encodings are priced alike here (the runs' scan is the sparse encoding's), within the margin.
  in.correction.erase(leader + "/dense");
  c = choose_compositor(in);
  EXPECT_EQ(c.best.key(), leader + "/dense") << c.reason;
  EXPECT_NE(c.reason.find("trying"), std::string::npos) << c.reason;
}

TEST(CompositorChoice, IdenticalInputsGiveIdenticalChoices) {
  ChoiceInputs in = full_images(12, 800, 600, default_machine());
  in.rects[3] = Rect{};
  in.rects[7] = Rect{100, 50, 300, 400};
  in.renders = render_spread({0.1, 0.2, 0.1, 0, 0.3, 0.1, 0.1, 0.1, 0.15, 0.1, 0.1, 0.12});
  in.active_fraction = 0.5;
  in.correction = {{"radix-k/auto", 1.5}};
  in.default_correction = 1.2;
  const Choice a = choose_compositor(in), b = choose_compositor(in);
  EXPECT_EQ(a.best.key(), b.best.key());
  EXPECT_EQ(a.best.describe(), b.best.describe());
  EXPECT_EQ(a.reason, b.reason);
  EXPECT_EQ(a.best.predicted_s, b.best.predicted_s);
}

TEST(CompositorChoice, PersistentMispredictionMovesTheChoice) {
  ChoiceInputs in = full_images(64, 2048, 2048, edison());
  in.active_fraction = 1;
  const Choice first = choose_compositor(in);
  // Measured three times slower than predicted, every other candidate as predicted.
  for (const Candidate& c : first.candidates) in.correction[c.key()] = 1.0;
  in.correction[first.best.key()] = 3.0;
  const Choice second = choose_compositor(in);
  EXPECT_NE(second.best.key(), first.best.key()) << second.reason;
  EXPECT_NEAR(second.candidates.back().predicted_s, 3 * first.best.model_s, 1e-12 + 1e-9 * first.best.model_s);
}

TEST(CompositorChoice, TriesCloseContendersBeforeSettlingAndKeepsTheIncumbentInNearTies) {
  ChoiceInputs in = full_images(8, 1024, 1024, default_machine());
  in.active_fraction = 1;
  const Choice base = choose_compositor(in);
  ASSERT_GE(base.candidates.size(), 2u);
  // Only the best measured: the next one, if close, is tried.
  in.correction[base.best.key()] = 1.0;
  const Candidate& runner = base.candidates[1];
  const Choice explore = choose_compositor(in);
  if (runner.predicted_s <= base.best.predicted_s * (1 + in.explore_margin))
    EXPECT_EQ(explore.best.key(), runner.key()) << explore.reason;
  else
    EXPECT_EQ(explore.best.key(), base.best.key());
  // Everything measured as predicted, the runner-up the incumbent and within the margin: kept.
  for (const Candidate& c : base.candidates) in.correction[c.key()] = 1.0;
  in.incumbent = runner.key();
  in.switch_margin = runner.predicted_s / base.best.predicted_s;  // wide enough for this runner
  EXPECT_EQ(choose_compositor(in).best.key(), runner.key());
  in.switch_margin = 0;
  EXPECT_EQ(choose_compositor(in).best.key(), base.best.key());
}

// The switch margin grows with the incumbent's own scatter: 2 % while its measurements agree, 5 %
// while they are too few to say, half their spread over their median when they scatter, at most
// 50 %.
TEST(CompositorChoice, TheSwitchMarginFollowsTheIncumbentsScatter) {
  EXPECT_DOUBLE_EQ(switch_margin_for({}), 0.05);
  EXPECT_DOUBLE_EQ(switch_margin_for({1.0, 2.0}), 0.05);               // too few to judge
  EXPECT_DOUBLE_EQ(switch_margin_for({1.3, 1.3, 1.3, 1.3, 1.3}), 0.02);  // deterministic (simulation)
  EXPECT_DOUBLE_EQ(switch_margin_for({1.0, 1.02, 0.99}), 0.02);         // half their spread, 1.5 %: the floor
  EXPECT_NEAR(switch_margin_for({1.0, 1.06, 0.98}), 0.04, 1e-12);       // above the floor: half the spread
  EXPECT_NEAR(switch_margin_for({1.0, 1.2, 0.9, 1.1, 1.0}), 0.15, 1e-12);
  EXPECT_NEAR(switch_margin_for({2.0, 2.4, 1.8, 2.2, 2.0}), 0.15, 1e-12);  // relative, not absolute
  EXPECT_DOUBLE_EQ(switch_margin_for({0.5, 1.0, 3.0}), 0.5);             // at most half
}

}  // namespace
}  // namespace scrim::model
