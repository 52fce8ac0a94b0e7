// scrim render --frames N --orbit DEG | --camera-path FILE: a movie from one warm session, whose
// frame i is what `scrim render` gives with frame i's camera — on one process and under mpirun;
// --timings lists every frame; bad values end with a message and leave nothing behind.
#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace scrim {
namespace {

using ::testing::HasSubstr;
using testing::read_file;
using testing::run_scrim;
using testing::run_scrim_mpi;

std::string frame(const std::filesystem::path& dir, int i) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%04d.png", i);
  return read_file(dir / name);
}

TEST(OrbitMovie, EachFrameIsTheFreshRenderOfItsCamera) {
  testing::TempDir dir;
  const std::vector<std::string> scene{"synthetic:combustion:40", "--size", "48x40", "--elevation", "25"};
  std::vector<std::string> args{"render"};
  args.insert(args.end(), scene.begin(), scene.end());
  args.insert(args.end(), {"--frames", "4", "--orbit", "360", "-o", (dir / "orbit").string(), "--timings",
                           (dir / "t.json").string()});
  auto r = run_scrim(args);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("4/4 frames"));
  for (int i = 0; i < 4; ++i) {
    std::vector<std::string> one{"render"};
    one.insert(one.end(), scene.begin(), scene.end());
    const std::string out = (dir / ("one" + std::to_string(i) + ".png")).string();
    one.insert(one.end(), {"--azimuth", std::to_string(30 + 90 * i), "-o", out});
    ASSERT_EQ(run_scrim(one).exit_code, 0);
    EXPECT_EQ(frame(dir / "orbit", i), read_file(out)) << "frame " << i;
  }
  const auto timings = nlohmann::json::parse(read_file(dir / "t.json"));
  ASSERT_EQ(timings["frames"].size(), 4u);
  EXPECT_GT(timings["frames"][3]["render_s"].get<double>(), 0);
}

TEST(OrbitMovie, ACameraPathInterpolatesItsKeys) {
  testing::TempDir dir;
  testing::write_file(dir / "path.json",
                      R"({"keys": [{"t": 0, "azimuth": 0, "zoom": 1}, {"t": 1, "azimuth": 100, "zoom": 2}]})");
  auto r = run_scrim({"render", "synthetic:sphere:24", "--size", "32x32", "--frames", "3", "--camera-path",
                      (dir / "path.json").string(), "-o", (dir / "m").string()});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_EQ(run_scrim({"render", "synthetic:sphere:24", "--size", "32x32", "--azimuth", "50", "--zoom", "1.5", "-o",
                       (dir / "mid.png").string()})
                .exit_code,
            0);
  EXPECT_EQ(frame(dir / "m", 1), read_file(dir / "mid.png"));
}

TEST(OrbitMovie, UnderMpirunTheFramesAreTheSingleProcessOnes) {
  testing::TempDir dir;
  const std::vector<std::string> base{"render", "synthetic:combustion:40", "--size", "40x40", "--exact", "--frames",
                                      "3", "--orbit", "120", "--transparent"};
  std::vector<std::string> one = base, many = base;
  one.insert(one.end(), {"-o", (dir / "one").string()});
  many.insert(many.end(), {"-o", (dir / "many").string(), "--compositor", "tod-tree"});
  ASSERT_EQ(run_scrim(one).exit_code, 0);
  auto m = run_scrim_mpi(3, many, 240);
  ASSERT_EQ(m.exit_code, 0) << m.output;
  for (int i = 0; i < 3; ++i) {
    const testing::Png a = testing::read_png(dir / "one" / ("frame_000" + std::to_string(i) + ".png"));
    const testing::Png b = testing::read_png(dir / "many" / ("frame_000" + std::to_string(i) + ".png"));
    ASSERT_EQ(a.pixels.size(), b.pixels.size());
    int worst = 0;
    for (std::size_t k = 0; k < a.pixels.size(); ++k) worst = std::max(worst, std::abs(int(a.pixels[k]) - int(b.pixels[k])));
    EXPECT_LE(worst, 1) << "frame " << i;  // 5e-6 apart in float: one 8-bit step at most
  }
}

TEST(OrbitMovie, BadValuesEndWithAMessage) {
  testing::TempDir dir;
  const std::string out = (dir / "m").string();
  auto r = run_scrim({"render", "synthetic:sphere:16", "--frames", "3", "-o", out});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.output, HasSubstr("--orbit DEG"));
  r = run_scrim({"render", "synthetic:sphere:16", "--frames", "3", "--orbit", "90", "-o", (dir / "x.png").string()});
  EXPECT_THAT(r.output, HasSubstr("-o DIR"));
  r = run_scrim({"render", "synthetic:sphere:16", "--orbit", "90", "-o", out});
  EXPECT_THAT(r.output, HasSubstr("give --frames N"));
  testing::write_file(dir / "bad.json", R"({"keys": [{"t": 0.5, "azimuth": 1}, {"t": 0.2, "azimuth": 2}]})");
  r = run_scrim({"render", "synthetic:sphere:16", "--frames", "3", "--camera-path", (dir / "bad.json").string(), "-o",
                 out});
  EXPECT_THAT(r.output, HasSubstr("grow from key to key"));
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
}  // namespace scrim
