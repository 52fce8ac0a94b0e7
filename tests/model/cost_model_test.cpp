// The cost models reproduce the dissertation's figure (p = 64, n = 2048², r = 16, k = 4 on
// Edison: eq. 4.4 = 0.0166 s) and hand computations of every equation for a second case; the
// integer-rounds variant prices the localities the implementation forms; the automatic choice
// of r and k is the cheapest; the Edison preset follows sec. 4.3.3.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "scrim/base/error.hpp"
#include "scrim/comm/tod_tree_layout.hpp"
#include "scrim/model/cost_model.hpp"

namespace scrim {
namespace {

TEST(CostModel, TheDissertationsEdisonCase) {
  model::Cost c = model::tod_tree(64, 2048.0 * 2048, 16, 4, model::edison());
  EXPECT_NEAR(c.total, 0.0166, 0.00005);  // eq. 4.4 as printed ("around 0.015 s" in the text)
  ASSERT_EQ(c.terms.size(), 3u);
  // The stages alone: (15 + 3 + 1)(α + nβ/r) + 18·nγ/r.
  const double piece = 0.25e-6 + 2048.0 * 2048 * 1.86e-9 / 16, blend = 2048.0 * 2048 * 8.1e-12 / 16;
  EXPECT_NEAR(c.stages_total, 19 * piece + 18 * blend, 1e-12);
}

// Second case, by hand: p = 8, n = 1000, α = 1 µs, β = 10 ns, γ = 1 ns.
const model::Machine kHand{1e-6, 1e-8, 1e-9, "hand"};

TEST(CostModel, TodTreeByHand) {
  // r = 2, k = 2: α + nβ/r = 1 + 5 = 6 µs; nγ/r = 0.5 µs; log₂(8/2) = 2.
  model::Cost c = model::tod_tree(8, 1000, 2, 2, kHand);
  EXPECT_NEAR(c.terms[0].seconds, 1 * (6e-6 + 0.5e-6), 1e-15);  // eq. 4.1: (r − 1)[…]
  EXPECT_NEAR(c.terms[1].seconds, 2 * 1 * (6e-6 + 0.5e-6), 1e-15);  // eq. 4.2: 2 rounds × (k − 1)[…]
  EXPECT_NEAR(c.terms[2].seconds, 6e-6, 1e-15);                   // eq. 4.3
  EXPECT_NEAR(c.total, (2 * 2 + 1 * 2 - 1) * 6e-6 + (2 + 1 * 2 - 1) * 0.5e-6, 1e-15);  // eq. 4.4: 31.5 µs
}

TEST(CostModel, DirectSendBinarySwapRadixKByHand) {
  // (β + γ)·n·(p − 1)/p = 11 ns · 1000 · 7/8 = 9.625 µs.
  EXPECT_NEAR(model::direct_send(8, 1000, kHand).total, 7e-6 + 9.625e-6, 1e-15);     // eq. 4.5
  EXPECT_NEAR(model::binary_swap(8, 1000, kHand).total, 3e-6 + 9.625e-6, 1e-15);     // eq. 4.6
  // 12 ranks run as they run: a fold of whole images (1 µs + 11 µs), then eq. 4.6 over 8.
  EXPECT_NEAR(model::binary_swap(12, 1000, kHand).total, 12e-6 + 3e-6 + 9.625e-6, 1e-15);
  EXPECT_NEAR(model::radix_k(8, 1000, {4, 2}, kHand).total, 4e-6 + 9.625e-6, 1e-15);  // eq. 4.7
  EXPECT_THROW(model::radix_k(8, 1000, {4, 4}, kHand), Error);
}

TEST(CostModel, IntegerRoundsPriceTheLocalitiesThatRun) {
  // 25 ranks, r = 4, k = 4: six localities (the last of five), two whole tree rounds.
  model::Cost real = model::tod_tree(25, 1000, 4, 4, kHand, model::Rounds::Real);
  model::Cost whole = model::tod_tree(25, 1000, 4, 4, kHand, model::Rounds::Integer);
  const double step = 1e-6 + 1000 * 1e-8 / 4 + 1000 * 1e-9 / 4;
  EXPECT_NEAR(whole.terms[0].seconds, 4 * step, 1e-15);      // waits for 4 other members
  EXPECT_NEAR(whole.terms[1].seconds, 2 * 3 * step, 1e-15);  // ⌈log₄ 6⌉ = 2 rounds
  EXPECT_NEAR(real.terms[1].seconds, std::log(25.0 / 4) / std::log(4.0) * 3 * step, 1e-15);
}

// A last locality smaller than r: 2,048 = 13 × 149 + 111, so 38 of its 111 members own two
// regions, receive 2 × 110 pieces in stage 1 and carry two regions through the tree. Priced as
// if every rank had a full locality's 148 pieces, r = 149 came out 0.1 % cheaper than r = 128
// with the simulated Edison's α, β, γ, and ran 3.85 ms against 3.45 (BENCHMARKS.md). Below the
// cap the same mistake chose r = 66 on 131 ranks (66 + 65: 64 members with two regions, 128
// pieces against 65), which ran 23.4 ms against r = 87's 18.0.
TEST(CostModel, APartialLocalityIsPricedByItsBusiestMember) {
  const model::Machine m{1.2523e-6, 1.8626e-9, 1.7361e-11, "simulated Edison"};
  const double n = 2048.0 * 2048;
  const double step = m.alpha + n * m.beta / 149 + n * m.gamma / 149;
  const model::Cost c = model::tod_tree(2048, n, 149, 16, m, model::Rounds::Integer);  // 14 localities
  EXPECT_NEAR(c.terms[0].seconds, 220 * step, 1e-12);          // stage 1: 2 × 110 pieces
  EXPECT_NEAR(c.terms[1].seconds, 2 * 1 * 15 * step, 1e-12);   // two regions, one round of k − 1
  EXPECT_NEAR(c.terms[2].seconds, m.alpha + n * m.beta / 149, 1e-15);  // locality 0 is full
  const double step66 = m.alpha + n * m.beta / 66 + n * m.gamma / 66;
  EXPECT_NEAR(model::tod_tree(131, n, 66, 2, m, model::Rounds::Integer).terms[0].seconds, 128 * step66, 1e-12);
  const model::TodParameters best = model::best_tod_parameters(131, n, m, 131);
  EXPECT_NE(best.r, 66);
  EXPECT_LT(model::tod_tree(131, n, best.r, best.k, m, model::Rounds::Integer).stages_total,
            model::tod_tree(131, n, 66, 2, m, model::Rounds::Integer).stages_total);
  // p < r: one locality of p members, each with ⌈r/p⌉ regions (3 ranks, r = 4: 2 × 2 pieces).
  const model::Cost small = model::tod_tree(3, 1000, 4, 2, kHand, model::Rounds::Integer);
  const double step4 = 1e-6 + 1000 * 1e-8 / 4 + 1000 * 1e-9 / 4;
  EXPECT_NEAR(small.terms[0].seconds, 4 * step4, 1e-15);
  EXPECT_NEAR(small.terms[2].seconds, 2 * (1e-6 + 1000 * 1e-8 / 4), 1e-15);
}

// Stage 1's all-to-all contends once a locality straddles two network groups, which eq. 4.1 does
// not see (2,048 simulated Edison ranks, 2048²: r = 256 92.6 ms, r = 128 19.6): the automatic
// choice stays at or below 128 regions. Uncapped, the simulated Edison's α, β, γ pick r = 256 on
// 2,048 ranks and the dissertation's Edison figures 512.
TEST(CostModel, TheAutomaticLocalityHasAtMost128Members) {
  const model::Machine simulated{1.2523e-6, 1.8626e-9, 1.7361e-11, "simulated Edison"};
  const model::Machine high_latency{2e-5, 1.86e-9, 8.1e-12, "α 20 µs"};
  for (const model::Machine& m : {model::edison(), simulated, high_latency})
    for (int p : {256, 1536, 2048, 4096, 8192}) {
      const model::TodParameters best = model::best_tod_parameters(p, 2048.0 * 2048, m, p);
      EXPECT_LE(best.r, model::kLargestAutomaticLocality) << "p=" << p << " " << m.source;
    }
  EXPECT_EQ(model::best_tod_parameters(2048, 2048.0 * 2048, simulated, 2048).r, 128);
}

TEST(CostModel, AutomaticParametersAreTheCheapest) {
  for (int p : {2, 5, 16, 48, 100})
    for (double n : {1e4, 4e6}) {
      model::TodParameters best = model::best_tod_parameters(p, n, model::edison(), 256);
      const double cost = model::tod_tree(p, n, best.r, best.k, model::edison(), model::Rounds::Integer).stages_total;
      for (int r = 1; r <= p; ++r)
        for (int k = 2; k <= 64; ++k)
          EXPECT_LE(cost, model::tod_tree(p, n, r, k, model::edison(), model::Rounds::Integer).stages_total * 1.001)
              << "p=" << p << " r=" << r << " k=" << k;
    }
}

// The search stops raising k once one round spans every locality; it must pick exactly what the
// full search over k = 2…64 picks, ties included (the rule: cheaper by 0.1 %, else within 0.1 %
// and fewer rounds).
TEST(CostModel, AutomaticParametersEqualTheFullSearch) {
  for (int p : {1, 2, 3, 7, 8, 25, 64, 100, 256, 1000})
    for (double n : {1e3, 1e6, 1.6e7}) {
      const model::Machine m = model::edison();
      model::TodParameters full;
      double best_cost = std::numeric_limits<double>::infinity();
      int best_rounds = std::numeric_limits<int>::max();
      for (int r = 1; r <= std::min(p, model::kLargestAutomaticLocality); ++r)
        for (int k = 2; k <= 64; ++k) {
          const int rounds = comm::TodTreeLayout(p, r, k).tree_rounds();
          const double cost = model::tod_tree(p, n, r, k, m, model::Rounds::Integer).stages_total;
          if (cost < best_cost * 0.999 || (cost <= best_cost * 1.001 && rounds < best_rounds)) {
            best_cost = cost;
            best_rounds = rounds;
            full = {r, k};
          }
        }
      const model::TodParameters got = model::best_tod_parameters(p, n, m, 512);
      EXPECT_EQ(got.r, full.r) << "p=" << p << " n=" << n;
      EXPECT_EQ(got.k, full.k) << "p=" << p << " n=" << n;
    }
}

// Where the ranks come in groups that read each other's pixels in place (nodes under TOD-Tree's
// node window), a locality inside a group pays its stage 1 without bandwidth: the search is the
// full search with those localities priced so. Two nodes of four ranks at 2048²: the localities
// become the nodes (r = 4), where through MPI one locality of all eight ranks is cheapest. On one
// node (a group of every rank) the choice stays the model's r = P here.
TEST(CostModel, LocalitiesInsideNodesPriceTheirStageOneInPlace) {
  const model::Machine m = model::default_machine();
  model::Machine in_place = m;
  in_place.beta = 0;
  const double n = 2048.0 * 2048;
  for (int p : {4, 8, 12, 16})
    for (int group : {0, 2, 4, p}) {
      if (group > 0 && p % group != 0) continue;
      model::TodParameters full;
      double best_cost = std::numeric_limits<double>::infinity();
      int best_rounds = std::numeric_limits<int>::max();
      for (int r = 1; r <= p; ++r)
        for (int k = 2; k <= 64; ++k) {
          const model::Cost c = model::tod_tree(p, n, r, k, m, model::Rounds::Integer);
          const double stage1 = model::tod_stage1_in_place(r, group)
                                    ? model::tod_tree(p, n, r, k, in_place, model::Rounds::Integer).terms.front().seconds
                                    : c.terms.front().seconds;
          const double cost = c.stages_total - c.terms.front().seconds + stage1;
          const int rounds = comm::TodTreeLayout(p, r, k).tree_rounds();
          if (cost < best_cost * 0.999 || (cost <= best_cost * 1.001 && rounds < best_rounds)) {
            best_cost = cost;
            best_rounds = rounds;
            full = {r, k};
          }
        }
      const model::TodParameters got = model::best_tod_parameters(p, n, m, p, group);
      EXPECT_EQ(std::pair(got.r, got.k), std::pair(full.r, full.k)) << "p=" << p << " group=" << group;
    }
  EXPECT_EQ(model::best_tod_parameters(8, n, m, 8, 0).r, 8);
  EXPECT_EQ(model::best_tod_parameters(8, n, m, 8, 4).r, 4);
  for (int p = 2; p <= 17; ++p)
    EXPECT_EQ(model::best_tod_parameters(p, n, m, p, p).r, model::best_tod_parameters(p, n, m, p).r) << "p=" << p;
  EXPECT_TRUE(model::tod_stage1_in_place(4, 8));
  EXPECT_FALSE(model::tod_stage1_in_place(8, 4));  // a locality over two nodes
  EXPECT_FALSE(model::tod_stage1_in_place(3, 8));
  EXPECT_FALSE(model::tod_stage1_in_place(1, 8));  // nothing to read
  EXPECT_FALSE(model::tod_stage1_in_place(4, 0));
}

TEST(CostModel, EdisonPresetFollowsTheDissertation) {
  EXPECT_EQ(model::edison_preset(32).r, 16);
  EXPECT_EQ(model::edison_preset(64).r, 16);
  EXPECT_EQ(model::edison_preset(128).r, 32);
  EXPECT_EQ(model::edison_preset(256).r, 32);
  EXPECT_EQ(model::edison_preset(1024).r, 64);
  EXPECT_EQ(model::edison_preset(4096).r, 128);
  EXPECT_EQ(model::edison_preset(4096).k, 32);  // one round: 4096 / 128
  EXPECT_EQ(model::edison_preset(64).k, 4);
  EXPECT_EQ(model::edison_preset(8).r, 8);      // r ≤ p
}

TEST(CostModel, RefusesBadParameters) {
  EXPECT_THROW(model::tod_tree(8, 1000, 0, 2, kHand), Error);
  EXPECT_THROW(model::tod_tree(8, 1000, 2, 1, kHand), Error);
  EXPECT_THROW(model::tod_tree(0, 1000, 2, 2, kHand), Error);
}

}  // namespace
}  // namespace scrim
