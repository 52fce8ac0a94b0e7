// A homogeneous slab seen orthographically has total opacity 1 − (1 − a)^(L / unit) (ParaView's
// opacity semantics), within one sample's worth, whatever the sample step.
#include <gtest/gtest.h>

#include <cmath>

#include "scrim/render/ray_caster.hpp"
#include "scrim/scene/camera.hpp"

namespace scrim {
namespace {

struct Slab {
  volume::Volume volume;
  double thickness;  // world units along z
};

Slab make_slab(Vec3i dims, Vec3d spacing) {
  volume::Grid grid{dims, spacing, {0, 0, 0}};
  volume::Volume v(grid, volume::ScalarType::Float32, grid.index_box());
  std::fill(v.data<float>(), v.data<float>() + v.voxel_count(), 1.0f);
  return {std::move(v), static_cast<double>(dims.z - 1) * spacing.z};
}

scene::TransferFunction constant_opacity(double a) {
  scene::TransferFunction tf;
  tf.colors = {{0, {1, 1, 1}}, {2, {1, 1, 1}}};
  tf.opacities = {{0, a}, {2, a}};
  return tf;
}

// Opacity of the ray through the slab's middle, looking down −z.
float centre_opacity(const Slab& slab, double a, double step, double unit) {
  const volume::Grid& g = slab.volume.grid();
  scene::Camera camera = scene::Camera::orbit(g.world_bounds(), 0, 0, 1, {0, 1, 0}, 33, 33, 30, true);
  scene::RenderSettings settings;
  settings.step = step;
  settings.ert_threshold = 1;
  settings.opacity_unit_distance = unit;
  render::RayCaster caster(slab.volume, render::whole_volume_box(g), constant_opacity(a), settings);
  return caster.render(camera).image.at(16, 16).a;
}

TEST(Slab, TotalOpacityFollowsThicknessNotStep) {
  Slab slab = make_slab({9, 9, 41}, {1, 1, 1});
  for (double a : {0.02, 0.1, 0.5}) {
    const double unit = 1.0;
    const double expected = 1 - std::pow(1 - a, slab.thickness / unit);
    for (double step : {0.25, 0.37, 0.5, 1.0, 2.0}) {
      // One sample's worth: the opacity a single step adds.
      const double one_sample = 1 - std::pow(1 - a, step / unit);
      float got = centre_opacity(slab, a, step, unit);
      EXPECT_NEAR(got, expected, one_sample * (1 - expected) + 1e-5) << "a=" << a << " step=" << step;
    }
  }
}

TEST(Slab, OpacityUnitDistanceScalesTheThickness) {
  Slab slab = make_slab({9, 9, 41}, {1, 1, 1});
  const double a = 0.1, unit = 4.0, step = 0.5;
  const double expected = 1 - std::pow(1 - a, slab.thickness / unit);
  EXPECT_NEAR(centre_opacity(slab, a, step, unit), expected, (1 - std::pow(1 - a, step / unit)) + 1e-5);
}

TEST(Slab, AnisotropicSpacingUsesWorldThickness) {
  // z spacing 2: 20 voxel intervals are 40 world units; the unit is the smallest spacing (1).
  Slab slab = make_slab({9, 9, 21}, {1, 1, 2});
  const double a = 0.05, step = 0.5;
  const double expected = 1 - std::pow(1 - a, slab.thickness / 1.0);
  EXPECT_NEAR(centre_opacity(slab, a, step, 1.0), expected, (1 - std::pow(1 - a, step)) + 1e-5);
}

TEST(Slab, PremultipliedColourEqualsOpacityForWhite) {
  Slab slab = make_slab({9, 9, 41}, {1, 1, 1});
  const volume::Grid& g = slab.volume.grid();
  scene::Camera camera = scene::Camera::orbit(g.world_bounds(), 0, 0, 1, {0, 1, 0}, 33, 33, 30, true);
  scene::RenderSettings settings;
  settings.ert_threshold = 1;
  image::Rgba p = render::RayCaster(slab.volume, render::whole_volume_box(g), constant_opacity(0.1), settings)
                      .render(camera)
                      .image.at(16, 16);
  EXPECT_GT(p.a, 0.5f);
  EXPECT_NEAR(p.r, p.a, 1e-6);
  EXPECT_NEAR(p.g, p.a, 1e-6);
  EXPECT_NEAR(p.b, p.a, 1e-6);
}

}  // namespace
}  // namespace scrim
