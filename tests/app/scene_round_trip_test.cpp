// Every setting of `scrim render` goes into --print-scene's JSON and comes back from --scene
// exactly: the scene printed again is the same text and the image the same bytes, with the scene
// file saved in another folder and read from a third; and every option of `scrim render --help`
// is one of the cases' (or one that is not a setting: files written, listings).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace scrim {
namespace {

namespace fs = std::filesystem;
using testing::run_scrim;

struct Case {
  std::string name;
  std::vector<std::string> args;  // relative file names: the scene must make them absolute
  bool renders = true;            // false: compositing options a single process cannot run (--radix 2,2)
};

const std::vector<Case>& cases() {
  static const std::vector<Case> c = {
      {"raw file, orbit camera, file preset, shading",
       {"render", "vol.raw", "--dims", "66,66,66", "--type", "uint8", "--endian", "little", "--spacing", "1,1.5,1",
        "--header-skip", "16", "--nan-value", "2", "--size", "24x20", "--azimuth", "40", "--elevation", "-15", "--zoom",
        "1.3", "--up", "0,0,1", "--fov", "35", "--tf", "tf.json:Second", "--opacity", "0,0,0.5,0.6,1,1", "--range", "0,300",
        "--step", "0.7", "--ert-threshold", "0.95", "--no-skip", "--shade", "--ambient", "0.2", "--diffuse", "0.5",
        "--specular", "0.3", "--specular-power", "20", "--threads", "2", "--simd", "scalar", "--background", "0.1,0.2,0.3",
        "--opacity-unit", "2", "--compositor", "tod-tree", "--r", "1", "--k", "2", "--keep-alpha", "--tod-dense", "--tod-no-window",
        "--params", "params.json", "--device", "cpu", "--device-staging"}},
      {"explicit orthographic camera, slices, preset range",
       {"render", "vol.nrrd", "--width", "20", "--height", "16", "--eye", "80,30,90", "--at", "30,33,32", "--ortho",
        "--ortho-height", "70", "--tf", "tf.json", "--preset-range", "--transparent", "--renderer", "slice", "--skip",
        "--no-shade", "--compositor", "dsrb", "--regions", "8", "--scheduler", "colocated", "--collectors", "published",
        "--group", "3", "--balance", "rects", "--encoding", "sparse", "--pixel-format", "f16", "--compress", "none", "--sparse-below", "0.3"}},
      {"perspective again, exact", {"render", "--scene", "ortho.json", "--perspective", "--exact", "--size", "20x16"}},
      {"slice-based depth of field",
       {"render", "vol.nrrd", "--size", "24x20", "--dof", "--aperture", "1.2", "--focus-depth", "40", "--dof-slab-blur",
        "0.4", "--compositor", "auto", "--explain"}},
      {"thin-lens reference", {"render", "vol.nrrd", "--size", "16x12", "--dof-reference", "3", "--focus-point", "30,30,30"}},
      {"focus on a pixel, flipped", {"render", "vol.nrrd", "--size", "24x20", "--dof", "--focus-pixel", "12,10", "--flip"}},
      {"radix factors", {"render", "vol.nrrd", "--size", "16x16", "--compositor", "radix-k", "--radix", "2,2",
                         "--tod-preset", "edison"}, false},
  };
  return c;
}

// The volume, preset and calibration files the cases name, in `dir`.
void make_files(const fs::path& dir) {
  const std::string neghip = testing::read_file(testing::data_path("neghip/neghip.raw"));
  testing::write_file(dir / "vol.raw", std::string(16, 'h') + neghip);
  testing::write_file(dir / "neghip.raw", neghip);
  testing::write_file(dir / "vol.nrrd", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 66 66 66\nspacings: 1 1 1.2\n"
                                        "encoding: raw\ndata file: neghip.raw\n");
  testing::write_file(dir / "tf.json", R"([{"Name": "First", "RGBPoints": [0, 0, 0, 1, 200, 1, 1, 0]},
      {"Name": "Second", "ColorSpace": "Lab", "RGBPoints": [0, 0.2, 0, 0, 250, 1, 0.8, 0.1], "Points": [0, 0, 0.5, 0, 250, 0.9, 0.5, 0]}])");
  testing::write_file(dir / "params.json", R"({"alpha_s": 1e-6, "beta_s_per_pixel": 2e-9, "gamma_s_per_pixel": 1e-10})");
}

