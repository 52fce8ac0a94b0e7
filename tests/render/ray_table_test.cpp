// A ray table (the rays of a camera set up once, for the ~30 slabs of a depth-of-field frame)
// renders every slab exactly as setting each ray up in the slab does: for every marcher, voxel
// type, perspective and orthographic camera, odd image sizes, partial bricks, slabs of random
// thickness (screen rects anywhere inside the table's), and hidden pixels.
#include <gtest/gtest.h>

#include <random>

#include "render_fixtures.hpp"

namespace scrim {
namespace {

testing::MarchScene random_scene(std::mt19937& rng, volume::ScalarType type) {
  std::uniform_real_distribution<double> u(0, 1);
  std::uniform_int_distribution<int> size(17, 40);
  const Vec3i dims{size(rng), size(rng), size(rng)};
  volume::Grid grid{dims, {0.7 + u(rng), 0.7 + u(rng), 0.7 + u(rng)}, {0, 0, 0}};
  volume::Volume v(grid, type, grid.index_box());
  volume::dispatch(type, [&](auto t) {
    using T = decltype(t);
    const double peak = std::is_floating_point_v<T> ? 1.0 : (sizeof(T) == 1 ? 120.0 : 30000.0);
    T* out = v.data<T>();
    for (int64_t i = 0; i < v.voxel_count(); ++i) out[i] = static_cast<T>(std::round(peak * u(rng) * 100) / 100);
  });
  const volume::ValueRange r = v.range();
  scene::TransferFunctionSpec spec;
  spec.preset = "Viridis";
  spec.opacity = "0,0, 0.3,0.05, 1,0.4";
  testing::MarchScene s{std::move(v), scene::make_transfer_function(spec, r.lo, r.hi), {}, {}};
  s.settings.threads = 2;
  s.settings.step = 0.3 + 0.7 * u(rng);
  s.settings.shade = u(rng) < 0.3;
  s.camera = scene::Camera::orbit(grid.world_bounds(), 360 * u(rng), 170 * u(rng) - 85, 0.6 + 0.9 * u(rng), {0, 1, 0},
                                  31 + static_cast<int>(30 * u(rng)), 27 + static_cast<int>(30 * u(rng)),
                                  25 + 20 * u(rng), u(rng) < 0.3);
  return s;
}

TEST(RayTable, EverySlabRendersAsWithoutTheTableBitForBit) {
  std::mt19937 rng(7001);
  std::uniform_real_distribution<double> u(0, 1);
  int slabs = 0;
  for (int trial = 0; trial < 16; ++trial) {
    const volume::ScalarType types[] = {volume::ScalarType::Float32, volume::ScalarType::UInt8,
                                        volume::ScalarType::Int16, volume::ScalarType::UInt16};
    const testing::MarchScene s = random_scene(rng, types[trial % 4]);
    const volume::Grid& grid = s.data.grid();
    Box3d owned = render::whole_volume_box(grid);
    if (trial % 2) owned.lo.y += (owned.hi.y - owned.lo.y) * 0.4 * u(rng), owned.hi.z -= (owned.hi.z - owned.lo.z) * 0.3 * u(rng);
    const int w = s.camera.width(), h = s.camera.height();
    std::vector<uint8_t> hidden(static_cast<std::size_t>(w) * h);
    for (uint8_t& m : hidden) m = u(rng) < 0.2;
    for (const std::string& path : render::available_marchers()) {
      scene::RenderSettings settings = s.settings;
      settings.simd = path;
      const render::RayCaster caster(s.data, owned, s.tf, settings);
      const render::RayTable table = caster.ray_table(s.camera, true);
      ASSERT_EQ(table.rays.size(), static_cast<std::size_t>(table.rect.area()));
      // The volume's planes in 3 to 7 slabs of random thickness.
      const auto [near, far] = s.camera.depth_range(Box3d{grid.world(owned.lo), grid.world(owned.hi)});
      const render::Slices all = render::slices_between(near, far, caster.step_world());
      int64_t start = all.first;
      while (start < all.last) {
        const int64_t end = std::min(all.last, start + 1 + static_cast<int64_t>(u(rng) * (all.last - all.first) / 3));
        const render::Slices slab{start, end};
        const uint8_t* mask = u(rng) < 0.5 ? hidden.data() : nullptr;
        const render::PartialImage with = caster.render(s.camera, {}, slab, mask, &table);
        const render::PartialImage without = caster.render(s.camera, {}, slab, mask, nullptr);
        const std::string where = path + " trial " + std::to_string(trial) + " planes " + std::to_string(start) + "–" +
                                  std::to_string(end);
        ASSERT_EQ(with.image.rect(), without.image.rect()) << where;
        EXPECT_EQ(image::max_abs_difference(with.image, without.image), 0.0f) << where;
        EXPECT_EQ(with.stats.samples, without.stats.samples) << where;
        EXPECT_EQ(with.stats.rays, without.stats.rays) << where;
        EXPECT_EQ(with.row_active, without.row_active) << where;
        ++slabs;
        start = end;
      }
    }
  }
  EXPECT_GT(slabs, 100);
}

}  // namespace
}  // namespace scrim
