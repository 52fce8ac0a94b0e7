// Depth of field on the command line: --focus-pixel finds the depth of the feature under a
// pixel; a feature behind other material draws the chapter's warning, and --flip brings it to
// the front; under mpirun, every compositor gives the single-process image (slab by slab, and
// lens sample by lens sample); scrim sweep writes its frames and an MP4; bad values end with a
// message.
#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <filesystem>
#include <regex>
#include <vector>

#include "scrim/image/image.hpp"
#include "scrim/image/image_io.hpp"
#include "test_support.hpp"

namespace scrim {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using testing::run_scrim;
using testing::run_scrim_mpi;

// A 65³ float32 volume (x fastest) with value `v` on planes z ∈ [z0, z1] over x ∈ [x0, x1).
struct Sheet {
  int z0, z1, x0, x1;
  float value;
};
std::string write_sheets(const testing::TempDir& dir, const std::string& name, const std::vector<Sheet>& sheets) {
  std::vector<float> v(65 * 65 * 65, 0.0f);
  for (const Sheet& s : sheets)
    for (int z = s.z0; z <= s.z1; ++z)
      for (int y = 4; y < 61; ++y)
        for (int x = s.x0; x < s.x1; ++x) v[static_cast<std::size_t>((z * 65 + y) * 65 + x)] = s.value;
  const std::string path = (dir / name).string();
  testing::write_file(path, std::string_view(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(float)));
  return path;
}

// Looking down −z from z = 200: plane z lies at view depth 200 − z.
std::vector<std::string> view(const std::string& volume, std::vector<std::string> more) {
  std::vector<std::string> args{"render", volume, "--dims", "65,65,65", "--type", "float32", "--eye", "32,32,200",
                                "--at", "32,32,0", "--size", "128x128", "--tf", "Grayscale", "--opacity",
                                "0,0,0.5,0,0.55,0.3,1,0.9"};
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

double printed(const std::string& output, const std::string& pattern) {
  std::smatch m;
  EXPECT_TRUE(std::regex_search(output, m, std::regex(pattern))) << output;
  return m.size() > 1 ? std::stod(m[1]) : -1;
}

TEST(DepthOfFieldCli, FocusPixelFindsTheDepthOfEachSheet) {
  testing::TempDir dir;
  // Near sheet (z 44–45, depth 155–156) on the left, far sheet (z 20–21, depth 179–180) on the right.
  const std::string v = write_sheets(dir, "two.raw", {{44, 45, 4, 32, 1.0f}, {20, 21, 33, 61, 1.0f}});
  auto near = run_scrim(view(v, {"--dof", "--focus-pixel", "40,64", "-o", (dir / "a.png").string()}));
  ASSERT_EQ(near.exit_code, 0) << near.output;
  auto far = run_scrim(view(v, {"--dof", "--focus-pixel", "88,64", "-o", (dir / "b.png").string()}));
  ASSERT_EQ(far.exit_code, 0) << far.output;
  // The 0.5 crossing lies inside the sheet: between its front face and one plane behind.
  const double d_near = printed(near.output, "focal depth ([0-9.]+)"), d_far = printed(far.output, "focal depth ([0-9.]+)");
  EXPECT_GE(d_near, 155.0 - 0.5);
  EXPECT_LE(d_near, 156.0);
  EXPECT_GE(d_far, 179.0 - 0.5);
  EXPECT_LE(d_far, 180.0);
  EXPECT_THAT(near.output, Not(HasSubstr("warning")));  // nothing in front of either sheet
  EXPECT_THAT(far.output, Not(HasSubstr("warning")));
}

TEST(DepthOfFieldCli, ABackFeatureWarnsAndFlipBringsItToTheFront) {
  testing::TempDir dir;
  // A faint sheet (z 44) in front of an opaque one (z 20–22) over the whole view.
  const std::string v = write_sheets(dir, "behind.raw", {{44, 44, 4, 61, 0.6f}, {20, 22, 4, 61, 1.0f}});
  auto back = run_scrim(view(v, {"--dof", "--focus-pixel", "64,64", "-o", (dir / "c.png").string()}));
  ASSERT_EQ(back.exit_code, 0) << back.output;
  EXPECT_THAT(back.output, HasSubstr("warning: the focused feature lies behind other visible material"));
  EXPECT_THAT(back.output, HasSubstr("--flip"));
  const double before = printed(back.output, "focal depth ([0-9.]+)");
  EXPECT_NEAR(before, 178, 1.0);  // the opaque sheet
  auto flipped = run_scrim(view(v, {"--dof", "--focus-pixel", "64,64", "--flip", "-o", (dir / "d.png").string()}));
  ASSERT_EQ(flipped.exit_code, 0) << flipped.output;
  EXPECT_THAT(flipped.output, Not(HasSubstr("warning")));
  // Seen from z = −136 the opaque sheet (z 20–22) lies at depth 156–158, the faint one at 180: in front.
  const double after = printed(flipped.output, "focal depth ([0-9.]+)");
  EXPECT_LT(after, 180 - 5);
  EXPECT_GE(after, 156 - 0.5);
  EXPECT_LE(after, 158.5);
}

TEST(DepthOfFieldCli, FlipLeavesAFrontFeatureInFront) {
  testing::TempDir dir;
  // The near sheet (depth 155) lies in front of the volume centre (depth 168): turning the camera
  // would put it behind, so the camera stays, and says why.
  const std::string v = write_sheets(dir, "two.raw", {{44, 45, 4, 32, 1.0f}, {20, 21, 33, 61, 1.0f}});
  auto plain = run_scrim(view(v, {"--dof", "--focus-pixel", "40,64", "-o", (dir / "a.png").string()}));
  auto flip = run_scrim(view(v, {"--dof", "--focus-pixel", "40,64", "--flip", "-o", (dir / "b.png").string()}));
  ASSERT_EQ(flip.exit_code, 0) << flip.output;
  EXPECT_THAT(flip.output, HasSubstr("already lies in front of the volume centre"));
  EXPECT_EQ(printed(flip.output, "focal depth ([0-9.]+) \\("), printed(plain.output, "focal depth ([0-9.]+) \\("));
  EXPECT_EQ(testing::read_file(dir / "a.png"), testing::read_file(dir / "b.png"));
}

TEST(DepthOfFieldCli, ASweepOfTwoFramesFocusesFrontThenBack) {
  testing::TempDir dir;
  auto r = run_scrim({"sweep", "synthetic:sphere:16", "--size", "16x16", "--frames", "2", "-o", (dir / "f").string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const double near = printed(r.output, "focal depth ([0-9.]+) →"), far = printed(r.output, "→ ([0-9.]+) →");
  EXPECT_LT(near, far);
  EXPECT_EQ(printed(r.output, "1/2 frames, focal depth ([0-9.]+)"), near);
  EXPECT_EQ(printed(r.output, "2/2 frames, focal depth ([0-9.]+)"), far);
  EXPECT_TRUE(std::filesystem::exists(dir / "f" / "frame_0001.png"));
}

image::Image npy(const std::filesystem::path& p) { return image::read_npy(p); }

TEST(DepthOfFieldCli, DistributedEqualsTheSingleProcessImage) {
  testing::TempDir dir;
  const std::vector<std::string> base{"render", "--size", "96x96", "--ert-threshold", "1", "--focus-pixel", "48,48"};
  for (const char* mode : {"--dof", "--dof-reference"}) {
    std::vector<std::string> args = base;
    args.push_back(mode);
    if (std::string(mode) == "--dof-reference") args.push_back("8");
    std::vector<std::string> one = args;
    one.insert(one.end(), {"-o", (dir / "one.npy").string()});
    auto r = run_scrim(one);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const image::Image ref = npy(dir / "one.npy");
    for (const char* compositor : {"radix-k", "tod-tree", "dsrb"}) {
      for (int ranks : {3, 4}) {
        std::vector<std::string> many = args;
        const std::string out = (dir / (std::string(compositor) + std::to_string(ranks) + ".npy")).string();
        many.insert(many.end(), {"--compositor", compositor, "-o", out});
        auto m = run_scrim_mpi(ranks, many, 240);
        ASSERT_EQ(m.exit_code, 0) << m.output;
        EXPECT_THAT(m.output, HasSubstr("composites"));
        EXPECT_LE(image::max_abs_difference(npy(out), ref), 1e-5) << mode << " " << compositor << " np " << ranks;
      }
    }
  }
}

TEST(DepthOfFieldCli, ApertureZeroEqualsTheRenderWithout) {
  testing::TempDir dir;
  auto a = run_scrim({"render", "--size", "96x96", "--renderer", "slice", "--ert-threshold", "1", "-o", (dir / "a.npy").string()});
  auto b = run_scrim({"render", "--size", "96x96", "--dof", "--aperture", "0", "--ert-threshold", "1", "-o",
                      (dir / "b.npy").string()});
  ASSERT_EQ(a.exit_code, 0) << a.output;
  ASSERT_EQ(b.exit_code, 0) << b.output;
  EXPECT_LE(image::max_abs_difference(npy(dir / "a.npy"), npy(dir / "b.npy")), 1e-5);
}

TEST(Sweep, WritesFramesFrontToBackToFrontAndAnMp4) {
  testing::TempDir dir;
  auto r = run_scrim({"sweep", "--size", "64x64", "--frames", "5", "--out", (dir / "frames").string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (int i = 0; i < 5; ++i) EXPECT_TRUE(std::filesystem::exists(dir / "frames" / ("frame_000" + std::to_string(i) + ".png")));
  EXPECT_THAT(r.output, HasSubstr("5/5 frames"));
  // Focal depths: near, middle, far, middle, near.
  const double near = printed(r.output, "focal depth ([0-9.]+) →"), far = printed(r.output, "→ ([0-9.]+) →");
  EXPECT_LT(near, far);
  // The first and last frames are focused alike: the same image.
  EXPECT_EQ(testing::read_file(dir / "frames" / "frame_0000.png"), testing::read_file(dir / "frames" / "frame_0004.png"));
  EXPECT_NE(testing::read_file(dir / "frames" / "frame_0000.png"), testing::read_file(dir / "frames" / "frame_0002.png"));
  // An existing, non-empty directory is not written into.
  auto again = run_scrim({"sweep", "--size", "64x64", "--frames", "5", "--out", (dir / "frames").string()});
  EXPECT_NE(again.exit_code, 0);
  EXPECT_THAT(again.output, HasSubstr("not empty"));
  auto mp4 = run_scrim({"sweep", "--size", "64x64", "--frames", "4", "--fps", "2", "--out", (dir / "s.mp4").string()});
  ASSERT_EQ(mp4.exit_code, 0) << mp4.output;
  const std::string video = testing::read_file(dir / "s.mp4");
  ASSERT_GT(video.size(), 100u);
  EXPECT_EQ(video.substr(4, 4), "ftyp");  // an ISO media file
  for (const auto& entry : std::filesystem::directory_iterator(dir.path()))
    EXPECT_THAT(entry.path().filename().string(), Not(HasSubstr(".scrim-frames")));  // scratch frames removed
}

TEST(DepthOfFieldCli, BadValuesEndWithAMessage) {
  auto bad = [](std::vector<std::string> extra) {
    std::vector<std::string> args{"render", "--size", "32x32", "-o", "/tmp/never-written.png"};
    args.insert(args.end(), extra.begin(), extra.end());
    auto r = run_scrim(args);
    EXPECT_NE(r.exit_code, 0) << r.output;
    return r.output;
  };
  EXPECT_THAT(bad({"--focus-depth", "3"}), HasSubstr("need --dof"));
  EXPECT_THAT(bad({"--dof", "--dof-reference", "4"}), HasSubstr("not both"));
  EXPECT_THAT(bad({"--dof", "--aperture", "-1"}), HasSubstr("lens diameter"));
  EXPECT_THAT(bad({"--dof", "--focus-pixel", "40,3"}), HasSubstr("must be a pixel X,Y of the 32x32 image"));
  EXPECT_THAT(bad({"--dof", "--focus-pixel", "0,0"}), HasSubstr("never 0.5"));
  EXPECT_THAT(bad({"--dof", "--focus-depth", "-2"}), HasSubstr("positive distance"));
  EXPECT_THAT(bad({"--dof", "--focus-depth", "3", "--focus-pixel", "1,1"}), HasSubstr("not several"));
  EXPECT_THAT(bad({"--dof", "--aperture", "1e6"}), HasSubstr("more than a quarter of the image"));
  EXPECT_THAT(bad({"--dof", "--renderer", "ray"}), HasSubstr("cannot use --renderer ray"));
  EXPECT_THAT(bad({"--dof-reference", "0"}), HasSubstr("at least 1 lens sample"));
  EXPECT_FALSE(std::filesystem::exists("/tmp/never-written.png"));
}

}  // namespace
}  // namespace scrim
