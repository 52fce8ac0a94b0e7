// Every ray marcher this build has (AVX-512, AVX2, scalar) renders the same image, bit for bit,
// for every voxel type, with and without shading, empty-space skipping and early termination;
// and bricks composite to the whole render on each of them.
#include <gtest/gtest.h>

#include <cmath>

#include "render_fixtures.hpp"
#include "scrim/volume/synthetic.hpp"

namespace scrim {
namespace {

// The Marschner-Lobb field stored as `type`, scaled to fill a good part of the type's range.
volume::Volume field_as(volume::ScalarType type, Vec3i dims) {
  volume::Grid grid{dims, {1, 1.5, 0.8}, {0, 0, 0}};
  volume::Volume v(grid, type, grid.index_box());
  volume::dispatch(type, [&](auto t) {
    using T = decltype(t);
    T* out = v.data<T>();
    double scale = std::is_floating_point_v<T> ? 1.0 : (std::is_signed_v<T> ? 100.0 : 200.0);
    double bias = std::is_signed_v<T> && !std::is_floating_point_v<T> ? -50.0 : 0.0;
    for (int64_t k = 0; k < dims.z; ++k)
      for (int64_t j = 0; j < dims.y; ++j)
        for (int64_t i = 0; i < dims.x; ++i) {
          Vec3d u{double(i) / (dims.x - 1), double(j) / (dims.y - 1), double(k) / (dims.z - 1)};
          double value = volume::synthetic_value(volume::SyntheticKind::MarschnerLobb, u) * scale + bias;
          // Integer types: large values for the 32-bit ones, so that uint32's top bit is used.
          if constexpr (sizeof(T) == 4 && !std::is_floating_point_v<T>) value = value * (std::is_signed_v<T> ? 1e7 : 2e7);
          out[(k * dims.y + j) * dims.x + i] = static_cast<T>(std::round(value * 1000) / 1000);
        }
  });
  return v;
}

image::Image render_on(const volume::Volume& data, const std::string& simd, bool shade, bool skip, double ert,
                       const Box3d& owned) {
  volume::ValueRange r = data.range();
  scene::TransferFunctionSpec spec;
  spec.preset = "Cool to Warm";
  spec.opacity = "0,0, 0.35,0, 0.6,0.3, 1,0.9";
  scene::TransferFunction tf = scene::make_transfer_function(spec, r.lo, r.hi);
  scene::RenderSettings settings;
  settings.simd = simd;
  settings.shade = shade;
  settings.empty_space_skipping = skip;
  settings.ert_threshold = ert;
  settings.threads = 1;
  const volume::Grid& g = data.grid();
  scene::Camera camera = scene::Camera::orbit(g.world_bounds(), 25, 30, 1.2, {0, 1, 0}, 61, 47, 35, false);
  return render::RayCaster(data, owned, tf, settings).render(camera).image;
}

TEST(Marchers, AllPathsRenderTheSameImage) {
  const std::vector<std::string> paths = render::available_marchers();
  ASSERT_EQ(paths.back(), "scalar");
  for (volume::ScalarType type :
       {volume::ScalarType::UInt8, volume::ScalarType::Int8, volume::ScalarType::UInt16, volume::ScalarType::Int16,
        volume::ScalarType::UInt32, volume::ScalarType::Int32, volume::ScalarType::Float32,
        volume::ScalarType::Float64}) {
    volume::Volume data = field_as(type, {37, 29, 41});
    Box3d all = render::whole_volume_box(data.grid());
    for (bool shade : {false, true})
      for (bool skip : {false, true})
        for (double ert : {1.0, 0.9}) {
          image::Image reference = render_on(data, "scalar", shade, skip, ert, all);
          float peak = 0;
          for (int y = 0; y < reference.height(); ++y)
            for (int x = 0; x < reference.width(); ++x) peak = std::max(peak, reference.at(x, y).a);
          ASSERT_GT(peak, 0.3f) << volume::scalar_name(type);
          for (const std::string& path : paths)
            EXPECT_EQ(image::max_abs_difference(render_on(data, path, shade, skip, ert, all), reference), 0.0f)
                << path << " " << volume::scalar_name(type) << " shade " << shade << " skip " << skip << " ert " << ert;
        }
  }
}

TEST(Marchers, BricksCompositeOnEveryPath) {
  volume::Volume data = field_as(volume::ScalarType::UInt16, {33, 30, 27});
  const volume::Grid& g = data.grid();
  Box3d all = render::whole_volume_box(g);
  scene::Camera camera = scene::Camera::orbit(g.world_bounds(), 25, 30, 1.2, {0, 1, 0}, 61, 47, 35, false);
  std::vector<Box3d> bricks;
  testing::split_in_visibility_order(all, 5, 0.1, g, camera, bricks);
  for (const std::string& path : render::available_marchers()) {
    image::Image whole = render_on(data, path, true, true, 1, all);
    std::vector<image::Image> parts;
    for (const Box3d& b : bricks) parts.push_back(render_on(data, path, true, true, 1, b));
    EXPECT_LE(image::max_abs_difference(testing::composite_in_order(parts), whole), 1e-5f) << path;
  }
}

TEST(Marchers, UnknownPathIsRefused) {
  volume::Volume data = field_as(volume::ScalarType::UInt8, {9, 9, 9});
  try {
    render_on(data, "sse9", false, false, 1, render::whole_volume_box(data.grid()));
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--simd sse9"), std::string::npos);
  }
}

}  // namespace
}  // namespace scrim
