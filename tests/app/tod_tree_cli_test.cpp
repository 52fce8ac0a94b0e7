// The TOD-Tree tools on the command line: `scrim model` prints every equation's terms (the
// dissertation's case: eq. 4.4 = 0.0166 s), JSON, and a CSV sweep over rank counts; `scrim
// calibrate` under mpirun writes α, β, γ that `--params` reads back; `--trace` writes a valid
// Chrome trace with every rank's phases; bad values end with a message.
#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <nlohmann/json.hpp>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "scrim/image/image_io.hpp"
#include "test_support.hpp"

namespace scrim {
namespace {

using ::testing::HasSubstr;
using testing::run_scrim;
using testing::run_scrim_mpi;

TEST(ModelCommand, PrintsTheDissertationsCase) {
  auto r = run_scrim({"model", "--algorithm", "tod-tree", "--ranks", "64", "--size", "2048x2048", "--alpha", "0.25e-6",
                      "--beta", "1.86e-9", "--gamma", "8.1e-12", "--r", "16", "--k", "4"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("stage 1: grouped direct send (eq. 4.1)"));
  EXPECT_THAT(r.output, HasSubstr("stage 2: k-ary tree (eq. 4.2)"));
  EXPECT_THAT(r.output, HasSubstr("stage 3: gather (eq. 4.3)"));
  EXPECT_THAT(r.output, HasSubstr("eq. 4.4 as printed                           0.0166"));
  EXPECT_THAT(r.output, HasSubstr("integer rounds"));
  auto j = run_scrim({"model", "--edison", "--ranks", "64", "--size", "2048x2048", "--r", "16", "--k", "4", "--json"});
  ASSERT_EQ(j.exit_code, 0) << j.output;
  nlohmann::json m = nlohmann::json::parse(j.output);
  EXPECT_NEAR(m["total_s"].get<double>(), 0.0166, 0.00005);
  EXPECT_EQ(m["terms"].size(), 3u);
  EXPECT_EQ(m["integer_rounds"]["rounds"], 1);
}

TEST(ModelCommand, OtherAlgorithmsAndTheSweep) {
  for (const char* a : {"direct-send", "binary-swap", "radix-k"}) {
    auto r = run_scrim({"model", "--algorithm", a, "--ranks", "8", "--size", "100x10", "--alpha", "1e-6", "--beta", "1e-8",
                        "--gamma", "1e-9", "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.output;
    double expected = std::string(a) == "direct-send" ? 7e-6 + 9.625e-6 : std::string(a) == "binary-swap" ? 3e-6 + 9.625e-6 : 7e-6 + 9.625e-6;
    EXPECT_NEAR(nlohmann::json::parse(r.output)["total_s"].get<double>(), expected, 1e-12) << a;  // radix-k: IceT's k = 8
  }
  auto s = run_scrim({"model", "--edison", "--tod-preset", "edison", "--size", "4096x4096", "--sweep-ranks", "32:4096"});
  ASSERT_EQ(s.exit_code, 0) << s.output;
  std::istringstream lines(s.output);
  std::string line;
  std::getline(lines, line);
  EXPECT_THAT(line, HasSubstr("ranks,width,height,r,k,rounds"));
  int rows = 0;
  while (std::getline(lines, line)) ++rows;
  EXPECT_EQ(rows, 8);  // 32, 64, …, 4096
  EXPECT_THAT(s.output, HasSubstr("tod-tree,4096,4096,4096,128,32,1,"));
}

TEST(ModelCommand, RefusesBadValues) {
  const std::string unknown = run_scrim({"model", "--algorithm", "quicksort"}).output;
  for (const char* modelled : {"tod-tree", "direct-send", "binary-swap", "radix-k"})  // the registry's with a cost model
    EXPECT_THAT(unknown, HasSubstr(modelled));
  EXPECT_THAT(unknown, ::testing::Not(HasSubstr("dsrb")));
  EXPECT_THAT(run_scrim({"model", "--alpha", "-1"}).output, HasSubstr("non-negative"));
  EXPECT_THAT(run_scrim({"model", "--k", "1"}).output, HasSubstr("--k at least 2"));
  EXPECT_THAT(run_scrim({"model", "--sweep-ranks", "64"}).output, HasSubstr("FIRST:LAST"));
  EXPECT_THAT(run_scrim({"model", "--algorithm", "radix-k", "--ranks", "8", "--radix", "3,3"}).output,
              HasSubstr("multiply to 9"));
  EXPECT_THAT(run_scrim({"model", "--algorithm", "radix-k", "--ranks", "8", "--radix", "4,a"}).output, HasSubstr("--radix"));
  for (const char* factors : {"4x2", "4,2"}) {
    auto r = run_scrim({"model", "--algorithm", "radix-k", "--ranks", "8", "--radix", factors, "--json"});
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(nlohmann::json::parse(r.output)["radix"], nlohmann::json::parse("[4, 2]")) << factors;
  }
}

TEST(Calibrate, WritesParametersThatModelReads) {
  testing::TempDir dir;
  auto r = run_scrim_mpi(2, {"calibrate", "-o", (dir / "cal.json").string(), "--repeats", "20"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  nlohmann::json c = nlohmann::json::parse(testing::read_file(dir / "cal.json"));
  for (const char* key : {"alpha_s", "beta_s_per_pixel", "gamma_s_per_pixel"}) {
    ASSERT_TRUE(c.contains(key)) << key;
    EXPECT_GT(c[key].get<double>(), 0) << key;
    EXPECT_LT(c[key].get<double>(), 1e-2) << key;  // plausible: well under 10 ms
  }
  auto m = run_scrim({"model", "--params", (dir / "cal.json").string(), "--ranks", "8", "--json"});
  ASSERT_EQ(m.exit_code, 0) << m.output;
  EXPECT_EQ(nlohmann::json::parse(m.output)["alpha_s"].get<double>(), c["alpha_s"].get<double>());
  auto alone = run_scrim({"calibrate", "-o", (dir / "x.json").string()});
  EXPECT_EQ(alone.exit_code, 1);
  EXPECT_THAT(alone.output, HasSubstr("at least 2 ranks"));
  testing::write_file(dir / "bad.json", "{\"alpha_s\": 1}");
  EXPECT_THAT(run_scrim({"model", "--params", (dir / "bad.json").string()}).output, HasSubstr("\"beta_s_per_pixel\""));
}

TEST(Trace, RenderWritesEveryRanksPhases) {
  testing::TempDir dir;
  auto r = run_scrim_mpi(3, {"render", "synthetic:sphere:32", "--size", "64x64", "--compositor", "tod-tree", "-o",
                             (dir / "s.png").string(), "--trace", (dir / "t.json").string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  nlohmann::json t = nlohmann::json::parse(testing::read_file(dir / "t.json"));
  std::set<int> ranks;
  std::set<std::string> names;
  for (const auto& e : t["traceEvents"]) {
    if (e["ph"] != "X") continue;
    ranks.insert(e["pid"].get<int>());
    names.insert(e["name"].get<std::string>());
    EXPECT_GE(e["dur"].get<double>(), 0);
  }
  EXPECT_EQ(ranks, (std::set<int>{0, 1, 2}));
  for (const char* n : {"load brick", "render brick", "stage 1: send", "stage 1: blend", "stage 3: final gather", "write image"})
    EXPECT_TRUE(names.count(n)) << n;
}

TEST(Trace, CompositeBenchTracesEachCompositorsLastFrame) {
  testing::TempDir dir;
  auto r = run_scrim_mpi(4, {"composite-bench", "--size", "64x64", "--source", "brick", "--frames", "2", "--compositors",
                             "tod-tree,radix-k", "--trace", (dir / "t.json").string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  nlohmann::json t = nlohmann::json::parse(testing::read_file(dir / "t.json"));
  std::set<std::string> categories;
  for (const auto& e : t["traceEvents"])
    if (e["ph"] == "X") categories.insert(e["cat"].get<std::string>());
  EXPECT_EQ(categories, (std::set<std::string>{"tod-tree", "radix-k"}));
  EXPECT_THAT(r.output, HasSubstr("r=4 k=2 (cost model; 0 tree rounds)"));  // 4 ranks: one locality of 4
  EXPECT_THAT(r.output, HasSubstr("k=4"));                                   // IceT's rule for 4 ranks
}

// TOD-Tree's display posts the gather's receives before stage 1, so that regions finished early
// land while it still composites its own (in a tree it waits for its slowest partner): on the
// display's timeline the posting comes first, the gather's wait last; other ranks post nothing.
TEST(Trace, TodTreesDisplayPostsTheGatherBeforeStageOne) {
  testing::TempDir dir;
  auto r = run_scrim_mpi(4, {"composite-bench", "--size", "64x64", "--source", "brick", "--frames", "1", "--compositors",
                             "tod-tree", "--r", "2", "--k", "2", "--trace", (dir / "t.json").string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("1 tree round"));
  nlohmann::json t = nlohmann::json::parse(testing::read_file(dir / "t.json"));
  std::map<int, std::map<std::string, double>> first;  // rank → phase → its first start
  for (const auto& e : t["traceEvents"]) {
    if (e["ph"] != "X") continue;
    auto& at = first[e["pid"].get<int>()];
    const std::string name = e["name"].get<std::string>();
    const double ts = e["ts"].get<double>();
    if (!at.count(name) || ts < at[name]) at[name] = ts;
  }
  ASSERT_TRUE(first[0].count("stage 3: post the gather")) << "the display (rank 0) posts the gather";
  EXPECT_LE(first[0]["stage 3: post the gather"], first[0]["stage 1: send"]);
  EXPECT_LT(first[0]["stage 1: send"], first[0]["stage 3: final gather"]);
  for (int rank = 1; rank < 4; ++rank) EXPECT_FALSE(first[rank].count("stage 3: post the gather")) << rank;
}

// --device host runs the GPU pipeline's TOD-Tree (device buffers, gpu/device_tod_tree.hpp) on
// host memory: the same image as the CPU tod-tree, bit for bit, on both transports, and --timings
// says which ran; --device with another compositor, or gpu in a build without CUDA, is refused.
TEST(TodTreeDevice, TheDevicePathOnTheHostGivesTheCpuImage) {
  testing::TempDir dir;
  const std::string cpu = (dir / "cpu.npy").string(), dev = (dir / "dev.npy").string(), t = (dir / "t.json").string();
  const std::vector<std::string> common = {"render", testing::data_path("neghip/neghip.nhdr").string(), "--size", "96x80",
                                           "--compositor", "tod-tree", "--r", "2", "--k", "2"};
  auto with = [&](std::vector<std::string> more) {
    std::vector<std::string> all = common;
    all.insert(all.end(), more.begin(), more.end());
    return all;
  };
  auto r = run_scrim_mpi(5, with({"-o", cpu}));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const std::vector<std::string>& device : {std::vector<std::string>{"--device", "host"},
                                                 std::vector<std::string>{"--device", "host", "--device-staging"}}) {
    std::vector<std::string> args = with({"-o", dev, "--timings", t});
    args.insert(args.end(), device.begin(), device.end());
    r = run_scrim_mpi(5, args);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_THAT(r.output, HasSubstr("tod-tree-device"));
    EXPECT_EQ(image::max_abs_difference(image::read_npy(dev), image::read_npy(cpu)), 0.0f);
    std::ifstream in(t);
    const nlohmann::json j = nlohmann::json::parse(in);
    EXPECT_EQ(j["device"], "host");
    EXPECT_EQ(j["transport"], device.size() == 3 ? "host-staged" : "host");
  }
  r = run_scrim({"render", "synthetic:box:16", "--compositor", "radix-k", "--device", "host", "-o", dev});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("--device host composites with tod-tree only"));
#ifndef SCRIM_HAVE_CUDA
  r = run_scrim({"render", "synthetic:box:16", "--compositor", "tod-tree", "--device", "gpu", "-o", dev});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("built without CUDA; configure with -DSCRIM_WITH_CUDA=ON"));
#endif
}

}  // namespace
}  // namespace scrim
