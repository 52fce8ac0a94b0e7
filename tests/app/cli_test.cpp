// The scrim command line: the default render works with no input files; scenes printed with
// --print-scene render the same image again; bad input ends with "scrim: error: ..." naming the
// problem, a non-zero exit and no output file; inputs are never overwritten.
#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace scrim {
namespace {

using ::testing::HasSubstr;
using testing::run_scrim;

const std::string kNeghip = testing::data_path("neghip/neghip.nhdr").string();

TEST(Cli, PrintsItsVersion) {
  auto r = run_scrim({"--version"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("scrim 0."));
}

TEST(Cli, RendersTheDefaultSceneWithoutInputFiles) {
  testing::TempDir dir;
  auto r = run_scrim({"render", "--size", "96x120"}, dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("wrote scrim.png"));
  EXPECT_THAT(r.output, HasSubstr("rendered in"));
  EXPECT_GT(std::filesystem::file_size(dir / "scrim.png"), 1000u);
}

TEST(Cli, PrintedSceneRendersTheSameImage) {
  testing::TempDir dir;
  std::vector<std::string> flags = {"render", kNeghip, "--size", "64x48", "--azimuth", "70", "--elevation", "-10",
                                    "--tf", "Viridis", "--opacity", "0,0, 0.3,0, 1,0.7", "--shade", "--step", "0.7"};
  auto printed = run_scrim([&] { auto f = flags; f.push_back("--print-scene"); return f; }());
  ASSERT_EQ(printed.exit_code, 0) << printed.output;
  nlohmann::json scene = nlohmann::json::parse(printed.output);  // valid JSON
  EXPECT_EQ(scene["camera"]["azimuth"], 70);
  testing::write_file(dir / "scene.json", printed.output);

  auto a = run_scrim([&] { auto f = flags; f.insert(f.end(), {"-o", (dir / "a.npy").string()}); return f; }());
  auto b = run_scrim({"render", "--scene", (dir / "scene.json").string(), "-o", (dir / "b.npy").string()});
  ASSERT_EQ(a.exit_code, 0) << a.output;
  ASSERT_EQ(b.exit_code, 0) << b.output;
  std::string ia = testing::read_file(dir / "a.npy"), ib = testing::read_file(dir / "b.npy");
  EXPECT_GT(ia.size(), 64u * 48 * 16);
  EXPECT_EQ(ia, ib);

  // Flags given with --scene override it.
  auto c = run_scrim({"render", "--scene", (dir / "scene.json").string(), "--azimuth", "10", "--print-scene"});
  EXPECT_EQ(nlohmann::json::parse(c.output)["camera"]["azimuth"], 10);
}

// An image does not depend on the unit of length: the same volume with every spacing 2^-40 (a
// power of two, so that every world coordinate scales exactly) renders the same bytes. An
// absolute floor of 1e-9 in the camera's framing once pushed the eye far away (a blank image).
TEST(Cli, ATinySpacingRendersTheSameImage) {
  testing::TempDir dir;
  const std::string raw = testing::data_path("neghip/neghip.raw").string();
  std::vector<std::string> args = {"render", raw, "--dims", "66,66,66", "--type", "uint8", "--size", "32x24", "--shade"};
  auto unit = run_scrim([&] { auto a = args; a.insert(a.end(), {"--spacing", "1,1,1", "-o", (dir / "a.npy").string()}); return a; }());
  auto tiny = run_scrim([&] {
    auto a = args;
    a.insert(a.end(), {"--spacing", "0x1p-40,0x1p-40,0x1p-40", "-o", (dir / "b.npy").string()});
    return a;
  }());
  ASSERT_EQ(unit.exit_code, 0) << unit.output;
  ASSERT_EQ(tiny.exit_code, 0) << tiny.output;
  EXPECT_TRUE(testing::read_file(dir / "a.npy") == testing::read_file(dir / "b.npy"));
}

TEST(Cli, WritesTimings) {
  testing::TempDir dir;
  auto r = run_scrim({"render", kNeghip, "--size", "32x32", "-o", (dir / "x.png").string(), "--timings",
                      (dir / "t.json").string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  nlohmann::json t = nlohmann::json::parse(testing::read_file(dir / "t.json"));
  for (const char* key : {"load_s", "render_s", "write_s", "rays", "samples", "samples_skipped"})
    EXPECT_TRUE(t.contains(key)) << key;
  EXPECT_GT(t["samples"].get<int64_t>(), 0);
}

TEST(Cli, InfoDescribesAVolume) {
  auto r = run_scrim({"info", testing::data_path("headsq/quarter.nhdr").string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("64 x 64 x 93"));
  EXPECT_THAT(r.output, HasSubstr("int16"));
  EXPECT_THAT(r.output, HasSubstr("spacing:  3.2 3.2 1.5"));
  EXPECT_THAT(r.output, HasSubstr("histogram"));
}

struct BadCase {
  std::vector<std::string> args;
  std::string message;
};

TEST(Cli, BadInputEndsWithAMessageAndNoOutput) {
  testing::TempDir dir;
  testing::write_file(dir / "small.raw", std::string(1000, '\1'));
  const std::string out = (dir / "out.png").string();
  std::vector<BadCase> cases = {
      {{"render", (dir / "nothere.nrrd").string()}, "does not exist"},
      {{"render", (dir / "small.raw").string(), "--dims", "66,66,66", "--type", "uint8"},
       "holds 1000 bytes of voxel data, 66×66×66 uint8 needs 287496"},
      {{"render", (dir / "small.raw").string()}, "--dims"},
      {{"render", (dir / "small.raw").string(), "--dims", "10,10,10", "--type", "uint7"}, "unknown voxel type"},
      {{"render", (dir / "small.raw").string(), "--dims", "0,10,100", "--type", "uint8"}, "zero or negative"},
      {{"render", kNeghip, "--tf", "NoSuchMap"}, "unknown transfer function"},
      {{"render", kNeghip, "--eye", "1,2,3", "--at", "1,2,3"}, "equals the look-at point"},
      {{"render", kNeghip, "--eye", "32,100,32", "--at", "32,32,32", "--up", "0,1,0"}, "parallel to the view"},
      {{"render", kNeghip, "--size", "0x10"}, "--size"},
      {{"render", kNeghip, "--step", "0"}, "--step"},
      {{"render", kNeghip, "--opacity", "1,2,3"}, "--opacity"},
      {{"render", kNeghip, "--range", "5,1"}, "--range"},
      {{"render", "synthetic:teapot"}, "unknown synthetic volume"},
      {{"render", "synthetic:box:100000"}, "memory"},
  };
  for (const BadCase& c : cases) {
    std::vector<std::string> args = c.args;
    args.insert(args.end(), {"-o", out});
    auto r = run_scrim(args);
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_THAT(r.output, HasSubstr("scrim: error: "));
    EXPECT_THAT(r.output, HasSubstr(c.message));
    EXPECT_FALSE(std::filesystem::exists(out)) << "partial output for " << c.message;
  }
  auto bad_ext = run_scrim({"render", kNeghip, "-o", (dir / "x.tiff").string()});
  EXPECT_EQ(bad_ext.exit_code, 1);
  EXPECT_THAT(bad_ext.output, HasSubstr("unknown image extension"));
  auto unknown_flag = run_scrim({"render", kNeghip, "--colour", "red"});
  EXPECT_EQ(unknown_flag.exit_code, 2);
  EXPECT_THAT(unknown_flag.output, HasSubstr("scrim: error: "));
}

TEST(Cli, NeverOverwritesAnInput) {
  testing::TempDir dir;
  std::filesystem::copy_file(testing::data_path("neghip/neghip.raw"), dir / "n.raw");
  std::string before = testing::read_file(dir / "n.raw");
  std::filesystem::copy_file(testing::data_path("neghip/neghip.nhdr"), dir / "n.nhdr");
  std::string header = testing::read_file(dir / "n.nhdr");
  header.replace(header.find("neghip.raw"), 10, "n.raw");
  testing::write_file(dir / "n.nhdr", header);
  for (const char* target : {"n.raw", "n.nhdr"}) {
    // Give the target a .npy name through a symlink so that only the path check can stop it.
    std::filesystem::create_symlink(dir / target, dir / (std::string(target) + ".npy"));
    auto r = run_scrim({"render", (dir / "n.nhdr").string(), "-o", (dir / (std::string(target) + ".npy")).string()});
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_THAT(r.output, HasSubstr("never overwrites its inputs"));
  }
  EXPECT_EQ(testing::read_file(dir / "n.raw"), before);
}

TEST(Cli, WarnsAboutNonFiniteVoxels) {
  testing::TempDir dir;
  std::vector<float> v(4 * 4 * 4, 0.5f);
  v[5] = NAN;
  v[9] = INFINITY;
  v[30] = NAN;
  testing::write_file(dir / "f.raw", std::string(reinterpret_cast<const char*>(v.data()), v.size() * 4));
  auto r = run_scrim({"render", (dir / "f.raw").string(), "--dims", "4,4,4", "--type", "float32", "--size", "16x16",
                      "-o", (dir / "f.png").string()});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("holds 3 NaN/Inf voxels"));
  EXPECT_THAT(r.output, HasSubstr("--nan-value"));
}

}  // namespace
}  // namespace scrim
