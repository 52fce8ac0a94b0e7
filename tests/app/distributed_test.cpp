// `mpirun -np P scrim render` equals the single-process render of the same scene (early ray
// termination off, max abs error ≤ 1e-5) for P = 1, 2, 3, 8, on a shared dataset and on
// synthetic:combustion, perspective and orthographic, with the eye inside the volume among the
// k-d split planes, and with every compositor; and a failure on any rank ends every rank with
// that rank's message, a non-zero exit and no output file.
#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <nlohmann/json.hpp>

#include "scrim/composite/compositor.hpp"
#include "scrim/image/image_io.hpp"
#include "test_support.hpp"

namespace scrim {
namespace {

using ::testing::HasSubstr;
using testing::run_scrim;
using testing::run_scrim_mpi;

struct Scene {
  std::string name;
  std::vector<std::string> args;
};

std::vector<Scene> scenes() {
  const std::string neghip = testing::data_path("neghip/neghip.nhdr").string();
  return {
      {"neghip_perspective_shaded", {neghip, "--azimuth", "35", "--elevation", "20", "--shade"}},
      // Zoomed in until the eye sits inside the volume, among the split planes.
      {"neghip_eye_inside", {neghip, "--azimuth", "-60", "--elevation", "15", "--zoom", "6", "--fov", "70"}},
      {"neghip_orthographic", {neghip, "--ortho", "--azimuth", "120", "--elevation", "-30"}},
      {"combustion_perspective", {"synthetic:combustion:40", "--azimuth", "200", "--elevation", "10", "--shade"}},
      {"combustion_eye_inside", {"synthetic:combustion:40", "--eye", "21,30,18", "--at", "40,40,40", "--fov", "80"}},
      {"combustion_orthographic", {"synthetic:combustion:40", "--ortho", "--elevation", "60"}},
  };
}

// "render" + args + more.
std::vector<std::string> with(const std::vector<std::string>& args, const std::vector<std::string>& more) {
  std::vector<std::string> all = {"render"};
  all.insert(all.end(), args.begin(), args.end());
  all.insert(all.end(), more.begin(), more.end());
  return all;
}

TEST(DistributedRender, EqualsTheSingleProcessRender) {
  testing::TempDir dir;
  const std::vector<std::string> common = {"--size", "96x80", "--ert-threshold", "1", "--opacity", "0,0, 0.2,0.02, 1,0.5"};
  for (const Scene& s : scenes()) {
    std::vector<std::string> args = s.args;
    args.insert(args.end(), common.begin(), common.end());
    auto reference = run_scrim(with(args, {"-o", (dir / "ref.npy").string()}));
    ASSERT_EQ(reference.exit_code, 0) << reference.output;
    image::Image ref = image::read_npy(dir / "ref.npy");
    for (int p : {1, 2, 3, 8}) {
      std::string name = "p";
      name += std::to_string(p);
      name += ".npy";
      const std::string out = (dir / name).string();
      auto r = run_scrim_mpi(p, with(args, {"-o", out}));
      ASSERT_EQ(r.exit_code, 0) << s.name << " P=" << p << "\n" << r.output;
      EXPECT_LE(image::max_abs_difference(image::read_npy(out), ref), 1e-5f) << s.name << " with " << p << " ranks";
    }
  }
}

// Every compositor of the registry that composites in visibility order.
std::vector<std::string> ordered_compositors() {
  std::vector<std::string> names;
  for (const composite::CompositorInfo& info : composite::registry())
    if (info.ordered) names.push_back(info.name);
  return names;
}

TEST(DistributedRender, EveryCompositorGivesTheSameImage) {
  testing::TempDir dir;
  const std::vector<std::string> args = {testing::data_path("headsq/quarter.nhdr").string(), "--size", "90x70",
                                         "--ert-threshold", "1", "--azimuth", "150", "--up", "0,0,1", "--shade"};
  auto reference = run_scrim(with(args, {"-o", (dir / "ref.npy").string()}));
  ASSERT_EQ(reference.exit_code, 0) << reference.output;
  image::Image ref = image::read_npy(dir / "ref.npy");
  for (const std::string& c : ordered_compositors()) {
    auto r = run_scrim_mpi(5, with(args, {"--compositor", c, "-o", (dir / "c.npy").string()}));
    ASSERT_EQ(r.exit_code, 0) << c << "\n" << r.output;
    EXPECT_LE(image::max_abs_difference(image::read_npy(dir / "c.npy"), ref), 1e-5f) << c;
  }
  // DSRB overlapped with rendering, its scheduler on a compositing rank (every rank renders).
  auto colocated = run_scrim_mpi(4, with(args, {"--compositor", "dsrb", "--scheduler", "colocated", "--regions", "5", "-o",
                                                (dir / "c.npy").string()}));
  ASSERT_EQ(colocated.exit_code, 0) << colocated.output;
  EXPECT_LE(image::max_abs_difference(image::read_npy(dir / "c.npy"), ref), 1e-5f) << "dsrb colocated";
  EXPECT_THAT(colocated.output, HasSubstr("composited (dsrb) in"));
}

TEST(DistributedRender, OpaquePngsFromEveryCompositorMatchTheSingleProcessOne) {
  // An opaque PNG has its background blended by the compositor (TOD-Tree then sends colour
  // without alpha); every compositor's PNG equals the single-process one to one 8-bit level.
  testing::TempDir dir;
  const std::vector<std::string> args = {"synthetic:combustion:40", "--size", "80x96", "--ert-threshold", "1", "--shade",
                                         "--background", "0.2,0.3,0.45", "--azimuth", "-40"};
  auto reference = run_scrim(with(args, {"-o", (dir / "ref.png").string()}));
  ASSERT_EQ(reference.exit_code, 0) << reference.output;
  testing::Png ref = testing::read_png(dir / "ref.png");
  for (const std::string& c : ordered_compositors()) {
    auto r = run_scrim_mpi(6, with(args, {"--compositor", c, "-o", (dir / "c.png").string()}));
    ASSERT_EQ(r.exit_code, 0) << c << "\n" << r.output;
    testing::Png got = testing::read_png(dir / "c.png");
    ASSERT_EQ(got.pixels.size(), ref.pixels.size());
    int worst = 0;
    for (std::size_t i = 0; i < ref.pixels.size(); ++i) worst = std::max(worst, std::abs(got.pixels[i] - ref.pixels[i]));
    EXPECT_LE(worst, 1) << c;
  }
}

TEST(DistributedRender, WritesPerRankTimings) {
  testing::TempDir dir;
  auto r = run_scrim_mpi(3, {"render", "synthetic:sphere:40", "--size", "64x64", "-o", (dir / "s.png").string(), "--timings",
                             (dir / "t.json").string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  nlohmann::json t = nlohmann::json::parse(testing::read_file(dir / "t.json"));
  EXPECT_EQ(t["ranks"], 3);
  ASSERT_EQ(t["per_rank"].size(), 3u);
  for (const auto& rank : t["per_rank"])
    for (const char* key : {"load_s", "render_s", "composite_s", "bytes_sent", "bytes_received", "voxels_loaded"})
      EXPECT_TRUE(rank.contains(key)) << key;
  for (const char* key : {"load_s", "render_s", "composite_s", "bytes_sent"}) {
    EXPECT_TRUE(t["max"].contains(key)) << key;
    EXPECT_TRUE(t["median"].contains(key)) << key;
  }
  // Each rank loaded only its brick (plus ghost layer): far fewer voxels than the whole 40³.
  for (const auto& rank : t["per_rank"]) EXPECT_LT(rank["voxels_loaded"].get<int64_t>(), 40 * 40 * 40 * 3 / 4);
}

struct Failure {
  std::string what;
  std::string script;  // per-rank shell command ($SCRIM, $OMPI_COMM_WORLD_RANK)
  std::string message;
};

TEST(DistributedRender, AFailureOnAnyRankStopsEveryRankWithItsMessage) {
  testing::TempDir dir;
  // A copy of neghip whose data is truncated: only the rank that is handed it fails.
  std::string raw = testing::read_file(testing::data_path("neghip/neghip.raw"));
  testing::write_file(dir / "short.raw", raw.substr(0, raw.size() / 2));
  const std::string out = (dir / "out.png").string();
  const std::string good = testing::data_path("neghip/neghip.raw").string();
  const std::string raw_flags = " --dims 66,66,66 --type uint8 --size 48x48 -o " + out;
  std::vector<Failure> failures = {
      {"one rank with another image size",
       "if [ $OMPI_COMM_WORLD_RANK = 1 ]; then s=64x64; else s=48x48; fi; exec $SCRIM render synthetic:box:20 --size $s -o " + out,
       "rank 1: this rank was given other parameters than rank 0"},
      {"one rank unable to read its volume",
       "if [ $OMPI_COMM_WORLD_RANK = 2 ]; then v=" + (dir / "short.raw").string() + "; else v=" + good +
           "; fi; exec $SCRIM render $v" + raw_flags,
       "rank 2: '" + (dir / "short.raw").string() + "' holds 143748 bytes of voxel data"},
      {"an unknown compositor", "exec $SCRIM render synthetic:box:20 --compositor fastest -o " + out,
       "unknown compositor 'fastest'"},
      {"a radix vector that does not multiply to P",
       "exec $SCRIM render synthetic:box:20 --compositor radix-k --radix 2,2 -o " + out, "--radix 2,2 multiplies to 4"},
      {"TOD-Tree with r = 0", "exec $SCRIM render synthetic:box:20 --compositor tod-tree --r 0 --k 2 -o " + out,
       "--r 0 must be at least 1"},
      {"TOD-Tree with k = 1", "exec $SCRIM render synthetic:box:20 --compositor tod-tree --r 2 --k 1 -o " + out,
       "--k 1 must be at least 2"},
      {"DSRB with no regions", "exec $SCRIM render synthetic:box:20 --compositor dsrb --regions 0 -o " + out,
       "--regions 0 must be between 1 and 512"},
      {"DSRB with an unknown scheduler placement",
       "exec $SCRIM render synthetic:box:20 --compositor dsrb --scheduler nowhere -o " + out, "--scheduler 'nowhere'"},
      // Failures where other ranks are already compositing (DSRB starts as its render ends):
      // the job is stopped with the failing rank's message, nothing hangs.
      {"a render failure under DSRB",
       "SCRIM_INJECT_FAULT=render:1 exec $SCRIM render synthetic:box:20 --compositor dsrb --scheduler colocated -o " + out,
       "rendering failed: injected fault in render on rank 1"},
      {"a render failure under TOD-Tree",
       "SCRIM_INJECT_FAULT=render:2 exec $SCRIM render synthetic:box:20 --compositor tod-tree -o " + out,
       "rank 2: injected fault in render on rank 2"},
      {"a compositing failure under DSRB",
       "SCRIM_INJECT_FAULT=composite:0 exec $SCRIM render synthetic:box:20 --compositor dsrb -o " + out,
       "compositing with dsrb failed: injected fault in composite on rank 0"},
  };
  for (const Failure& f : failures) {
    testing::CommandResult r = testing::run_mpi_script(3, f.script, 60);
    EXPECT_NE(r.exit_code, 0) << f.what;
    EXPECT_NE(r.exit_code, 124) << f.what << ": timed out (a rank hung)";
    EXPECT_THAT(r.output, HasSubstr("scrim: error: ")) << f.what;
    EXPECT_THAT(r.output, HasSubstr(f.message)) << f.what << "\n" << r.output;
    EXPECT_FALSE(std::filesystem::exists(out)) << f.what << ": partial output";
  }
}

}  // namespace
}  // namespace scrim