std::vector<std::string> with(std::vector<std::string> args, std::initializer_list<std::string> more) {
  args.insert(args.end(), more);
  return args;
}

class SceneRoundTrip : public ::testing::TestWithParam<int> {};

TEST_P(SceneRoundTrip, PrintedSceneGivesTheSameSceneAndImage) {
  const Case& c = cases()[static_cast<std::size_t>(GetParam())];
  testing::TempDir dir;
  const fs::path work = dir.path(), saved = work / "saved", elsewhere = work / "elsewhere";
  fs::create_directories(saved);
  fs::create_directories(elsewhere);
  make_files(work);
  // A scene of the orthographic case, for the case that reads it and overrides it.
  const auto ortho = run_scrim(with(cases()[1].args, {"--print-scene"}), work);
  ASSERT_EQ(ortho.exit_code, 0) << ortho.output;
  testing::write_file(work / "ortho.json", ortho.output);

  const auto first = run_scrim(with(c.args, {"--print-scene"}), work);
  ASSERT_EQ(first.exit_code, 0) << c.name << "\n" << first.output;
  const fs::path scene = saved / "scene.json";
  testing::write_file(scene, first.output);
  const auto again = run_scrim({"render", "--scene", scene.string(), "--print-scene"}, elsewhere);
  ASSERT_EQ(again.exit_code, 0) << c.name << "\n" << again.output;
  EXPECT_EQ(again.output, first.output) << c.name;
  if (!c.renders) return;
  const auto a = run_scrim(with(c.args, {"-o", (work / "a.npy").string()}), work);
  ASSERT_EQ(a.exit_code, 0) << c.name << "\n" << a.output;
  const auto b = run_scrim({"render", "--scene", scene.string(), "-o", (work / "b.npy").string()}, elsewhere);
  ASSERT_EQ(b.exit_code, 0) << c.name << "\n" << b.output;
  const std::string ia = testing::read_file(work / "a.npy"), ib = testing::read_file(work / "b.npy");
  EXPECT_GT(ia.size(), 16u * 12 * 16);
  EXPECT_TRUE(ia == ib) << c.name << ": the scene's image differs from the command line's";
}

INSTANTIATE_TEST_SUITE_P(Cases, SceneRoundTrip, ::testing::Range(0, static_cast<int>(cases().size())),
                         [](const auto& param_info) {
                           std::string name = cases()[static_cast<std::size_t>(param_info.param)].name;
                           for (char& ch : name)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return name;
                         });

// Every option `scrim render --help` lists is a case's, or is not a setting of the scene.
TEST(SceneRoundTrip, CoversEveryOption) {
  const auto help = run_scrim({"render", "--help"});
  ASSERT_EQ(help.exit_code, 0) << help.output;
  const std::set<std::string> not_settings = {"--help",    "--output",       "--scene",           "--print-scene",
                                              "--timings", "--trace",        "--list-presets",    "--list-compositors",
                                              // a movie's cameras and rate, not the scene's (orbit_movie.hpp)
                                              "--frames", "--orbit", "--camera-path", "--fps"};
  // Time series (issue 36): which steps render, not a scene's settings.
  const std::set<std::string> series_options = {"--time", "--times", "--prefetch"};
  std::set<std::string> covered;
  for (const Case& c : cases())
    for (const std::string& a : c.args)
      if (a.rfind("--", 0) == 0) covered.insert(a);
  // Option lines of CLI11's help: "  --size TEXT ..." or "  -o,--output TEXT ...".
  const std::regex option("\\n\\s+(?:-[a-z],)?(--[a-z][a-z0-9-]*)");
  int listed = 0;
  for (auto it = std::sregex_iterator(help.output.begin(), help.output.end(), option); it != std::sregex_iterator(); ++it) {
    const std::string name = (*it)[1];
    ++listed;
    if (!not_settings.count(name) && !series_options.count(name)) {
      EXPECT_TRUE(covered.count(name)) << name << " is in no round-trip case";
    }
  }
  EXPECT_GT(listed, 60);
}

}  // namespace
}  // namespace scrim
