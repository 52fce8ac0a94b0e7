// scrim render --renderer gl (the GLSL ray caster, headless EGL; llvmpipe in CI): alone and under
// mpirun with several compositors, the image equals the CPU ray caster's within 1e-5 (measured:
// under 1e-6 on llvmpipe), and --timings names the GL device.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "scrim/image/image_io.hpp"
#include "test_support.hpp"

namespace scrim {
namespace {

using ::testing::HasSubstr;

constexpr float kTolerance = 1e-5f;

std::string render_script(const std::string& volume, const std::string& extra, const std::string& out) {
  return "exec $SCRIM render " + volume + " --size 80x64 --azimuth 35 --elevation 20 --ert-threshold 1 " + extra +
         " -o " + out;
}

TEST(GlRenderer, EqualsTheCpuRayCasterAloneAndDistributed) {
  testing::TempDir dir;
  const std::string neghip = testing::data_path("neghip/neghip.nhdr").string();
  for (const std::string& volume : {neghip, std::string("synthetic:combustion:40 --shade")}) {
    const std::string cpu = (dir / "cpu.npy").string();
    testing::CommandResult r = testing::run_mpi_script(1, render_script(volume, "", cpu), 60);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const image::Image expected = image::read_npy(cpu);
    struct Run {
      int ranks;
      std::string compositor;
    };
    for (const Run& run : {Run{1, "radix-k"}, Run{3, "tod-tree"}, Run{4, "dsrb"}, Run{4, "binary-swap"}}) {
      const std::string gl = (dir / "gl.npy").string(), timings = (dir / "t.json").string();
      r = testing::run_mpi_script(
          run.ranks, render_script(volume, "--renderer gl --compositor " + run.compositor + " --timings " + timings, gl), 120);
      ASSERT_EQ(r.exit_code, 0) << volume << ", " << run.ranks << " ranks, " << run.compositor << "\n" << r.output;
      EXPECT_LE(image::max_abs_difference(image::read_npy(gl), expected), kTolerance)
          << volume << ", " << run.ranks << " ranks, " << run.compositor;
      std::ifstream in(timings);
      const nlohmann::json j = nlohmann::json::parse(in);
      EXPECT_EQ(j["renderer"], "gl");
      EXPECT_FALSE(j["gl_device"].get<std::string>().empty());
    }
  }
}

// --renderer gl --device host: each rank's GL image stays in its texture buffer and TOD-Tree on
// device buffers composites it from a map of that buffer (ch. 5.2.1's hand-over, with the host
// standing in for CUDA): the same image as the CPU caster's, alone and on 3 and 4 ranks (staged
// too), and --timings says the buffer was mapped, not read back.
TEST(GlRenderer, HandsItsBufferToTheDeviceCompositorWithoutReadingItBack) {
  testing::TempDir dir;
  const std::string neghip = testing::data_path("neghip/neghip.nhdr").string();
  const std::string cpu = (dir / "cpu.npy").string();
  testing::CommandResult r = testing::run_mpi_script(1, render_script(neghip, "", cpu), 60);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const image::Image expected = image::read_npy(cpu);
  for (int ranks : {1, 3, 4})
    for (const std::string staging : {"", " --device-staging"}) {
      const std::string gl = (dir / "gl.npy").string(), timings = (dir / "t.json").string();
      r = testing::run_mpi_script(ranks,
                                  render_script(neghip, "--renderer gl --compositor tod-tree --device host" + staging +
                                                            " --timings " + timings,
                                                gl),
                                  120);
      ASSERT_EQ(r.exit_code, 0) << ranks << " ranks" << staging << "\n" << r.output;
      EXPECT_LE(image::max_abs_difference(image::read_npy(gl), expected), kTolerance) << ranks << " ranks" << staging;
      std::ifstream in(timings);
      const nlohmann::json j = nlohmann::json::parse(in);
      EXPECT_EQ(j["compositor"], "tod-tree-device");
      EXPECT_THAT(j["gl_handover"].get<std::string>(), HasSubstr("mapped into host memory")) << ranks << " ranks";
    }
  // Without --device the GL image is read back into the host compositor.
  const std::string timings = (dir / "t.json").string();
  r = testing::run_mpi_script(2, render_script(neghip, "--renderer gl --compositor tod-tree --timings " + timings,
                                               (dir / "gl.npy").string()), 120);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(timings);
  EXPECT_EQ(nlohmann::json::parse(in)["gl_handover"], "read back");
}

TEST(GlRenderer, RefusesWhatItCannotDo) {
  testing::TempDir dir;
  const std::string out = (dir / "x.png").string();
  testing::CommandResult r =
      testing::run_mpi_script(1, "exec $SCRIM render synthetic:box:16 --renderer gl --dof -o " + out, 60);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("--dof renders view-aligned slices; it cannot use --renderer gl"));
  r = testing::run_mpi_script(1, "exec $SCRIM render synthetic:box:16 --renderer gl --dof-reference 4 -o " + out, 60);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("it cannot use --renderer gl"));
}

}  // namespace
}  // namespace scrim
