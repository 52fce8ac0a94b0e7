// TOD-Tree's layout: localities of r consecutive ranks in visibility order, every region of every
// locality owned by exactly one member; a small remainder of ranks joins the last locality as
// extraneous senders (Fig. 4.1: 25 ranks, r = 4), a larger one forms a smaller locality whose
// members own several regions (as when p < r); the tree has ⌈log_k(localities)⌉ rounds.
#include <gtest/gtest.h>

#include <algorithm>

#include "scrim/base/error.hpp"
#include "scrim/comm/tod_tree_layout.hpp"

namespace scrim {
namespace {

void expect_every_region_owned_once(const comm::TodTreeLayout& t) {
  for (int l = 0; l < static_cast<int>(t.localities().size()); ++l) {
    const comm::Locality& L = t.localities()[static_cast<std::size_t>(l)];
    std::vector<int> owners(static_cast<std::size_t>(t.regions()), 0);
    for (int v = L.first; v < L.first + L.size; ++v)
      for (int region : t.regions_of(v)) {
        ++owners[static_cast<std::size_t>(region)];
        EXPECT_EQ(t.owner(l, region), v);
      }
    for (int n : owners) EXPECT_EQ(n, 1) << t.describe();
  }
}

TEST(TodTreeLayout, Figure41TwentyFiveRanksWithFourRegions) {
  comm::TodTreeLayout t(25, 4, 4);
  ASSERT_EQ(t.localities().size(), 6u);
  EXPECT_EQ(t.localities().back().size, 5);    // the 25th rank joins the last locality ...
  EXPECT_EQ(t.localities().back().owners, 4);  // ... and owns nothing: it only sends
  EXPECT_TRUE(t.regions_of(24).empty());
  EXPECT_EQ(t.regions_of(21), (std::vector<int>{1}));
  EXPECT_EQ(t.tree_rounds(), 2);  // six owners of each quarter: two rounds of k = 4
  expect_every_region_owned_once(t);
}

TEST(TodTreeLayout, LargerRemaindersFormASmallerLocality) {
  comm::TodTreeLayout t(27, 4, 2);  // 6 full localities and 3 left over (more than r/2)
  ASSERT_EQ(t.localities().size(), 7u);
  EXPECT_EQ(t.localities().back().size, 3);
  EXPECT_EQ(t.regions_of(24), (std::vector<int>{0, 3}));
  EXPECT_EQ(t.regions_of(26), (std::vector<int>{2}));
  EXPECT_EQ(t.tree_rounds(), 3);  // 7 localities, k = 2
  expect_every_region_owned_once(t);
  comm::TodTreeLayout u(26, 4, 2);  // 2 left over (at most r/2): extraneous
  EXPECT_EQ(u.localities().size(), 6u);
  EXPECT_EQ(u.largest_locality(), 6);
  expect_every_region_owned_once(u);
}

TEST(TodTreeLayout, FewerRanksThanRegions) {
  comm::TodTreeLayout t(3, 8, 4);
  ASSERT_EQ(t.localities().size(), 1u);
  EXPECT_EQ(t.regions_of(0), (std::vector<int>{0, 3, 6}));
  EXPECT_EQ(t.tree_rounds(), 0);
  expect_every_region_owned_once(t);
}

TEST(TodTreeLayout, EveryShapeUpTo40Ranks) {
  for (int p = 1; p <= 40; ++p)
    for (int r : {1, 2, 3, 4, 8, 16})
      for (int k : {2, 3, 4, 8}) {
        comm::TodTreeLayout t(p, r, k);
        int covered = 0;
        for (const comm::Locality& L : t.localities()) {
          EXPECT_EQ(L.first, covered);
          covered += L.size;
          EXPECT_GE(L.owners, 1);
          EXPECT_LE(L.owners, std::min(L.size, r));
        }
        EXPECT_EQ(covered, p);
        long long reach = 1;
        for (int i = 0; i < t.tree_rounds(); ++i) reach *= k;
        EXPECT_GE(reach, static_cast<long long>(t.localities().size()));
        EXPECT_LT(reach / k, static_cast<long long>(t.localities().size()) + (t.tree_rounds() == 0 ? 1 : 0));
        expect_every_region_owned_once(t);
      }
}

TEST(TodTreeLayout, RefusesBadParameters) {
  EXPECT_THROW(comm::TodTreeLayout(8, 0, 2), Error);
  EXPECT_THROW(comm::TodTreeLayout(8, 4, 1), Error);
  EXPECT_THROW(comm::TodTreeLayout(0, 4, 2), Error);
}

// The cost model's shortcut: the same counts as the layout it does not build.
TEST(TodTreeLayout, ShapeMatchesTheLayout) {
  for (int p = 1; p <= 70; ++p)
    for (int r = 1; r <= p + 2; ++r)
      for (int k = 2; k <= 5; ++k) {
        const comm::TodTreeLayout t(p, r, k);
        const comm::TodTreeShape s = comm::tod_tree_shape(p, r, k);
        EXPECT_EQ(s.localities, static_cast<int>(t.localities().size())) << t.describe();
        EXPECT_EQ(s.largest_locality, t.largest_locality()) << t.describe();
        EXPECT_EQ(s.rounds, t.tree_rounds()) << t.describe();
        // The busiest owner's load, counted rank by rank from the regions the layout gives out.
        int most_traffic = 0, most_regions = 0, most_first = 0;
        for (int q = 0; q < p; ++q) {
          const comm::Locality& L = t.localities()[static_cast<std::size_t>(t.locality_of(q))];
          const int mine = static_cast<int>(t.regions_of(q).size());
          const int received = mine * (L.size - 1), sent = r - mine;
          most_traffic = std::max({most_traffic, received, sent});
          most_regions = std::max(most_regions, mine);
          if (L.first == 0) most_first = std::max(most_first, mine);
        }
        EXPECT_EQ(s.stage1_pieces, most_traffic) << t.describe();
        EXPECT_EQ(s.tree_regions, most_regions) << t.describe();
        EXPECT_EQ(s.gather_regions, most_first) << t.describe();
      }
  EXPECT_THROW(comm::tod_tree_shape(8, 0, 2), Error);
  EXPECT_THROW(comm::tod_tree_shape(8, 2, 1), Error);
  EXPECT_THROW(comm::tod_tree_shape(0, 2, 2), Error);
}

}  // namespace
}  // namespace scrim
