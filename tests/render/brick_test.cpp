// Bricks rendered alone on the global sample lattice and composited serially in visibility
// order equal the whole render (max abs error ≤ 1e-5, early termination off): 8 bricks and 7
// uneven ones, perspective and orthographic, from outside and from inside the volume. Every
// partial image's rect is tight — the bounding box of its pixels with alpha > 0, inside the
// brick's projection — and its row counts count those pixels.
#include <gtest/gtest.h>

#include "render_fixtures.hpp"
#include "scrim/image/sparse_image.hpp"
#include "scrim/scene/presets.hpp"
#include "test_support.hpp"

namespace scrim {
namespace {

struct Case {
  const char* volume;
  int bricks;
  double bias;
  bool ortho;
  bool shade;
  double azimuth, elevation, zoom;
  friend void PrintTo(const Case& c, std::ostream* os) {
    *os << c.volume << ", " << c.bricks << " bricks, " << (c.ortho ? "ortho" : "persp") << (c.shade ? ", shaded" : "")
        << ", az " << c.azimuth << " el " << c.elevation << " zoom " << c.zoom;
  }
};

class BrickComposite : public ::testing::TestWithParam<Case> {};

TEST_P(BrickComposite, EqualsTheWholeRender) {
  const Case& c = GetParam();
  std::string spec = c.volume[0] == 's' ? std::string(c.volume) : testing::data_path(c.volume).string();
  auto source = volume::open_volume(spec);
  const volume::Grid& grid = source->info().grid;
  volume::Volume whole_data = source->read();
  volume::ValueRange range = whole_data.range();

  scene::TransferFunctionSpec tf_spec;
  tf_spec.preset = "Cool to Warm";
  tf_spec.opacity = "0,0, 0.2,0.05, 0.5,0.3, 1,0.6";
  scene::TransferFunction tf = scene::make_transfer_function(tf_spec, range.lo, range.hi);
  scene::RenderSettings settings;
  settings.ert_threshold = 1;
  settings.shade = c.shade;
  scene::Camera camera =
      scene::Camera::orbit(grid.world_bounds(), c.azimuth, c.elevation, c.zoom, {0, 1, 0}, 96, 80, 40, c.ortho);

  Box3d all = render::whole_volume_box(grid);
  image::Image whole = render::RayCaster(whole_data, all, tf, settings).render(camera).image;

  std::vector<Box3d> bricks;
  testing::split_in_visibility_order(all, c.bricks, c.bias, grid, camera, bricks);
  ASSERT_EQ(static_cast<int>(bricks.size()), c.bricks);
  std::vector<image::Image> parts;
  for (const Box3d& b : bricks) {
    render::PartialImage part = testing::render_box(*source, b, tf, settings, camera);
    const Rect rect = part.image.rect();
    EXPECT_EQ(intersect(rect, render::expected_rect(grid, b, camera)), rect);
    std::vector<int32_t> counts(static_cast<std::size_t>(rect.height()));
    EXPECT_EQ(image::active_bounds(part.image, rect, counts.data()), rect) << "not tight";
    EXPECT_EQ(part.row_active, counts);
    parts.push_back(std::move(part.image));
  }
  image::Image composite = testing::composite_in_order(parts);

  // The check is only meaningful if the render shows something.
  float peak = 0;
  for (int y = 0; y < whole.height(); ++y)
    for (int x = 0; x < whole.width(); ++x) peak = std::max(peak, whole.at(x, y).a);
  ASSERT_GT(peak, 0.2f);
  EXPECT_LE(image::max_abs_difference(composite, whole), 1e-5f);
}

INSTANTIATE_TEST_SUITE_P(
    Volumes, BrickComposite,
    ::testing::Values(
        Case{"neghip/neghip.nhdr", 8, 0.0, false, false, 30, 20, 1.0},
        Case{"neghip/neghip.nhdr", 7, 0.13, false, true, -50, 35, 1.3},
        Case{"neghip/neghip.nhdr", 8, 0.0, true, true, 120, -25, 1.0},
        Case{"neghip/neghip.nhdr", 7, 0.13, true, false, 200, 10, 1.0},
        // Zoomed in until the eye sits inside the volume: bricks behind the eye and around it.
        Case{"neghip/neghip.nhdr", 8, 0.0, false, false, 10, 5, 8.0},
        Case{"neghip/neghip.nhdr", 7, 0.2, false, true, 75, -40, 5.0},
        Case{"headsq/quarter.nhdr", 7, 0.11, false, true, 160, 30, 1.0},
        Case{"synthetic:marschner-lobb:41", 8, 0.0, false, false, 45, 45, 1.0},
        Case{"synthetic:combustion:40", 7, -0.15, true, true, 0, 0, 1.0}),
    [](const ::testing::TestParamInfo<Case>& p) {
      return "case" + std::to_string(p.index) + (p.param.ortho ? "_ortho" : "_persp") +
             (p.param.shade ? "_shaded_" : "_") + std::to_string(p.param.bricks) + "bricks";
    });

}  // namespace
}  // namespace scrim
