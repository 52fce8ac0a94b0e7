// Empty-space jumps (the SIMD marcher passes a whole run of a packet's samples in invisible macro
// cells at once): on sparse volumes — a few blobs in empty space, of every voxel type — with
// random perspective and orthographic cameras, steps, brick boxes and ray casting or slices,
// every SIMD path gives the scalar marcher's image bit for bit and classifies exactly the same
// samples, the jumps pass over samples (they happen), and no jump passes a visible sample.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "render_fixtures.hpp"

namespace scrim {
namespace {

using Sparse = testing::MarchScene;

// Three blobs of random size in an otherwise zero field; opacity is zero below a fifth of the
// range, so that most macro cells are invisible and rays cross several of them.
Sparse sparse_scene(std::mt19937& rng, volume::ScalarType type) {
  std::uniform_real_distribution<double> u(0, 1);
  std::uniform_int_distribution<int> size(40, 72);
  const Vec3i dims{size(rng), size(rng), size(rng)};
  volume::Grid grid{dims, {0.6 + u(rng), 0.6 + u(rng), 0.6 + u(rng)}, {0, 0, 0}};
  volume::Volume v(grid, type, grid.index_box());
  double cx[3], cy[3], cz[3], radius[3];
  for (int b = 0; b < 3; ++b) {
    cx[b] = dims.x * u(rng), cy[b] = dims.y * u(rng), cz[b] = dims.z * u(rng);
    radius[b] = 3 + 6 * u(rng);
  }
  volume::dispatch(type, [&](auto t) {
    using T = decltype(t);
    T* out = v.data<T>();
    const double peak = std::is_floating_point_v<T> ? 1.0 : (sizeof(T) == 1 ? 120.0 : 30000.0);
    for (int64_t z = 0; z < dims.z; ++z)
      for (int64_t y = 0; y < dims.y; ++y)
        for (int64_t x = 0; x < dims.x; ++x) {
          double f = 0;
          for (int b = 0; b < 3; ++b) {
            const double d2 = ((x - cx[b]) * (x - cx[b]) + (y - cy[b]) * (y - cy[b]) + (z - cz[b]) * (z - cz[b])) /
                              (radius[b] * radius[b]);
            f = std::max(f, std::exp(-d2));
          }
          out[(z * dims.y + y) * dims.x + x] = static_cast<T>(std::round(f * peak * 100) / 100);
        }
  });
  const volume::ValueRange r = v.range();
  scene::TransferFunctionSpec spec;
  spec.preset = "Viridis";
  spec.opacity = "0,0, 0.2,0, 0.6,0.5, 1,0.9";
  Sparse s{std::move(v), scene::make_transfer_function(spec, r.lo, r.hi), {}, {}};
  s.settings.threads = 1;
  s.settings.step = 0.25 + 0.75 * u(rng);
  s.settings.shade = u(rng) < 0.3;
  s.settings.ert_threshold = u(rng) < 0.5 ? 1.0 : 0.95;
  s.camera = scene::Camera::orbit(grid.world_bounds(), 360 * u(rng), 170 * u(rng) - 85, 0.7 + 0.8 * u(rng), {0, 1, 0},
                                  37 + static_cast<int>(20 * u(rng)), 29 + static_cast<int>(20 * u(rng)),
                                  25 + 20 * u(rng), u(rng) < 0.3);
  return s;
}

render::PartialImage render_path(const Sparse& s, const std::string& path, bool slices, const Box3d& owned) {
  scene::RenderSettings settings = s.settings;
  settings.simd = path;
  const render::RayCaster caster(s.data, owned, s.tf, settings);
  return slices ? caster.render(s.camera, {}, render::Slices{}) : caster.render(s.camera);
}

TEST(EmptySpaceJump, EveryPathEqualsTheScalarMarcherAndClassifiesTheSameSamples) {
  const std::vector<std::string> paths = render::available_marchers();
  ASSERT_EQ(paths.back(), "scalar");
  if (paths.size() == 1) GTEST_SKIP() << "no SIMD marcher on this CPU: nothing jumps";
  std::mt19937 rng(4242);
  int64_t jumped = 0, shown = 0;
  for (int trial = 0; trial < 24; ++trial) {
    const volume::ScalarType types[] = {volume::ScalarType::Float32, volume::ScalarType::UInt8,
                                        volume::ScalarType::Int16, volume::ScalarType::UInt16};
    const Sparse s = sparse_scene(rng, types[trial % 4]);
    const Box3d all = render::whole_volume_box(s.data.grid());
    // Half the trials own only part of the grid: jumps must stop at the brick's box too.
    std::uniform_real_distribution<double> u(0, 1);
    Box3d owned = all;
    if (trial % 2) owned.lo.x += (all.hi.x - all.lo.x) * 0.3 * u(rng), owned.hi.y -= (all.hi.y - all.lo.y) * 0.3 * u(rng);
    for (bool slices : {false, true}) {
      const render::PartialImage reference = render_path(s, "scalar", slices, owned);
      EXPECT_EQ(reference.stats.samples_jumped, 0) << "the scalar marcher looks at every sample";
      shown += reference.stats.samples;
      for (const std::string& path : paths) {
        if (path == "scalar") continue;
        const render::PartialImage simd = render_path(s, path, slices, owned);
        const std::string where = path + " trial " + std::to_string(trial) + (slices ? " slices" : " rays");
        EXPECT_EQ(image::max_abs_difference(simd.image, reference.image), 0.0f) << where;
        EXPECT_EQ(simd.stats.samples, reference.stats.samples) << where << ": a jump passed a visible sample";
        EXPECT_EQ(simd.stats.samples + simd.stats.samples_skipped,
                  reference.stats.samples + reference.stats.samples_skipped)
            << where << ": every lattice sample is classified or skipped once";
        EXPECT_LE(simd.stats.samples_jumped, simd.stats.samples_skipped) << where;
        jumped += simd.stats.samples_jumped;
      }
    }
  }
  EXPECT_GT(shown, 10000) << "the scenes must show something";
  EXPECT_GT(jumped, 100000) << "the scenes must have empty space to jump across";
}

}  // namespace
}  // namespace scrim
