// synthetic:NAME[:N | :XxYxZ] parses to the documented grid (or a clear error), and each generator produces its documented field: Marschner-Lobb's formula, the 70 % box, the 1 − r/R sphere, and a combustion plume with empty lower corners and its mass high up.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <string>
#include <vector>

#include "scrim/base/error.hpp"
#include "scrim/volume/synthetic.hpp"
#include "scrim/volume/volume_source.hpp"
#include "volume_test_helpers.hpp"

namespace {

using scrim::Vec3d;
using scrim::Vec3i;
using scrim::testing::error_of;
using scrim::testing::HasText;
using scrim::volume::open_volume;
using scrim::volume::ScalarType;
using scrim::volume::SyntheticKind;
using scrim::volume::Volume;

// Normalised position of voxel index i on an axis of n samples.
double unit(int64_t i, int64_t n) { return n > 1 ? static_cast<double>(i) / static_cast<double>(n - 1) : 0.0; }

// ---------------------------------------------------------------------------------------------
// Parsing.

TEST(SyntheticSpec, EveryNameOpensAsFloat32WithUnitSpacing) {
  std::vector<std::string> names = scrim::volume::synthetic_names();
  std::vector<std::string> expected = {"box", "sphere", "marschner-lobb", "combustion"};
  std::sort(names.begin(), names.end());
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(names, expected);
  for (const std::string& name : expected) {
    auto src = open_volume("synthetic:" + name);
    EXPECT_EQ(src->info().format, "synthetic") << name;
    EXPECT_EQ(src->info().name, "synthetic:" + name);
    EXPECT_EQ(src->info().type, ScalarType::Float32) << name;
    EXPECT_EQ(src->info().grid.spacing, (Vec3d{1, 1, 1})) << name;
    EXPECT_EQ(src->info().grid.origin, (Vec3d{0, 0, 0})) << name;
    EXPECT_GT(src->info().grid.voxel_count(), 0) << name;
    EXPECT_TRUE(src->files().empty());
  }
}

TEST(SyntheticSpec, SizeNGivesACubeAndXxYxZGivesThoseDims) {
  EXPECT_EQ(open_volume("synthetic:box:10")->info().grid.dims, (Vec3i{10, 10, 10}));
  EXPECT_EQ(open_volume("synthetic:sphere:7x5x3")->info().grid.dims, (Vec3i{7, 5, 3}));
  EXPECT_EQ(open_volume("synthetic:marschner-lobb:4X6X8")->info().grid.dims, (Vec3i{4, 6, 8}));
  EXPECT_EQ(open_volume("synthetic:box:1")->info().grid.dims, (Vec3i{1, 1, 1}));
  // The combustion volume takes explicit dims as given, too.
  EXPECT_EQ(open_volume("synthetic:combustion:20x30x40")->info().grid.dims, (Vec3i{20, 30, 40}));
  // Names are case-insensitive.
  EXPECT_EQ(open_volume("synthetic:Sphere:9")->info().grid.dims, (Vec3i{9, 9, 9}));
}

TEST(SyntheticSpec, CombustionNKeepsTheOriginalProportionsInY) {
  // The original is 416 × 663 × 416.
  EXPECT_EQ(open_volume("synthetic:combustion:416")->info().grid.dims, (Vec3i{416, 663, 416}));
  EXPECT_EQ(open_volume("synthetic:combustion:208")->info().grid.dims, (Vec3i{208, 332, 208}));  // 331.5
  EXPECT_EQ(open_volume("synthetic:combustion:100")->info().grid.dims, (Vec3i{100, 159, 100}));  // 159.4
  EXPECT_EQ(open_volume("synthetic:combustion:64")->info().grid.dims, (Vec3i{64, 102, 64}));     // 102.0
  Vec3i d = open_volume("synthetic:combustion")->info().grid.dims;
  EXPECT_EQ(d.x, d.z);
  EXPECT_NEAR(static_cast<double>(d.y), static_cast<double>(d.x) * 663.0 / 416.0, 0.5);
}

TEST(SyntheticSpec, BadNamesAndSizesGiveClearErrors) {
  std::string unknown = error_of([] { open_volume("synthetic:teapot"); });
  EXPECT_PRED_FORMAT2(HasText, unknown, "unknown synthetic volume 'teapot'");
  EXPECT_PRED_FORMAT2(HasText, unknown, "marschner-lobb");
  EXPECT_PRED_FORMAT2(HasText, unknown, "combustion");
  EXPECT_PRED_FORMAT2(HasText, error_of([] { open_volume("synthetic:"); }), "expected synthetic:NAME");
  EXPECT_PRED_FORMAT2(HasText, error_of([] { open_volume("synthetic:box:4:4"); }), "expected synthetic:NAME");
  EXPECT_PRED_FORMAT2(HasText, error_of([] { open_volume("synthetic:box:0"); }), "zero or negative");
  EXPECT_PRED_FORMAT2(HasText, error_of([] { open_volume("synthetic:box:-8"); }), "zero or negative");
  EXPECT_PRED_FORMAT2(HasText, error_of([] { open_volume("synthetic:box:4x0x4"); }), "zero or negative");
  EXPECT_PRED_FORMAT2(HasText, error_of([] { open_volume("synthetic:box:big"); }), "'big' is not an integer");
  EXPECT_PRED_FORMAT2(HasText, error_of([] { open_volume("synthetic:box:4x4"); }), "must be N or XxYxZ");
  EXPECT_PRED_FORMAT2(HasText, error_of([] { open_volume("synthetic:box:4x4x4x4"); }), "must be N or XxYxZ");
  EXPECT_PRED_FORMAT2(HasText, error_of([] { open_volume("synthetic:box:2.5"); }), "not an integer");
}

// ---------------------------------------------------------------------------------------------
// The fields.

// Marschner & Lobb 1994, eq. 1 with f_M = 6, α = 0.25, on [−1, 1]³.
double marschner_lobb_formula(double x, double y, double z) {
  const double pi = std::numbers::pi;
  double r = std::sqrt(x * x + y * y);
  double rho_r = std::cos(2 * pi * 6 * std::cos(pi * r / 2));
  return (1 - std::sin(pi * z / 2) + 0.25 * (1 + rho_r)) / (2 * (1 + 0.25));
}

TEST(SyntheticField, MarschnerLobbMatchesItsFormula) {
  const Vec3i d{41, 37, 33};
  Volume v = open_volume("synthetic:marschner-lobb:41x37x33")->read();
  double lo = 1e9, hi = -1e9;
  for (int64_t k = 0; k < d.z; ++k)
    for (int64_t j = 0; j < d.y; ++j)
      for (int64_t i = 0; i < d.x; ++i) {
        double x = -1 + 2 * unit(i, d.x), y = -1 + 2 * unit(j, d.y), z = -1 + 2 * unit(k, d.z);
        double expected = marschner_lobb_formula(x, y, z);
        double got = v.value(i, j, k);
        ASSERT_NEAR(got, expected, 1e-6) << i << "," << j << "," << k;
        lo = std::min(lo, got);
        hi = std::max(hi, got);
      }
  EXPECT_GE(lo, -1e-6);
  EXPECT_LE(hi, 1 + 1e-6);
  // Known points: at (0, 0, 0) ρ = (1 + 0.25·(1 + cos 12π)) / 2.5 = 0.6; at z = 1, r = 0: 0.2.
  EXPECT_NEAR(v.value(20, 18, 16), 0.6, 1e-6);
  EXPECT_NEAR(v.value(20, 18, 32), 0.2, 1e-6);
}

TEST(SyntheticField, BoxIsOneInTheMiddleSeventyPercentAndZeroOutside) {
  const int64_t n = 41;  // u = i / 40: the box spans u ∈ [0.15, 0.85], i ∈ [6, 34]
  Volume v = open_volume("synthetic:box:41")->read();
  int64_t ones = 0;
  for (int64_t k = 0; k < n; ++k)
    for (int64_t j = 0; j < n; ++j)
      for (int64_t i = 0; i < n; ++i) {
        double value = v.value(i, j, k);
        ASSERT_TRUE(value == 0 || value == 1) << value;
        ones += value == 1;
        auto clearly_in = [](int64_t a) { return a >= 7 && a <= 33; };     // u in [0.175, 0.825]
        auto clearly_out = [](int64_t a) { return a <= 5 || a >= 35; };    // u ≤ 0.125 or ≥ 0.875
        if (clearly_in(i) && clearly_in(j) && clearly_in(k)) {
          EXPECT_EQ(value, 1) << i << "," << j << "," << k;
        }
        if (clearly_out(i) || clearly_out(j) || clearly_out(k)) {
          EXPECT_EQ(value, 0) << i << "," << j << "," << k;
        }
      }
  // Between 27³ (clearly inside) and 29³ (including the boundary samples).
  EXPECT_GE(ones, 27 * 27 * 27);
  EXPECT_LE(ones, 29 * 29 * 29);
  // On a fine grid the filled fraction approaches 0.7³.
  Volume fine = open_volume("synthetic:box:200")->read();
  double sum = 0;
  const float* p = fine.data<float>();
  for (int64_t i = 0; i < fine.voxel_count(); ++i) sum += p[i];
  EXPECT_NEAR(sum / static_cast<double>(fine.voxel_count()), 0.343, 0.01);
}

TEST(SyntheticField, SphereIsOneAtTheCentreAndZeroAtTheFaces) {
  const int64_t n = 33, c = 16;
  Volume v = open_volume("synthetic:sphere:33")->read();
  EXPECT_FLOAT_EQ(static_cast<float>(v.value(c, c, c)), 1.0f);
  // Face centres and corners.
  for (Vec3i p : {Vec3i{0, c, c}, Vec3i{n - 1, c, c}, Vec3i{c, 0, c}, Vec3i{c, n - 1, c}, Vec3i{c, c, 0},
                  Vec3i{c, c, n - 1}, Vec3i{0, 0, 0}, Vec3i{n - 1, n - 1, n - 1}, Vec3i{0, n - 1, 0}})
    EXPECT_NEAR(v.value(p.x, p.y, p.z), 0.0, 1e-6) << p;
  // Halfway to a face: 1 − (0.25 / 0.5) = 0.5; falling monotonically from the centre.
  EXPECT_NEAR(v.value(c + 8, c, c), 0.5, 1e-6);
  EXPECT_NEAR(v.value(c, c - 8, c), 0.5, 1e-6);
  for (int64_t i = c; i + 1 < n; ++i) EXPECT_GT(v.value(i, c, c), v.value(i + 1, c, c)) << i;
  // Every value in [0, 1].
  auto r = v.range();
  EXPECT_GE(r.lo, 0);
  EXPECT_LE(r.hi, 1);
}

TEST(SyntheticField, SyntheticValueGivesEachFieldAtANormalisedPosition) {
  using scrim::volume::synthetic_value;
  EXPECT_FLOAT_EQ(synthetic_value(SyntheticKind::Sphere, {0.5, 0.5, 0.5}), 1.0f);
  EXPECT_NEAR(synthetic_value(SyntheticKind::Sphere, {0.5, 0.75, 0.5}), 0.5, 1e-6);
  EXPECT_NEAR(synthetic_value(SyntheticKind::Sphere, {1.0, 0.5, 0.5}), 0.0, 1e-6);
  EXPECT_EQ(synthetic_value(SyntheticKind::Box, {0.5, 0.5, 0.5}), 1.0f);
  EXPECT_EQ(synthetic_value(SyntheticKind::Box, {0.2, 0.8, 0.3}), 1.0f);
  EXPECT_EQ(synthetic_value(SyntheticKind::Box, {0.05, 0.5, 0.5}), 0.0f);
  EXPECT_EQ(synthetic_value(SyntheticKind::Box, {0.5, 0.5, 0.9}), 0.0f);
  for (Vec3d u : {Vec3d{0.5, 0.5, 0.5}, Vec3d{0.1, 0.7, 0.3}, Vec3d{1, 0, 1}, Vec3d{0.25, 0.9, 0.6}})
    EXPECT_NEAR(synthetic_value(SyntheticKind::MarschnerLobb, u),
                marschner_lobb_formula(2 * u.x - 1, 2 * u.y - 1, 2 * u.z - 1), 1e-6)
        << u;
  // Combustion: empty at a bottom corner, bright-ish on the axis under the ceiling.
  EXPECT_EQ(synthetic_value(SyntheticKind::Combustion, {0.02, 0.02, 0.02}), 0.0f);
  EXPECT_GT(synthetic_value(SyntheticKind::Combustion, {0.5, 0.85, 0.5}), 0.1f);
}

TEST(SyntheticField, CombustionHasEmptyLowerCornersAndItsMassHighUp) {
  Volume v = open_volume("synthetic:combustion:64")->read();
  const Vec3i d = v.grid().dims;  // 64 × 102 × 64, y up
  ASSERT_EQ(d, (Vec3i{64, 102, 64}));
  auto r = v.range();
  EXPECT_GE(r.lo, 0);
  EXPECT_LE(r.hi, 1);
  EXPECT_GT(r.hi, 0.5);  // there is a flame
  // The four lower corners (outer quarter in x and z, lowest fifth in y) are empty.
  double corner_max = 0;
  for (int64_t k = 0; k < d.z; ++k)
    for (int64_t j = 0; j < d.y / 5; ++j)
      for (int64_t i = 0; i < d.x; ++i) {
        bool corner_x = i < d.x / 4 || i >= d.x - d.x / 4, corner_z = k < d.z / 4 || k >= d.z - d.z / 4;
        if (corner_x && corner_z) corner_max = std::max(corner_max, v.value(i, j, k));
      }
  EXPECT_LT(corner_max, 1e-3);
  // Work is uneven: the upper half holds far more non-zero mass than the lower half.
  double lower = 0, upper = 0;
  int64_t lower_nonzero = 0, upper_nonzero = 0;
  for (int64_t k = 0; k < d.z; ++k)
    for (int64_t j = 0; j < d.y; ++j)
      for (int64_t i = 0; i < d.x; ++i) {
        double value = v.value(i, j, k);
        (j < d.y / 2 ? lower : upper) += value;
        (j < d.y / 2 ? lower_nonzero : upper_nonzero) += value > 1e-3;
      }
  EXPECT_GT(lower, 0);  // the tubes and jets are at the bottom
  EXPECT_GT(upper, 2 * lower) << "upper " << upper << " lower " << lower;
  EXPECT_GT(upper_nonzero, lower_nonzero);  // and more occupied voxels, too
  // And the same volume twice: generated deterministically.
  Volume again = open_volume("synthetic:combustion:64")->read();
  EXPECT_EQ(std::memcmp(v.bytes().data(), again.bytes().data(), v.byte_count()), 0);
}

}  // namespace
