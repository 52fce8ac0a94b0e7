// Where scrim serve's HTTP workers and render loop meet (src/app/frame_exchange.cpp): the newest
// view wins, also when a client's numbered views arrive out of order (issue 35).
#include <gtest/gtest.h>

#include "frame_exchange.hpp"
#include "scrim/base/error.hpp"

namespace scrim::app {
namespace {

std::string newest(FrameExchange& x) { return x.newest_after(0, std::chrono::milliseconds(0))->second; }

TEST(FrameExchange, TheNewestViewWins) {
  FrameExchange x;
  EXPECT_EQ(x.submit("a").request, 1u);
  EXPECT_EQ(x.submit("b").request, 2u);
  EXPECT_EQ(newest(x), "b");
  EXPECT_FALSE(x.newest_after(2, std::chrono::milliseconds(0)));
}

TEST(FrameExchange, AViewOvertakenByALaterOneOfItsClientIsDropped) {
  FrameExchange x;
  EXPECT_EQ(x.submit("seq 5", "page", 5).request, 1u);
  const Submitted late = x.submit("seq 4", "page", 4);
  EXPECT_TRUE(late.superseded);
  EXPECT_EQ(late.request, 0u);
  EXPECT_TRUE(x.submit("seq 5 again", "page", 5).superseded);
  EXPECT_EQ(newest(x), "seq 5");
  // Another client's numbers are its own; an unnumbered view always counts.
  EXPECT_EQ(x.submit("other 1", "other", 1).request, 2u);
  EXPECT_EQ(x.submit("unnumbered").request, 3u);
  EXPECT_EQ(x.submit("seq 6", "page", 6).request, 4u);
  EXPECT_EQ(newest(x), "seq 6");
}

TEST(FrameExchange, RemembersABoundedNumberOfClients) {
  FrameExchange x;
  x.submit("first", "c0", 10);
  for (std::size_t i = 1; i <= FrameExchange::kMaxClients; ++i) x.submit("v", cat("c", i), 10);
  // c0, the least recent, was forgotten: its old number counts again.
  EXPECT_FALSE(x.submit("c0 again", "c0", 3).superseded);
  EXPECT_TRUE(x.submit("still remembered", cat("c", FrameExchange::kMaxClients), 3).superseded);
}

TEST(FrameExchange, RefusesViewsBeyondTheRate) {
  FrameExchange x;
  for (int i = 0; i < 5; ++i) EXPECT_FALSE(x.submit("v", {}, 0, 5).refused);
  EXPECT_TRUE(x.submit("v", {}, 0, 5).refused);
}

}  // namespace
}  // namespace scrim::app
