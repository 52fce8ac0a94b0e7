// Empty-space skipping never changes the image (identical within 1e-6) while it skips samples,
// and the thread count never changes it either (identical images for 1 and 2 threads).
#include <gtest/gtest.h>

#include "render_fixtures.hpp"
#include "test_support.hpp"

namespace scrim {
namespace {

struct Rendered {
  render::PartialImage frame;
};

render::PartialImage render_with(const std::string& volume_spec, bool skip, int threads, bool shade, double ert,
                                 const std::string& opacity) {
  auto source = volume::open_volume(volume_spec);
  volume::Volume data = source->read();
  volume::ValueRange range = data.range();
  scene::TransferFunctionSpec spec;
  spec.preset = "Viridis";
  spec.opacity = opacity;
  scene::TransferFunction tf = scene::make_transfer_function(spec, range.lo, range.hi);
  scene::RenderSettings settings;
  settings.empty_space_skipping = skip;
  settings.threads = threads;
  settings.shade = shade;
  settings.ert_threshold = ert;
  const volume::Grid& g = data.grid();
  scene::Camera camera = scene::Camera::orbit(g.world_bounds(), 35, 25, 1.1, {0, 1, 0}, 120, 100, 30, false);
  return render::RayCaster(data, render::whole_volume_box(g), tf, settings).render(camera);
}

TEST(EmptySpaceSkipping, DoesNotChangeTheImage) {
  const std::string neghip = testing::data_path("neghip/neghip.nhdr").string();
  // Opacity zero below 40 % of the range: most of neghip is empty space.
  for (bool shade : {false, true}) {
    auto on = render_with(neghip, true, 0, shade, 0.99, "0,0, 0.4,0, 0.6,0.4, 1,0.8");
    auto off = render_with(neghip, false, 0, shade, 0.99, "0,0, 0.4,0, 0.6,0.4, 1,0.8");
    EXPECT_LE(image::max_abs_difference(on.image, off.image), 1e-6f);
    EXPECT_GT(on.stats.samples_skipped, on.stats.samples) << "the test needs a scene where skipping matters";
    EXPECT_EQ(off.stats.samples_skipped, 0);
    EXPECT_LT(on.stats.samples, off.stats.samples);
  }
}

TEST(EmptySpaceSkipping, DoesNotChangeTheImageOfAFloatVolume) {
  auto on = render_with("synthetic:combustion:48", true, 0, true, 1, "0,0, 0.25,0, 0.5,0.2, 1,0.9");
  auto off = render_with("synthetic:combustion:48", false, 0, true, 1, "0,0, 0.25,0, 0.5,0.2, 1,0.9");
  EXPECT_LE(image::max_abs_difference(on.image, off.image), 1e-6f);
  EXPECT_GT(on.stats.samples_skipped, 0);
}

TEST(Threads, OneAndTwoThreadsGiveIdenticalImages) {
  const std::string neghip = testing::data_path("neghip/neghip.nhdr").string();
  auto one = render_with(neghip, true, 1, true, 0.99, "ramp");
  auto two = render_with(neghip, true, 2, true, 0.99, "ramp");
  EXPECT_EQ(image::max_abs_difference(one.image, two.image), 0.0f);
  EXPECT_EQ(one.stats.samples, two.stats.samples);
}

}  // namespace
}  // namespace scrim
