// The SIMD marchers (one ray per lane, lane-by-lane reads, rows interleaved in pairs for 8- and
// 16-bit voxels, opacity re-corrected through the optical-depth table for perspective slices)
// give exactly the scalar marcher's image — bit for bit — on random volumes, transfer functions
// and cameras with odd image and volume sizes, for ray casting and view-aligned slices; and
// random bricks composite to the whole render on every path, slices included; a caster given a
// new transfer function renders as a fresh one.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "render_fixtures.hpp"

namespace scrim {
namespace {

using Scene = testing::MarchScene;

// A smooth random field of `type` (sums of a few random waves) with a random transfer function
// (zero opacity over part of the range, so that skipping has work) and a random orbit camera.
Scene random_scene(std::mt19937& rng, volume::ScalarType type) {
  std::uniform_int_distribution<int> size(9, 31);
  std::uniform_real_distribution<double> u(0, 1);
  const Vec3i dims{size(rng), size(rng), size(rng)};
  volume::Grid grid{dims, {0.5 + u(rng), 0.5 + u(rng), 0.5 + u(rng)}, {u(rng), -u(rng), 0}};
  volume::Volume v(grid, type, grid.index_box());
  double k[3][3], phase[3];
  for (auto& w : k)
    for (double& c : w) c = 0.1 + 0.6 * u(rng);
  for (double& p : phase) p = 6 * u(rng);
  volume::dispatch(type, [&](auto t) {
    using T = decltype(t);
    T* out = v.data<T>();
    const double scale = std::is_floating_point_v<T> ? 1.0 : (sizeof(T) == 1 ? 40.0 : 9000.0);
    const double bias = std::is_signed_v<T> || std::is_floating_point_v<T> ? 0.0 : 3.0;
    for (int64_t z = 0; z < dims.z; ++z)
      for (int64_t y = 0; y < dims.y; ++y)
        for (int64_t x = 0; x < dims.x; ++x) {
          double f = bias;
          for (int w = 0; w < 3; ++w) f += std::sin(k[w][0] * x + k[w][1] * y + k[w][2] * z + phase[w]);
          out[(z * dims.y + y) * dims.x + x] = static_cast<T>(std::round(f * scale * 100) / 100);
        }
  });
  const volume::ValueRange r = v.range();
  scene::TransferFunctionSpec spec;
  spec.preset = u(rng) < 0.5 ? "Viridis" : "Cool to Warm";
  const double a = 0.2 + 0.3 * u(rng), b = a + 0.1 + 0.3 * u(rng);
  spec.opacity = "0,0, " + std::to_string(a) + ",0, " + std::to_string(b) + "," + std::to_string(0.2 + 0.7 * u(rng)) + ", 1," +
                 std::to_string(u(rng));
  Scene s{std::move(v), scene::make_transfer_function(spec, r.lo, r.hi), {}, {}};
  s.settings.threads = 1;
  s.settings.step = 0.3 + 0.5 * u(rng);
  s.settings.shade = u(rng) < 0.5;
  s.settings.ert_threshold = u(rng) < 0.5 ? 1.0 : 0.95;
  std::uniform_int_distribution<int> pixels(17, 53);
  s.camera = scene::Camera::orbit(grid.world_bounds(), 360 * u(rng), 170 * u(rng) - 85, 0.8 + 0.6 * u(rng), {0, 1, 0},
                                  pixels(rng), pixels(rng), 25 + 20 * u(rng), u(rng) < 0.3);
  return s;
}

// The voxels of `box` of a volume that holds its whole grid, as a brick.
volume::Volume copy_region(const volume::Volume& whole, const Box3i& box) {
  volume::Volume out(whole.grid(), whole.type(), box);
  const Vec3i n = whole.extent(), m = box.size();
  volume::dispatch(whole.type(), [&](auto t) {
    using T = decltype(t);
    for (int64_t k = 0; k < m.z; ++k)
      for (int64_t j = 0; j < m.y; ++j)
        for (int64_t i = 0; i < m.x; ++i)
          out.data<T>()[(k * m.y + j) * m.x + i] =
              whole.data<T>()[((k + box.lo.z) * n.y + (j + box.lo.y)) * n.x + (i + box.lo.x)];
  });
  return out;
}

image::Image render_path(const Scene& s, const std::string& path, bool slices, const Box3d& owned) {
  scene::RenderSettings settings = s.settings;
  settings.simd = path;
  const render::RayCaster caster(s.data, owned, s.tf, settings);
  return slices ? caster.render(s.camera, {}, render::Slices{}).image : caster.render(s.camera).image;
}

TEST(PacketMarcher, EqualsTheScalarMarcherBitForBit) {
  std::mt19937 rng(34);
  const std::vector<std::string> paths = render::available_marchers();
  ASSERT_EQ(paths.back(), "scalar");
  int visible = 0;
  for (int trial = 0; trial < 24; ++trial)
    for (volume::ScalarType type : {volume::ScalarType::UInt8, volume::ScalarType::Int8, volume::ScalarType::UInt16,
                                    volume::ScalarType::Int16, volume::ScalarType::Float32, volume::ScalarType::UInt32}) {
      if (trial % 4 != static_cast<int>(type) % 4) continue;  // every type, a quarter of the trials each
      const Scene s = random_scene(rng, type);
      const Box3d all = render::whole_volume_box(s.data.grid());
      for (bool slices : {false, true}) {
        const image::Image reference = render_path(s, "scalar", slices, all);
        for (int y = 0; y < reference.height(); ++y)
          for (int x = 0; x < reference.width(); ++x) visible += reference.at(x, y).a > 0.05f;
        for (const std::string& path : paths)
          EXPECT_EQ(image::max_abs_difference(render_path(s, path, slices, all), reference), 0.0f)
              << path << " " << volume::scalar_name(type) << " trial " << trial << (slices ? " slices" : " rays")
              << " ortho " << s.camera.orthographic();
      }
    }
  EXPECT_GT(visible, 1000) << "the scenes must show something";
}

TEST(PacketMarcher, RandomBricksCompositeToTheWholeRenderForRaysAndSlices) {
  std::mt19937 rng(3401);
  for (int trial = 0; trial < 6; ++trial) {
    Scene s = random_scene(rng, trial % 2 ? volume::ScalarType::UInt16 : volume::ScalarType::Float32);
    s.settings.ert_threshold = 1;  // a brick's ray cannot know what the bricks in front gathered
    const volume::Grid& g = s.data.grid();
    const Box3d all = render::whole_volume_box(g);
    std::vector<Box3d> bricks;
    testing::split_in_visibility_order(all, 2 + trial, 0.13 * (trial % 3), g, s.camera, bricks);
    for (const std::string& path : render::available_marchers())
      for (bool slices : {false, true}) {
        const image::Image whole = render_path(s, path, slices, all);
        std::vector<image::Image> parts;
        for (const Box3d& b : bricks) {
          const volume::Volume brick = copy_region(s.data, render::required_region(b, g, s.settings.shade));
          scene::RenderSettings settings = s.settings;
          settings.simd = path;
          const render::RayCaster caster(brick, b, s.tf, settings);
          parts.push_back(slices ? caster.render(s.camera, {}, render::Slices{}).image : caster.render(s.camera).image);
        }
        EXPECT_LE(image::max_abs_difference(testing::composite_in_order(parts), whole), 1e-5f)
            << path << " trial " << trial << (slices ? " slices" : " rays");
      }
  }
}

TEST(RayCaster, ANewTransferFunctionRendersAsAFreshCaster) {
  std::mt19937 rng(35);
  const Scene first = random_scene(rng, volume::ScalarType::UInt8);
  const Scene second = random_scene(rng, volume::ScalarType::UInt8);  // another transfer function
  const Box3d all = render::whole_volume_box(first.data.grid());
  render::RayCaster reused(first.data, all, first.tf, first.settings);
  const image::Image before = reused.render(first.camera).image;
  reused.set_transfer_function(second.tf);
  const image::Image fresh = render::RayCaster(first.data, all, second.tf, first.settings).render(first.camera).image;
  EXPECT_EQ(image::max_abs_difference(reused.render(first.camera).image, fresh), 0.0f);
  EXPECT_GT(image::max_abs_difference(before, fresh), 0.01f) << "the two transfer functions must differ";
}

}  // namespace
}  // namespace scrim
