// Radix-k schedules: every round splits the participants into groups of k that differ in one
// digit, every participant is in exactly one group per round, and after all rounds every
// participant has met all others through the rounds; default factors follow IceT's rule
// (target k = 8) and multiply to P for P up to 4096; bad factor lists are refused.
#include <gtest/gtest.h>

#include <random>
#include <gmock/gmock.h>

#include <numeric>
#include <set>

#include "scrim/base/error.hpp"
#include "scrim/comm/schedule.hpp"

namespace scrim {
namespace {

TEST(RadixSchedule, GroupsPartitionTheParticipantsEveryRound) {
  for (auto [p, factors] : std::vector<std::pair<int, std::vector<int>>>{
           {8, {2, 2, 2}}, {8, {8}}, {12, {3, 4}}, {12, {2, 3, 2}}, {30, {5, 3, 2}}, {4096, {8, 8, 8, 8}}}) {
    comm::RadixSchedule s(p, factors);
    ASSERT_EQ(s.rounds().size(), factors.size());
    for (int j = 0; j < static_cast<int>(factors.size()); ++j) {
      std::vector<int> seen(static_cast<std::size_t>(p), 0);
      for (int v = 0; v < p; ++v) {
        std::vector<int> g = s.group(j, v);
        ASSERT_EQ(static_cast<int>(g.size()), factors[static_cast<std::size_t>(j)]);
        // v is in its own group at its own digit, and the group is in increasing order.
        EXPECT_EQ(g[static_cast<std::size_t>(s.digit(j, v))], v);
        EXPECT_TRUE(std::is_sorted(g.begin(), g.end()));
        if (g.front() == v) for (int m : g) ++seen[static_cast<std::size_t>(m)];
      }
      for (int v = 0; v < p; ++v) EXPECT_EQ(seen[static_cast<std::size_t>(v)], 1) << "round " << j << " v " << v;
    }
  }
}

TEST(RadixSchedule, ParticipantsMeetEveryoneThroughTheRounds) {
  // After round j, participant v's image holds the contributions of a set of participants; at
  // the end that set must be everybody (and, for exactness, a contiguous visibility range at
  // every step).
  comm::RadixSchedule s(24, {2, 3, 4});
  std::vector<std::set<int>> holds(24);
  for (int v = 0; v < 24; ++v) holds[static_cast<std::size_t>(v)] = {v};
  for (int j = 0; j < 3; ++j) {
    std::vector<std::set<int>> next(24);
    for (int v = 0; v < 24; ++v)
      for (int m : s.group(j, v)) next[static_cast<std::size_t>(v)].insert(holds[static_cast<std::size_t>(m)].begin(), holds[static_cast<std::size_t>(m)].end());
    holds = next;
    for (const std::set<int>& h : holds) EXPECT_EQ(*h.rbegin() - *h.begin() + 1, static_cast<int>(h.size())) << "not contiguous";
  }
  for (const std::set<int>& h : holds) EXPECT_EQ(h.size(), 24u);
}

TEST(DefaultRadixFactors, FollowIceTsRule) {
  using V = std::vector<int>;
  EXPECT_EQ(comm::default_radix_factors(1), V{});
  EXPECT_EQ(comm::default_radix_factors(2), V{2});
  EXPECT_EQ(comm::default_radix_factors(8), V{8});
  EXPECT_EQ(comm::default_radix_factors(16), (V{8, 2}));
  EXPECT_EQ(comm::default_radix_factors(12), (V{6, 2}));   // 8, 7, 9 do not divide 12; 6 does
  EXPECT_EQ(comm::default_radix_factors(9), V{9});         // 9 is tried right after 8 and 7
  EXPECT_EQ(comm::default_radix_factors(17), V{17});       // a prime: one round
  EXPECT_EQ(comm::default_radix_factors(34), (V{2, 17}));  // 2 is the only divisor below 16
  EXPECT_EQ(comm::default_radix_factors(4096), (V{8, 8, 8, 8}));
  EXPECT_EQ(comm::default_radix_factors(19 * 23), (V{19, 23}));  // 19: searched from 16 up to √437
  EXPECT_EQ(comm::default_radix_factors(17 * 19), (V{17, 19}));  // 17 ≥ 16 found up to the square root
  for (int p = 1; p <= 4096; ++p) {
    V f = comm::default_radix_factors(p);
    EXPECT_EQ(std::accumulate(f.begin(), f.end(), 1LL, std::multiplies<>()), p);
    for (int k : f) EXPECT_GE(k, 2);
  }
}

TEST(RadixSchedule, RefusesFactorsThatDoNotMultiplyToP) {
  try {
    comm::RadixSchedule s(8, {4, 4});
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("--radix 4,4 multiplies to 16, not to the 8 ranks"));
  }
  EXPECT_THROW(comm::RadixSchedule(8, {8, 1}), Error);
}

// Cut by work, the strips tile the strip, keep a row each where they can, and carry about equal
// work: none more than an even share plus the heaviest row; without work, the cut is by rows.
TEST(SplitRows, CutsByWorkIntoStripsOfAboutEqualWork) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 300; ++trial) {
    const int height = 1 + static_cast<int>(rng() % 200);
    std::vector<int64_t> row(static_cast<std::size_t>(height));
    for (int64_t& w : row) w = trial % 3 == 0 ? static_cast<int64_t>(rng() % 3) : static_cast<int64_t>(rng() % 1000) * (rng() % 4 == 0);
    std::vector<int64_t> prefix(static_cast<std::size_t>(height) + 1, 0);
    for (int y = 0; y < height; ++y) prefix[static_cast<std::size_t>(y) + 1] = prefix[static_cast<std::size_t>(y)] + row[static_cast<std::size_t>(y)];
    const int y0 = static_cast<int>(rng() % height), y1 = y0 + 1 + static_cast<int>(rng() % (height - y0));
    const int k = 1 + static_cast<int>(rng() % 20);
    const Rect strip{3, y0, 40, y1};
    const std::vector<Rect> parts = comm::split_rows(strip, k, prefix);
    ASSERT_EQ(static_cast<int>(parts.size()), k);
    EXPECT_EQ(parts.front().y0, y0);
    EXPECT_EQ(parts.back().y1, y1);
    int64_t heaviest = 0;
    for (int y = y0; y < y1; ++y) heaviest = std::max(heaviest, row[static_cast<std::size_t>(y)]);
    const int64_t total = prefix[static_cast<std::size_t>(y1)] - prefix[static_cast<std::size_t>(y0)];
    for (std::size_t i = 0; i < parts.size(); ++i) {
      if (i > 0) EXPECT_EQ(parts[i].y0, parts[i - 1].y1);
      EXPECT_EQ(parts[i].x0, 3);
      EXPECT_EQ(parts[i].x1, 40);
      if (y1 - y0 >= k) EXPECT_GE(parts[i].height(), 1) << "trial " << trial;
      const int64_t work = prefix[static_cast<std::size_t>(parts[i].y1)] - prefix[static_cast<std::size_t>(parts[i].y0)];
      if (total > 0 && y1 - y0 >= 2 * k) EXPECT_LE(work, total / k + 2 * heaviest + 1) << "trial " << trial << " part " << i;
    }
    if (total == 0) EXPECT_EQ(parts, comm::split_rows(strip, k));
  }
  EXPECT_EQ(comm::split_rows({0, 0, 5, 9}, 3, {}), comm::split_rows({0, 0, 5, 9}, 3));
}

TEST(SplitRows, CutsAStripIntoEvenHorizontalStrips) {
  std::vector<Rect> parts = comm::split_rows({0, 10, 50, 21}, 4);
  ASSERT_EQ(parts.size(), 4u);
  EXPECT_EQ(parts.front().y0, 10);
  EXPECT_EQ(parts.back().y1, 21);
  for (std::size_t i = 1; i < parts.size(); ++i) EXPECT_EQ(parts[i].y0, parts[i - 1].y1);
  for (const Rect& r : parts) {
    EXPECT_GE(r.height(), 2);
    EXPECT_LE(r.height(), 3);
    EXPECT_EQ(r.width(), 50);
  }
}

}  // namespace
}  // namespace scrim
