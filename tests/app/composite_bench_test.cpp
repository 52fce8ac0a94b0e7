// scrim composite-bench times every ordered compositor on the same partial images and reports,
// per compositor, the JSON fields scripts rely on, with the error against the serial reference
// (≤ 1e-5); --dump writes the inputs and results, and --source dump:DIR feeds exactly those
// inputs back; bad input ends with a message on every rank.
#include <algorithm>

#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <nlohmann/json.hpp>

#include "scrim/image/image_io.hpp"
#include "test_support.hpp"

namespace scrim {
namespace {

using ::testing::HasSubstr;
using testing::run_scrim_mpi;

TEST(CompositeBench, ReportsEveryCompositorWithTheFieldsScriptsNeed) {
  testing::TempDir dir;
  for (const char* source : {"dense", "brick"}) {
    auto r = run_scrim_mpi(3, {"composite-bench", "--size", "97x61", "--source", source, "--frames", "2", "--json",
                               (dir / "out.json").string()});
    ASSERT_EQ(r.exit_code, 0) << r.output;
    nlohmann::json results = nlohmann::json::parse(testing::read_file(dir / "out.json"));
    ASSERT_TRUE(results.is_array());
    EXPECT_GE(results.size(), 5u);  // scrim's five, and IceT's when built with it
    for (const auto& row : results) {
      for (const char* key : {"compositor", "ranks", "width", "height", "source", "median_s", "min_s", "max_s",
                              "max_abs_error", "bytes_sent_max", "bytes_sent_total", "messages_sent_max",
                              "messages_sent_total"})
        EXPECT_TRUE(row.contains(key)) << key;
      EXPECT_EQ(row["ranks"], 3);
      EXPECT_EQ(row["width"], 97);
      EXPECT_EQ(row["source"], source);
      EXPECT_LE(row["max_abs_error"].get<double>(), 1e-5) << row["compositor"];
      EXPECT_LE(row["min_s"].get<double>(), row["median_s"].get<double>());
      EXPECT_LE(row["median_s"].get<double>(), row["max_s"].get<double>());
      EXPECT_GT(row["bytes_sent_total"].get<double>(), 0) << row["compositor"];
      if (!row["compositor"].get<std::string>().starts_with("icet:")) {  // IceT counts only its bytes
        EXPECT_GT(row["messages_sent_total"].get<double>(), 0) << row["compositor"];
      }
    }
  }
}

TEST(CompositeBench, TimesTheFramesAfterTheWarmUp) {
  testing::TempDir dir;
  for (int warmup : {0, 2}) {
    auto r = run_scrim_mpi(2, {"composite-bench", "--size", "40x30", "--compositors", "tod-tree", "--frames", "3",
                               "--warmup", std::to_string(warmup), "--json", (dir / "out.json").string()});
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_THAT(r.output, HasSubstr("3 frames (+" + std::to_string(warmup) + " warm-up)"));
    nlohmann::json row = nlohmann::json::parse(testing::read_file(dir / "out.json"))[0];
    EXPECT_EQ(row["frame_times_s"].size(), 3u);
    EXPECT_LE(row["max_abs_error"].get<double>(), 1e-5);
  }
}

// Frames 1–5 of the run (the warm-up's included: what a user waits for first) are reported apart
// from frames 6 on, each as the median of those frames' times.
TEST(CompositeBench, ReportsTheFirstFiveFramesApartFromTheRest) {
  testing::TempDir dir;
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  };
  auto r = run_scrim_mpi(2, {"composite-bench", "--size", "40x30", "--compositors", "auto,radix-k", "--frames", "7",
                             "--warmup", "1", "--json", (dir / "out.json").string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("1-5 ms"));
  for (const nlohmann::json& row : nlohmann::json::parse(testing::read_file(dir / "out.json"))) {
    const std::vector<double> every = row["every_frame_times_s"].get<std::vector<double>>();
    ASSERT_EQ(every.size(), 8u) << row["compositor"];
    EXPECT_DOUBLE_EQ(row["first_frames_median_s"].get<double>(), median({every.begin(), every.begin() + 5}));
    EXPECT_DOUBLE_EQ(row["steady_median_s"].get<double>(), median({every.begin() + 5, every.end()}));
  }
  auto short_run = run_scrim_mpi(2, {"composite-bench", "--size", "40x30", "--compositors", "auto", "--frames", "2",
                                     "--json", (dir / "short.json").string()});
  ASSERT_EQ(short_run.exit_code, 0) << short_run.output;
  EXPECT_TRUE(nlohmann::json::parse(testing::read_file(dir / "short.json"))[0]["steady_median_s"].is_null());
}

// --interleave runs frame i of every compositor and encoding before frame i + 1 of any; without
// it each pair's frames run in a row. The images are the same either way.
TEST(CompositeBench, InterleavedFramesAlternateBetweenThePairs) {
  testing::TempDir dir;
  for (bool interleave : {false, true}) {
    std::vector<std::string> args{"composite-bench", "--size", "64x48", "--source", "brick", "--compositors",
                                  "tod-tree,radix-k", "--encodings", "dense,sparse", "--frames", "3", "--json",
                                  (dir / "out.json").string()};
    if (interleave) args.push_back("--interleave");
    auto r = run_scrim_mpi(2, args);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    nlohmann::json rows = nlohmann::json::parse(testing::read_file(dir / "out.json"));
    ASSERT_EQ(rows.size(), 4u);
    std::vector<std::pair<double, int>> starts;  // (start, pair) of every timed frame
    for (int pair = 0; pair < 4; ++pair) {
      const nlohmann::json& row = rows[static_cast<std::size_t>(pair)];
      EXPECT_LE(row["max_abs_error"].get<double>(), 1e-5) << row["label"];
      ASSERT_EQ(row["frame_starts_s"].size(), 3u);
      for (double t : row["frame_starts_s"]) starts.emplace_back(t, pair);
    }
    std::sort(starts.begin(), starts.end());
    for (std::size_t i = 0; i < starts.size(); ++i) {
      const int expected = interleave ? static_cast<int>(i % 4) : static_cast<int>(i / 3);
      EXPECT_EQ(starts[i].second, expected) << (interleave ? "interleaved" : "sequential") << ", frame " << i;
    }
  }
}

// With a render delay a frame is timed from the slowest render's end, and the render from a
// compositor's start(): what DSRB's start() costs before the render (here a 0.4 s stall on one
// rank) is in its time, not in the render it is timed from.
TEST(CompositeBench, AStartBeforeTheRenderIsInTheCompositorsTime) {
  testing::TempDir dir;
  const std::string json = (dir / "out.json").string();
  auto r = testing::run_mpi_script(2, "SCRIM_INJECT_STALL=start:1:0.4 exec $SCRIM composite-bench --size 64x48 "
                                      "--compositors dsrb --frames 1 --warmup 0 --render-delay uniform:10,10 --json " + json);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json row = nlohmann::json::parse(testing::read_file(dir / "out.json"))[0];
  EXPECT_GT(row["median_s"].get<double>(), 0.35) << r.output;
  EXPECT_LE(row["max_abs_error"].get<double>(), 1e-5);
}

TEST(CompositeBench, RenderedPartialImagesAndDumpsRoundTrip) {
  testing::TempDir dir;
  std::filesystem::create_directories(dir / "d");
  auto r = run_scrim_mpi(4, {"composite-bench", "--size", "64x48", "--source",
                             "render:" + testing::data_path("neghip/neghip.nhdr").string(), "--frames", "1",
                             "--compositors", "radix-k,binary-swap", "--dump", (dir / "d").string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f : {"rank_0.npy", "rank_3.npy", "layout.json", "final_radix-k.npy", "final_binary-swap.npy"})
    EXPECT_TRUE(std::filesystem::exists(dir / "d" / f)) << f;
  // The dumped inputs, fed back, give the same final image to another compositor.
  auto again = run_scrim_mpi(4, {"composite-bench", "--size", "64x48", "--source", "dump:" + (dir / "d").string(),
                                 "--frames", "1", "--compositors", "direct-send", "--json", (dir / "again.json").string()});
  ASSERT_EQ(again.exit_code, 0) << again.output;
  nlohmann::json results = nlohmann::json::parse(testing::read_file(dir / "again.json"));
  EXPECT_LE(results[0]["max_abs_error"].get<double>(), 1e-5);
  std::filesystem::create_directories(dir / "d2");  // not d: scrim never writes into what it reads
  auto redo = run_scrim_mpi(4, {"composite-bench", "--size", "64x48", "--source", "dump:" + (dir / "d").string(),
                                "--frames", "1", "--compositors", "direct-send", "--dump", (dir / "d2").string()});
  ASSERT_EQ(redo.exit_code, 0) << redo.output;
  EXPECT_LE(image::max_abs_difference(image::read_npy(dir / "d2" / "final_direct-send.npy"),
                                      image::read_npy(dir / "d" / "final_radix-k.npy")),
            1e-5f);
}

TEST(CompositeBench, ModelSourcesAreExactAndTheirWorkModelDelaysRanks) {
  // Footprints of the visible part of each brick of a synthetic volume, computed; delays from
  // each brick's visible voxels.
  testing::TempDir dir;
  for (const char* source : {"model:sphere:48", "model:combustion:48", "model:box:32"}) {
    auto r = run_scrim_mpi(4, {"composite-bench", "--size", "128x128", "--source", source, "--compositors",
                               "tod-tree,dsrb,radix-k", "--frames", "2", "--render-delay", "model:20", "--json",
                               (dir / "m.json").string()},
                           120);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    nlohmann::json j = nlohmann::json::parse(testing::read_file(dir / "m.json"));
    ASSERT_EQ(j.size(), 3u);
    for (const auto& row : j) {
      EXPECT_LE(row["max_abs_error"].get<double>(), 1e-5) << source << " " << row["compositor"];
      EXPECT_EQ(row["render_delay"], "model:20");
    }
  }
}

TEST(CompositeBench, BadInputEndsWithAMessage) {
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  std::vector<Case> cases = {
      {{"--compositors", "radix-k,warp-speed"}, "unknown compositor 'warp-speed'"},
      {{"--source", "sparkles"}, "--source 'sparkles' must be dense, brick, model:box|sphere|combustion[:N], render:VOLUME or dump:DIR"},
      {{"--source", "model:teapot"}, "model: takes box, sphere or combustion"},
      {{"--render-delay", "model:10"}, "use it with --source model:box|sphere|combustion"},
      {{"--timing-only"}, "the timing-only mode needs the simulation build"},
      {{"--size", "10"}, "--size '10' must be WxH"},
      {{"--radix", "4"}, "--radix 4 multiplies to 4, not to the 2 ranks"},
      {{"--frames", "0"}, "--frames must be at least 1"},
      {{"--warmup", "-1"}, "--warmup must be 0 or more"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = {"composite-bench"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    if (c.args[0] != "--size") args.insert(args.end(), {"--size", "32x32"});
    auto r = run_scrim_mpi(2, args, 60);
    EXPECT_NE(r.exit_code, 0) << c.message;
    EXPECT_NE(r.exit_code, 124) << c.message << ": timed out";
    EXPECT_THAT(r.output, HasSubstr("scrim: error: ")) << c.message;
    EXPECT_THAT(r.output, HasSubstr(c.message)) << r.output;
  }
}

}  // namespace
}  // namespace scrim
