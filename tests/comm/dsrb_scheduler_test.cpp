// DSRB's scheduler (Algorithms 4 and 5) fed with events, without MPI: chains, pruning,
// collectors, pairing, termination — and, under random arrival orders, that every rank's work
// is done exactly once and every merge joins images contiguous in visibility order, so that the
// composite is exact.
#include "scrim/comm/dsrb_scheduler.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <deque>
#include <map>
#include <random>
#include <set>

#include "scrim/base/error.hpp"

namespace scrim::comm {
namespace {

std::vector<Rect> strips(int width, int height, int r) {
  std::vector<Rect> s;
  for (int i = 0; i < r; ++i) s.push_back({0, height * i / r, width, height * (i + 1) / r});
  return s;
}

TEST(DsrbScheduler, ChainsKeepTheRanksThatCanCoverTheRegionInDepthOrder) {
  // Four regions of a 100×40 image (rows 0–9, 10–19, …); ranks front to back 3, 1, 0, 2.
  const std::vector<int> order{3, 1, 0, 2};
  const std::vector<Rect> expected{{0, 0, 100, 15}, {0, 0, 100, 40}, {0, 25, 100, 40}, {0, 12, 50, 22}};
  DsrbScheduler s(order, expected, strips(100, 40, 4), {.spread_collectors = false});
  EXPECT_EQ(s.chain(0), (std::vector<int>{3, 1}));
  EXPECT_EQ(s.chain(1), (std::vector<int>{3, 1, 2}));
  EXPECT_EQ(s.chain(2), (std::vector<int>{1, 0, 2}));
  EXPECT_EQ(s.chain(3), (std::vector<int>{1, 0}));
  // As published, chains shorter than r = 4 collect at their last rank.
  EXPECT_EQ(s.collectors(1), (std::vector<int>{2}));
  EXPECT_EQ(s.collectors(2), (std::vector<int>{2}));
  EXPECT_EQ(s.collectors(3), (std::vector<int>{0}));
  EXPECT_FALSE(s.done());
  // Spread: region i's collector is its chain's rank at i mod length.
  DsrbScheduler spread(order, expected, strips(100, 40, 4));
  EXPECT_EQ(spread.collectors(0), (std::vector<int>{3}));  // 0 mod 2
  EXPECT_EQ(spread.collectors(1), (std::vector<int>{1}));  // 1 mod 3
  EXPECT_EQ(spread.collectors(2), (std::vector<int>{2}));  // 2 mod 3
  EXPECT_EQ(spread.collectors(3), (std::vector<int>{0}));  // 3 mod 2
}

TEST(DsrbScheduler, CollectorsAreTheIthRankAndEveryRthAfter) {
  std::vector<int> order;
  std::vector<Rect> expected;
  for (int u = 0; u < 9; ++u) {
    order.push_back(u);
    expected.push_back({0, 0, 8, 8});
  }
  DsrbScheduler s(order, expected, strips(8, 8, 4));  // every chain has all 9 ranks
  EXPECT_EQ(s.collectors(0), (std::vector<int>{0, 4, 8}));
  EXPECT_EQ(s.collectors(1), (std::vector<int>{1, 5}));
  EXPECT_EQ(s.collectors(3), (std::vector<int>{3, 7}));
}

TEST(DsrbScheduler, RegionsNobodyCanReachAreDoneFromTheStart) {
  DsrbScheduler s({0, 1}, {{0, 0, 10, 5}, {0, 0, 10, 5}}, strips(10, 20, 4));
  EXPECT_EQ(s.chain(0), (std::vector<int>{0, 1}));
  EXPECT_TRUE(s.chain(2).empty());
  EXPECT_EQ(s.describe(3), "region 3: done");
}

TEST(DsrbScheduler, ReadyNeighboursMergeTheSmallerIntoTheLargerOrIntoTheCollector) {
  // Two regions (nobody covers the second); ranks 0, 1, 2 front to back all cover the first,
  // whose chain is longer than r = 2: collectors at positions 0 and 2.
  const std::vector<Rect> regions{{0, 0, 10, 10}, {0, 10, 10, 20}};
  DsrbScheduler s({0, 1, 2}, {{0, 0, 10, 10}, {0, 0, 10, 10}, {0, 0, 10, 10}}, regions);
  ASSERT_EQ(s.collectors(0), (std::vector<int>{0, 2}));  // positions 0 and 0 + r = 2
  s.first_contact(1, {0, 0, 10, 4});
  EXPECT_TRUE(s.decide().empty());  // no neighbour ready
  s.first_contact(2, {0, 0, 10, 10});
  DsrbDecision d = s.decide();
  ASSERT_EQ(d.merges.size(), 2u);
  const DsrbMerge& m = d.merges.at(1).front();
  EXPECT_EQ(m, d.merges.at(2).front());  // both members get the same description
  ASSERT_EQ(m.members.size(), 2u);
  EXPECT_EQ(m.members[0].rank, 1);
  EXPECT_EQ(m.members[1].rank, 2);
  EXPECT_EQ(m.receiver, 1);  // the collector receives
  EXPECT_EQ(m.members[0].rect, (Rect{0, 0, 10, 4}));
  EXPECT_FALSE(m.last);
  EXPECT_EQ(s.chain(0), (std::vector<int>{0, 2}));  // the sender left the chain
  s.ready(2, {0});
  EXPECT_TRUE(s.decide().empty());  // 0 still rendering
  s.first_contact(0, {2, 2, 5, 5});
  d = s.decide();
  const DsrbMerge& last = d.merges.at(0).front();
  EXPECT_TRUE(last.last);
  EXPECT_EQ(last.members[static_cast<std::size_t>(last.receiver)].rank, 2);  // both collectors: the larger image
  EXPECT_TRUE(s.done());
}

TEST(DsrbScheduler, ARankThatRenderedNothingInARegionLeavesItsChain) {
  const std::vector<Rect> regions{{0, 0, 10, 10}, {0, 10, 10, 20}};
  DsrbScheduler s({0, 1, 2}, {{0, 0, 10, 20}, {0, 0, 10, 20}, {0, 0, 10, 20}}, regions);
  s.first_contact(0, {0, 0, 10, 20});
  s.first_contact(2, {0, 0, 10, 20});
  EXPECT_TRUE(s.decide().empty());  // 1 separates them
  // 1 rendered only in region 1: it leaves region 0's chain, where 0 and 2 are now neighbours.
  s.first_contact(1, {0, 12, 10, 18});
  DsrbDecision d = s.decide();
  EXPECT_TRUE(s.chain(0).empty());  // 0 and 2 merged: the region is done
  bool merged_region0 = false;
  for (const DsrbMerge& m : d.merges.at(0))
    if (m.region == 0) {
      merged_region0 = true;
      EXPECT_TRUE(m.last);
      EXPECT_EQ(m.members.size(), 2u);
    }
  EXPECT_TRUE(merged_region0);
  EXPECT_EQ(d.merges.count(1), 1u);  // and in region 1 it merges with a ready neighbour
}

TEST(DsrbScheduler, AChainOfOneReadyRankSendsToTheDisplay) {
  DsrbScheduler s({4}, {{0, 0, 8, 8}}, strips(8, 8, 2));
  s.first_contact(4, {0, 0, 8, 3});  // covers region 0 only
  DsrbDecision d = s.decide();
  ASSERT_EQ(d.merges.at(4).size(), 1u);
  EXPECT_EQ(d.merges.at(4)[0].region, 0);
  EXPECT_TRUE(d.merges.at(4)[0].last);
  EXPECT_EQ(d.merges.at(4)[0].members.size(), 1u);
  EXPECT_EQ(d.empty_regions, (std::vector<int>{1}));  // pruned empty: the display fills it
  EXPECT_TRUE(s.done());
}

TEST(DsrbScheduler, TheHybridMergesRunsOfReadyRanksInOneGroup) {
  std::vector<int> order{0, 1, 2, 3, 4, 5};
  std::vector<Rect> expected(6, Rect{0, 0, 8, 8});
  DsrbScheduler s(order, expected, strips(8, 8, 1), {.group = 4});
  for (int u : order) s.first_contact(u, {0, 0, 8, 8});  // all arrive before one decision
  DsrbDecision d = s.decide();
  ASSERT_EQ(d.merges.at(0).size(), 1u);
  const DsrbMerge& m = d.merges.at(0)[0];
  EXPECT_EQ(m.members.size(), 4u);
  EXPECT_EQ(m.mode, DsrbMerge::kDirectSend);
  EXPECT_EQ(m.members[static_cast<std::size_t>(m.receiver)].rank, 0);  // the collector (r = 1: all are)
  EXPECT_EQ(d.merges.at(4)[0].members.size(), 2u);  // the rest of the run
  EXPECT_EQ(s.chain(0), (std::vector<int>{0, 4}));
}

TEST(DsrbScheduler, RefusesWhatCannotHappen) {
  DsrbScheduler s({0, 1}, {{0, 0, 4, 4}, {0, 0, 4, 4}}, strips(4, 4, 1));
  EXPECT_THROW(s.first_contact(0, {0, 0, 5, 4}), InternalError);  // outside its expected rect
  s.first_contact(0, {0, 0, 4, 4});
  EXPECT_THROW(s.first_contact(0, {0, 0, 4, 4}), InternalError);  // twice
  EXPECT_THROW(s.ready(1, {0}), InternalError);                   // not merging
  EXPECT_THROW(DsrbScheduler({0}, {{0, 0, 1, 1}}, strips(1, 1, 1), {.group = 1}), Error);
}

// A simulation of the compositing ranks: each holds, per region, the run of the region's
// covering ranks (those that rendered something there, in visibility order) its image holds;
// merges must join contiguous runs, every rank must finish each of
// its regions once, and every region must end on the display as the run of every rank that
// rendered something there.
struct Simulation {
  std::map<std::pair<int, int>, std::pair<int, int>> run;  // (rank, region) → positions [a, b]
  std::map<int, int> finished;                             // region → times sent to the display
  std::set<int> empty;
  std::map<int, int> position;
};

void simulate(int P, int r, int group, bool spread, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<int> order(static_cast<std::size_t>(P));
  for (int u = 0; u < P; ++u) order[static_cast<std::size_t>(u)] = u;
  std::shuffle(order.begin(), order.end(), rng);
  const int W = 64, H = 64;
  std::uniform_int_distribution<int> coord(0, 63);
  std::vector<Rect> expected, rendered;
  for (int u = 0; u < P; ++u) {
    int x0 = coord(rng), x1 = coord(rng), y0 = coord(rng), y1 = coord(rng);
    Rect e{std::min(x0, x1), std::min(y0, y1), std::max(x0, x1) + 1, std::max(y0, y1) + 1};
    if (u % 7 == 3) e = Rect{};  // some ranks can cover nothing
    expected.push_back(e);
    // What it rendered: its expected rect, shrunk (sometimes to nothing).
    Rect got = e;
    if (!e.empty() && rng() % 3 == 0) got.y1 = got.y0 + static_cast<int>(rng() % static_cast<unsigned>(e.height() + 1));
    rendered.push_back(got.empty() ? Rect{} : got);
  }
  const std::vector<Rect> regions = strips(W, H, r);
  DsrbScheduler s(order, expected, regions, {.group = group, .spread_collectors = spread});
  Simulation sim;
  for (int u = 0; u < P; ++u) sim.position[order[static_cast<std::size_t>(u)]] = u;
  // Ranks report in a random order; a rank that merged reports ready later, at a random time.
  std::deque<std::pair<int, std::vector<int>>> events;  // (rank, regions) — empty: first contact
  std::vector<int> arrival = order;
  std::shuffle(arrival.begin(), arrival.end(), rng);
  std::vector<std::pair<int, std::vector<int>>> waiting;
  for (int rank : arrival) {
    const Rect& e = expected[static_cast<std::size_t>(sim.position[rank])];
    bool in_some_chain = false;
    for (const Rect& g : regions) in_some_chain |= !intersect(e, g).empty();
    if (in_some_chain) waiting.push_back({rank, {}});  // ranks in no chain never contact it
  }
  std::vector<std::set<int>> remaining(static_cast<std::size_t>(P));  // regions each rank must finish
  std::vector<int> covering_so_far(static_cast<std::size_t>(r), 0);
  for (int u = 0; u < P; ++u) {
    const int rank = order[static_cast<std::size_t>(u)];
    for (int i : dsrb_regions_of(rendered[static_cast<std::size_t>(u)], regions)) {
      remaining[static_cast<std::size_t>(rank)].insert(i);
      const int c = covering_so_far[static_cast<std::size_t>(i)]++;
      sim.run[{rank, i}] = {c, c};
    }
  }
  int steps = 0;
  while (!waiting.empty()) {
    ASSERT_LT(++steps, 100000) << "no progress";
    // Take one or several messages (several: the hybrid's batching), then decide.
    const std::size_t take = group > 2 ? 1 + rng() % std::min<std::size_t>(3, waiting.size()) : 1;
    for (std::size_t t = 0; t < take && !waiting.empty(); ++t) {
      const std::size_t pick = rng() % waiting.size();
      auto [rank, regs] = waiting[pick];
      waiting.erase(waiting.begin() + static_cast<long>(pick));
      if (regs.empty() && !s.contacted(rank))
        s.first_contact(rank, rendered[static_cast<std::size_t>(sim.position[rank])]);
      else
        s.ready(rank, regs);
    }
    DsrbDecision d = s.decide();
    for (int region : d.empty_regions) {
      EXPECT_TRUE(sim.empty.insert(region).second);
    }
    // Carry out every merge once (each member got its description).
    std::set<std::pair<int, int>> seen;
    std::map<int, std::vector<int>> now_ready;
    for (const auto& [rank, merges] : d.merges)
      for (const DsrbMerge& m : merges) {
        const int receiver = m.members[static_cast<std::size_t>(m.receiver)].rank;
        if (!seen.insert({m.region, receiver}).second) continue;
        ASSERT_LE(static_cast<int>(m.members.size()), group);
        int a = sim.run.at({m.members[0].rank, m.region}).first;
        for (std::size_t j = 0; j < m.members.size(); ++j) {
          const auto [lo, hi] = sim.run.at({m.members[j].rank, m.region});
          ASSERT_EQ(lo, a) << "merge of runs that are not contiguous";
          a = hi + 1;
        }
        sim.run[{receiver, m.region}] = {sim.run.at({m.members[0].rank, m.region}).first, a - 1};
        for (const DsrbMerge::Member& mb : m.members)
          if (mb.rank != receiver) {
            ASSERT_EQ(remaining[static_cast<std::size_t>(mb.rank)].erase(m.region), 1u);
          }
        if (m.last) {
          ++sim.finished[m.region];
          ASSERT_EQ(remaining[static_cast<std::size_t>(receiver)].erase(m.region), 1u);
        } else {
          now_ready[receiver].push_back(m.region);
        }
      }
    for (auto& [rank, regs] : now_ready) waiting.push_back({rank, regs});
  }
  EXPECT_TRUE(s.done());
  for (int u = 0; u < P; ++u) EXPECT_TRUE(remaining[static_cast<std::size_t>(u)].empty()) << "rank " << u;
  // Every region that some rank rendered ends once on the display, holding every such rank.
  for (int i = 0; i < r; ++i) {
    std::vector<int> covering;
    for (int u = 0; u < P; ++u)
      if (!intersect(rendered[static_cast<std::size_t>(u)], regions[static_cast<std::size_t>(i)]).empty()) covering.push_back(u);
    if (covering.empty()) {
      EXPECT_EQ(sim.finished.count(i), 0u) << "region " << i;
      bool expected_by_some = false;
      for (int u = 0; u < P; ++u)
        expected_by_some |= !intersect(expected[static_cast<std::size_t>(u)], regions[static_cast<std::size_t>(i)]).empty();
      // Pruned empty at run time: the display is told; empty from the start: it knows.
      EXPECT_EQ(sim.empty.count(i), expected_by_some ? 1u : 0u) << "region " << i;
      continue;
    }
    EXPECT_EQ(sim.finished[i], 1) << "region " << i;
  }
}

TEST(DsrbScheduler, RandomArrivalsFinishEveryRegionOnceFromContiguousMerges) {
  for (int P : {1, 2, 3, 5, 8, 13, 16, 31})
    for (int r : {1, 2, 4, 16, 32})
      for (int group : {2, 4})
        for (unsigned seed = 1; seed <= 6; ++seed) {
          const bool spread = seed % 2 == 0;
          SCOPED_TRACE(::testing::Message() << "P=" << P << " r=" << r << " group=" << group << " spread=" << spread
                                            << " seed=" << seed);
          simulate(P, r, group, spread, seed);
          if (::testing::Test::HasFatalFailure()) return;
        }
}

}  // namespace
}  // namespace scrim::comm
