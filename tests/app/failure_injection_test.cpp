// Failure injection across ranks (SCRIM_INJECT_FAULT, SCRIM_INJECT_STALL; base/fault.hpp): a rank
// that fails at any stage — load, render, before compositing, each compositing round, a DSRB
// merge, DSRB's scheduler, the final gather — ends every rank of every compositor with a
// non-zero exit and the failing rank's message, within the timeout, and leaves no output file;
// a rank that stalls at those points only delays the image, which equals the one without a stall
// (to float rounding: arrival order may change the blending order).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "scrim/composite/compositor.hpp"
#include "scrim/image/image_io.hpp"
#include "test_support.hpp"

namespace scrim {
namespace {

using ::testing::HasSubstr;

constexpr int kRanks = 4;

struct Case {
  std::string compositor;           // --compositor and its options
  std::vector<std::string> points;  // the compositing points it passes on 4 ranks
};

// Every registered compositor with the points it passes (the registry's), run with options that
// give each more than one round on 4 ranks; one that overlaps rendering (DSRB) also with its
// scheduler on a compositing rank.
const std::vector<Case>& cases() {
  static const std::vector<Case> c = [] {
    std::vector<Case> all;
    for (const composite::CompositorInfo& info : composite::registry()) {
      if (!info.ordered) continue;
      all.push_back({info.name + " --radix 2,2 --r 2 --k 2", info.fault_points});
      if (info.make()->overlaps_rendering()) all.push_back({info.name + " --scheduler colocated", info.fault_points});
    }
    return all;
  }();
  return c;
}

const char* kScene = "exec $SCRIM render synthetic:combustion:32 --size 64x48 --ert-threshold 1 ";

// The rank that fails at `point`: the scheduler runs on the last rank (dedicated) or on rank 0
// (colocated); everything else fails on rank 1, not the display rank.
int failing_rank(const Case& c, const std::string& point) {
  if (point != "scheduler") return 1;
  return c.compositor.find("colocated") != std::string::npos ? 0 : kRanks - 1;
}

void expect_every_rank_stops(const Case& c, const std::string& point) {
  testing::TempDir dir;
  const std::string out = (dir / "out.npy").string();
  const int rank = failing_rank(c, point);
  const std::string script = "SCRIM_INJECT_FAULT=" + point + ":" + std::to_string(rank) + " " + kScene +
                             "--compositor " + c.compositor + " -o " + out;
  testing::CommandResult r = testing::run_mpi_script(kRanks, script, 60);
  const std::string what = c.compositor + ", a fault in " + point + " on rank " + std::to_string(rank);
  EXPECT_NE(r.exit_code, 0) << what << "\n" << r.output;
  EXPECT_NE(r.exit_code, 124) << what << ": timed out (a rank hung)";
  EXPECT_THAT(r.output, HasSubstr("scrim: error: ")) << what;
  EXPECT_THAT(r.output, HasSubstr("injected fault in " + point + " on rank " + std::to_string(rank))) << what << "\n"
                                                                                                     << r.output;
  EXPECT_FALSE(std::filesystem::exists(out)) << what << ": partial output";
}

class EveryCompositor : public ::testing::TestWithParam<int> {};

TEST_P(EveryCompositor, AFaultAtAnyStageStopsEveryRankWithItsMessage) {
  const Case& c = cases()[static_cast<std::size_t>(GetParam())];
  std::vector<std::string> points = {"load", "render", "composite"};
  points.insert(points.end(), c.points.begin(), c.points.end());
  for (const std::string& point : points) expect_every_rank_stops(c, point);
}

TEST_P(EveryCompositor, AStallAtAnyStageOnlyDelaysTheSameImage) {
  const Case& c = cases()[static_cast<std::size_t>(GetParam())];
  testing::TempDir dir;
  const std::string reference = (dir / "reference.npy").string();
  testing::CommandResult ok =
      testing::run_mpi_script(kRanks, std::string(kScene) + "--compositor " + c.compositor + " -o " + reference, 60);
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  const image::Image expected = image::read_npy(reference);
  std::vector<std::string> points = {"render"};
  points.insert(points.end(), c.points.begin(), c.points.end());
  for (const std::string& point : points) {
    const std::string out = (dir / ("stalled-" + point + ".npy")).string();
    const int rank = failing_rank(c, point);
    const std::string script = "SCRIM_INJECT_STALL=" + point + ":" + std::to_string(rank) + ":0.5 " + kScene +
                               "--compositor " + c.compositor + " -o " + out;
    testing::CommandResult r = testing::run_mpi_script(kRanks, script, 60);
    ASSERT_EQ(r.exit_code, 0) << c.compositor << ", a stall in " << point << "\n" << r.output;
    // Pieces that arrive in another order are blended in another order: the same image to float
    // rounding (over is associative), not necessarily bit for bit.
    EXPECT_LE(image::max_abs_difference(image::read_npy(out), expected), 1e-6f) << c.compositor << ", " << point;
  }
}

INSTANTIATE_TEST_SUITE_P(Compositors, EveryCompositor, ::testing::Range(0, static_cast<int>(cases().size())), [](const auto& param_info) {
  std::string name = cases()[static_cast<std::size_t>(param_info.param)].compositor;
  for (char& ch : name)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return name;
});

// A node that cannot hold TOD-Tree's window (MPI_Win_allocate_shared failing on one rank, as with
// a small /dev/shm) is no error: every rank agrees, says so once, and sends its pieces through MPI,
// for the same image.
TEST(FaultInjection, ANodeWindowThatCannotBeMadeFallsBackToMpi) {
  const std::string bench = "exec $SCRIM composite-bench --size 96x64 --source dense --frames 3 --compositors tod-tree";
  testing::CommandResult in_place = testing::run_mpi_script(kRanks, bench, 60);
  ASSERT_EQ(in_place.exit_code, 0) << in_place.output;
  EXPECT_THAT(in_place.output, HasSubstr("MB read in place"));
  testing::CommandResult failed = testing::run_mpi_script(kRanks, "SCRIM_INJECT_FAULT=node-window:1 " + bench, 60);
  ASSERT_EQ(failed.exit_code, 0) << failed.output;
  EXPECT_THAT(failed.output, HasSubstr("scrim: warning: TOD-Tree's node window: MPI_Win_allocate_shared"));
  EXPECT_THAT(failed.output, HasSubstr("injected fault in node-window on rank 1"));
  EXPECT_THAT(failed.output, ::testing::Not(HasSubstr("read in place")));
  // Two frames of a movie: the second is composited in place, or through MPI after the failure.
  testing::TempDir dir;
  const std::string movie = std::string(kScene) + "--compositor tod-tree --frames 2 --orbit 20 -o ";
  testing::CommandResult a = testing::run_mpi_script(kRanks, movie + (dir / "a").string(), 60);
  ASSERT_EQ(a.exit_code, 0) << a.output;
  testing::CommandResult b = testing::run_mpi_script(kRanks, "SCRIM_INJECT_FAULT=node-window:1 " + movie + (dir / "b").string(), 60);
  ASSERT_EQ(b.exit_code, 0) << b.output;
  EXPECT_THAT(b.output, HasSubstr("scrim: warning: TOD-Tree's node window"));
  const std::string frame_a = testing::read_file(dir / "a" / "frame_0001.png"), frame_b = testing::read_file(dir / "b" / "frame_0001.png");
  EXPECT_FALSE(frame_a.empty());
  EXPECT_TRUE(frame_a == frame_b) << "the second frame differs with its pieces through MPI";
}

TEST(FaultInjection, AMalformedStallSpecIsAnError) {
  testing::TempDir dir;
  testing::CommandResult r =
      testing::run_mpi_script(2, "SCRIM_INJECT_STALL=round1 " + std::string(kScene) + "-o " + (dir / "x.npy").string(), 60);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("SCRIM_INJECT_STALL='round1' must be POINT:RANK:SECONDS"));
}

}  // namespace
}  // namespace scrim
