// The GLSL ray caster's image equals the CPU ray caster's (same rect, same depth, every channel
// of every pixel within kTolerance) for uint8, int16 and float voxels, anisotropic spacing,
// whole volumes and bricks, perspective and orthographic, shaded and not, with and without early
// termination — on llvmpipe in CI, on a GPU's driver elsewhere. No EGL/OpenGL 4.3 context is a
// failure, not a skip.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "render_fixtures.hpp"
#include "scrim/base/error.hpp"
#include "scrim/render/gl_ray_caster.hpp"
#include "test_support.hpp"

namespace scrim {
namespace {

// Largest |GL − CPU| allowed in any channel (docs/gpu.md). On llvmpipe the GL image is
// bit-identical to the CPU's scalar marcher (0 measured) and differs from its SIMD marchers,
// as they differ from the scalar one, by at most 7.2e-7.
constexpr float kTolerance = 1e-5f;        // against RayCaster as the session runs it
constexpr float kScalarTolerance = 1e-6f;  // against RayCaster's scalar marcher

struct Case {
  const char* volume;
  bool brick;  // render the brick [lo, hi) of the volume's middle instead of the whole
  bool ortho;
  bool shade;
  double ert;
  double azimuth, elevation, zoom;
  friend void PrintTo(const Case& c, std::ostream* os) {
    *os << c.volume << (c.brick ? ", brick" : ", whole") << (c.ortho ? ", ortho" : ", persp")
        << (c.shade ? ", shaded" : "") << ", ert " << c.ert << ", az " << c.azimuth << " el " << c.elevation
        << " zoom " << c.zoom;
  }
};

::testing::AssertionResult gl_available() {
  std::string why;
  if (render::GlRayCaster::available(&why)) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << why;
}

// The first pixel where the images differ by more than `tolerance`, for the failure message.
std::string first_difference(const image::Image& a, const image::Image& b, float tolerance) {
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x) {
      image::Rgba p = a.at(x, y), q = b.at(x, y);
      if (std::fabs(p.r - q.r) > tolerance || std::fabs(p.g - q.g) > tolerance || std::fabs(p.b - q.b) > tolerance ||
          std::fabs(p.a - q.a) > tolerance)
        return cat("pixel (", x, ", ", y, "): GL (", p.r, ", ", p.g, ", ", p.b, ", ", p.a, ") CPU (", q.r, ", ", q.g,
                   ", ", q.b, ", ", q.a, ")");
    }
  return "none";
}

class GlMatchesCpu : public ::testing::TestWithParam<Case> {};

TEST_P(GlMatchesCpu, SameImage) {
  ASSERT_TRUE(gl_available());
  const Case& c = GetParam();
  std::string spec = c.volume[0] == 's' ? std::string(c.volume) : testing::data_path(c.volume).string();
  auto source = volume::open_volume(spec);
  const volume::Grid& grid = source->info().grid;
  Box3d owned = render::whole_volume_box(grid);
  if (c.brick) {
    // An uneven brick off the middle, as a k-d split under MPI gives one rank.
    const Vec3d n = owned.hi;
    owned = Box3d{{std::round(0.2 * n.x), std::round(0.35 * n.y), 0}, {std::round(0.7 * n.x), n.y, std::round(0.6 * n.z)}};
  }
  scene::RenderSettings settings;
  settings.ert_threshold = c.ert;
  settings.shade = c.shade;
  volume::Volume data = source->read_region(render::required_region(owned, grid, settings.shade));
  volume::ValueRange range = source->read().range();
  scene::TransferFunctionSpec tf_spec;
  tf_spec.preset = "Cool to Warm";
  tf_spec.opacity = "0,0, 0.2,0.05, 0.5,0.3, 1,0.6";
  scene::TransferFunction tf = scene::make_transfer_function(tf_spec, range.lo, range.hi);
  scene::Camera camera =
      scene::Camera::orbit(grid.world_bounds(), c.azimuth, c.elevation, c.zoom, {0, 1, 0}, 64, 48, 40, c.ortho);

  // The CPU caster as the session runs it (the widest SIMD marcher), and its scalar marcher, whose
  // operations the shader repeats one for one.
  render::PartialImage cpu = render::RayCaster(data, owned, tf, settings).render(camera);
  scene::RenderSettings scalar_settings = settings;
  scalar_settings.simd = "scalar";
  render::PartialImage scalar = render::RayCaster(data, owned, tf, scalar_settings).render(camera);
  render::GlRayCaster gl_caster(data, owned, tf, settings);
  render::PartialImage gl = gl_caster.render(camera);

  // The GL caster's rect is the brick's projection; the CPU caster's the tight box inside it.
  EXPECT_EQ(gl.image.rect(), render::expected_rect(grid, owned, camera));
  EXPECT_EQ(intersect(cpu.image.rect(), gl.image.rect()), cpu.image.rect());
  EXPECT_EQ(gl.depth, cpu.depth);
  EXPECT_EQ(gl.stats.rays, scalar.stats.rays);
  // The GL caster takes every lattice sample: the CPU's classified ones and its skipped ones.
  EXPECT_EQ(gl.stats.samples, scalar.stats.samples + scalar.stats.samples_skipped);
  EXPECT_EQ(gl.stats.rays_terminated, scalar.stats.rays_terminated);
  float peak = 0;
  for (int y = 0; y < cpu.image.height(); ++y)
    for (int x = 0; x < cpu.image.width(); ++x) peak = std::max(peak, cpu.image.at(x, y).a);
  ASSERT_GT(peak, 0.2f) << "the render shows too little for the comparison to mean anything";
  const float difference = image::max_abs_difference(gl.image, cpu.image);
  const float scalar_difference = image::max_abs_difference(gl.image, scalar.image);
  std::cout << "[ GL       ] " << gl_caster.device() << ": max |GL - CPU| = " << difference
            << ", max |GL - CPU scalar| = " << scalar_difference << " (" << gl.stats.samples << " samples, GL "
            << gl.stats.seconds * 1e3 << " ms, CPU " << cpu.stats.seconds * 1e3 << " ms)\n";
  RecordProperty("max_abs_difference", std::to_string(difference));
  RecordProperty("max_abs_difference_scalar", std::to_string(scalar_difference));
  EXPECT_LE(difference, kTolerance) << "first: " << first_difference(gl.image, cpu.image, kTolerance);
  EXPECT_LE(scalar_difference, kScalarTolerance)
      << "first: " << first_difference(gl.image, scalar.image, kScalarTolerance);
}

INSTANTIATE_TEST_SUITE_P(
    Volumes, GlMatchesCpu,
    ::testing::Values(Case{"neghip/neghip.nhdr", false, false, false, 1, 30, 20, 1.0},
                      Case{"neghip/neghip.nhdr", false, false, true, 0.99, -50, 35, 1.3},
                      Case{"neghip/neghip.nhdr", false, true, true, 1, 120, -25, 1.0},
                      Case{"neghip/neghip.nhdr", true, true, false, 0.99, 200, 10, 1.0},
                      Case{"neghip/neghip.nhdr", true, false, true, 1, 75, -40, 1.0},
                      // The eye inside the volume: rays start at the eye, part of the brick behind it.
                      Case{"neghip/neghip.nhdr", false, false, false, 0.99, 10, 5, 8.0},
                      // int16 voxels converted to float on upload.
                      Case{"headsq/quarter.nhdr", true, false, true, 0.99, 160, 30, 1.0},
                      Case{"synthetic:marschner-lobb:41", false, false, true, 0.99, 45, 45, 1.0},
                      Case{"synthetic:combustion:40", true, true, true, 0.99, 0, 0, 1.0},
                      Case{"synthetic:sphere:33", true, false, false, 1, 160, 30, 1.0}),
    [](const ::testing::TestParamInfo<Case>& p) {
      return "case" + std::to_string(p.index) + (p.param.brick ? "_brick" : "_whole") +
             (p.param.ortho ? "_ortho" : "_persp") + (p.param.shade ? "_shaded" : "");
    });

// The hand-over of ch. 5.2.1: render_resident leaves in the texture buffer exactly the pixels
// render() reads back (same rect, depth and counts), and they are still there, mapped for the
// host, after other GL work; the next render releases them.
TEST(GlRayCaster, ResidentPixelsAreTheRenderedOnes) {
  ASSERT_TRUE(gl_available());
  auto source = volume::open_volume(testing::data_path("neghip/neghip.nhdr").string());
  const volume::Grid& grid = source->info().grid;
  const Box3d owned{{10, 12, 0}, {48, 64, 40}};
  scene::RenderSettings settings;
  settings.shade = true;
  volume::Volume data = source->read_region(render::required_region(owned, grid, settings.shade));
  scene::TransferFunctionSpec tf_spec;
  tf_spec.opacity = "0,0, 0.3,0.1, 1,0.7";
  scene::TransferFunction tf = scene::make_transfer_function(tf_spec, 0, 255);
  scene::Camera camera = scene::Camera::orbit(grid.world_bounds(), 40, 25, 1.1, {0, 1, 0}, 80, 60, 40, false);
  render::GlRayCaster caster(data, owned, tf, settings);
  const render::PartialImage read_back = caster.render(camera);
  const render::GlRayCaster::Resident resident = caster.render_resident(camera);
  ASSERT_FALSE(resident.rect.empty());
  EXPECT_EQ(resident.rect, read_back.image.rect());
  EXPECT_EQ(resident.depth, read_back.depth);
  EXPECT_EQ(resident.stats.rays, read_back.stats.rays);
  EXPECT_EQ(resident.stats.samples, read_back.stats.samples);
  EXPECT_NE(resident.buffer, 0u);
  caster.with_context([] {});  // other GL work between the render and the hand-over
  image::Image mapped(80, 60, resident.rect, image::Image::Uninitialised{});
  caster.with_host_pixels(resident, [&](const float* pixels) {
    ASSERT_NE(pixels, nullptr);
    std::copy_n(pixels, 4 * resident.rect.area(), mapped.floats().data());
  });
  float peak = 0;
  for (int y = resident.rect.y0; y < resident.rect.y1; ++y)
    for (int x = resident.rect.x0; x < resident.rect.x1; ++x) peak = std::max(peak, read_back.image.at(x, y).a);
  ASSERT_GT(peak, 0.2f) << "the render shows too little for the comparison to mean anything";
  EXPECT_EQ(image::max_abs_difference(mapped, read_back.image), 0.0f)
      << "first: " << first_difference(mapped, read_back.image, 0.0f);
}

// Rays that miss the volume (the camera looks away from it) leave the CPU's rect transparent.
TEST(GlRayCaster, RaysThatMissAreTransparent) {
  ASSERT_TRUE(gl_available());
  auto source = volume::open_volume("synthetic:box:17");
  const volume::Grid& grid = source->info().grid;
  volume::Volume data = source->read();
  scene::TransferFunctionSpec tf_spec;
  scene::TransferFunction tf = scene::make_transfer_function(tf_spec, 0, 1);
  scene::RenderSettings settings;
  const Box3d all = render::whole_volume_box(grid);
  scene::Camera camera({8, 8, 40}, {8, 8, 80}, {0, 1, 0}, 64, 48, 30, false, 1);
  render::PartialImage gl = render::GlRayCaster(data, all, tf, settings).render(camera);
  render::PartialImage cpu = render::RayCaster(data, all, tf, settings).render(camera);
  EXPECT_EQ(gl.image.rect(), render::expected_rect(grid, all, camera));
  EXPECT_TRUE(cpu.image.rect().empty());  // nothing to show: the tight rect is empty
  EXPECT_EQ(gl.stats.rays, 0);
  EXPECT_EQ(image::max_abs_difference(gl.image, image::Image(64, 48, Rect{})), 0.0f);
}

// A rank that owns nothing (an empty box, possibly no voxels at all) renders an empty rect.
TEST(GlRayCaster, EmptyBrickHasAnEmptyRect) {
  ASSERT_TRUE(gl_available());
  auto source = volume::open_volume("synthetic:sphere:9");
  const volume::Grid& grid = source->info().grid;
  scene::TransferFunctionSpec tf_spec;
  scene::TransferFunction tf = scene::make_transfer_function(tf_spec, 0, 1);
  scene::Camera camera = scene::Camera::orbit(grid.world_bounds(), 30, 20, 1, {0, 1, 0}, 64, 48, 30, false);
  volume::Volume ghost = source->read_region(render::required_region(Box3d{}, grid, false));
  volume::Volume none(grid, source->info().type, Box3i{});
  for (const volume::Volume* data : {&ghost, &none}) {
    render::PartialImage gl = render::GlRayCaster(*data, Box3d{}, tf, scene::RenderSettings{}).render(camera);
    EXPECT_TRUE(gl.image.rect().empty());
    EXPECT_EQ(gl.stats.rays, 0);
  }
}

}  // namespace
}  // namespace scrim
