// Transfer functions evaluate as ParaView's do: piecewise opacity with midpoint and sharpness
// (vtkPiecewiseFunction), colours interpolated in RGB, Lab, HSV or Moreland's diverging space,
// clamped outside their nodes; presets load from built-ins and ParaView JSON, and bad ones are
// refused with a message.
#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <nlohmann/json.hpp>

#include "scrim/base/error.hpp"
#include "scrim/scene/presets.hpp"
#include "scrim/scene/transfer_function.hpp"
#include "test_support.hpp"

namespace scrim {
namespace {

using ::testing::HasSubstr;

scene::TransferFunction two_nodes(double midpoint, double sharpness) {
  scene::TransferFunction tf;
  tf.colors = {{0, {0, 0, 0}}, {10, {1, 1, 1}}};
  tf.opacities = {{0, 0.2, midpoint, sharpness}, {10, 0.8}};
  return tf;
}

std::string error_of(auto&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(Opacity, SharpnessZeroMidpointHalfIsLinear) {
  scene::TransferFunction tf = two_nodes(0.5, 0);
  for (double x = 0; x <= 10; x += 0.5) EXPECT_NEAR(tf.opacity(x), 0.2 + 0.06 * x, 1e-12);
}

TEST(Opacity, MidpointIsWhereTheValueIsHalfway) {
  for (double mid : {0.1, 0.25, 0.7})
    for (double sharp : {0.0, 0.3, 0.8}) {
      scene::TransferFunction tf = two_nodes(mid, sharp);
      EXPECT_NEAR(tf.opacity(10 * mid), 0.5, 1e-9) << "midpoint " << mid << " sharpness " << sharp;
      EXPECT_NEAR(tf.opacity(0), 0.2, 1e-12);
      EXPECT_NEAR(tf.opacity(10), 0.8, 1e-12);
    }
}

TEST(Opacity, SharpnessOneIsAStepAtTheMidpoint) {
  scene::TransferFunction tf = two_nodes(0.3, 1.0);
  EXPECT_EQ(tf.opacity(2.9), 0.2);
  EXPECT_EQ(tf.opacity(3.1), 0.8);
}

TEST(Opacity, SharperCurvesStayMonotoneAndInsideTheNodeValues) {
  scene::TransferFunction tf = two_nodes(0.5, 0.6);
  double last = 0;
  for (double x = 0; x <= 10; x += 0.01) {
    double v = tf.opacity(x);
    EXPECT_GE(v, 0.2);
    EXPECT_LE(v, 0.8);
    EXPECT_GE(v, last - 1e-12);
    last = v;
  }
  // Sharper than linear: below the line before the midpoint.
  EXPECT_LT(tf.opacity(2.5), 0.2 + 0.06 * 2.5);
}

TEST(TransferFunction, ClampsOutsideItsNodes) {
  scene::TransferFunction tf = two_nodes(0.5, 0);
  EXPECT_EQ(tf.opacity(-5), 0.2);
  EXPECT_EQ(tf.opacity(50), 0.8);
  EXPECT_EQ(tf.color(-1).r, 0);
  EXPECT_EQ(tf.color(11).g, 1);
}

TEST(TransferFunction, RescaleMapsTheNodeSpan) {
  scene::TransferFunction tf = two_nodes(0.5, 0).rescaled(100, 200);
  EXPECT_EQ(tf.lo(), 100);
  EXPECT_EQ(tf.hi(), 200);
  EXPECT_NEAR(tf.opacity(150), 0.5, 1e-12);
}

TEST(ColorSpace, RgbIsLinear) {
  scene::Rgb c = scene::interpolate({0, 0.2, 1}, {1, 0.6, 0}, 0.25, scene::ColorSpace::RGB);
  EXPECT_NEAR(c.r, 0.25, 1e-12);
  EXPECT_NEAR(c.g, 0.3, 1e-12);
  EXPECT_NEAR(c.b, 0.75, 1e-12);
}

TEST(ColorSpace, LabRoundTripsAndKnowsWhite) {
  scene::Lab white = scene::rgb_to_lab({1, 1, 1});
  EXPECT_NEAR(white.L, 100, 0.1);
  EXPECT_NEAR(white.a, 0, 0.5);
  EXPECT_NEAR(white.b, 0, 0.5);
  for (scene::Rgb c : {scene::Rgb{0.2, 0.5, 0.9}, scene::Rgb{0.9, 0.1, 0.3}, scene::Rgb{0.01, 0.02, 0.03}}) {
    scene::Rgb back = scene::lab_to_rgb(scene::rgb_to_lab(c));
    EXPECT_NEAR(back.r, c.r, 2e-3);
    EXPECT_NEAR(back.g, c.g, 2e-3);
    EXPECT_NEAR(back.b, c.b, 2e-3);
  }
}

TEST(ColorSpace, DivergingPutsWhiteBetweenDistinctSaturatedColours) {
  scene::Rgb blue{0.231373, 0.298039, 0.752941}, red{0.705882, 0.0156863, 0.14902};
  scene::Rgb mid = scene::interpolate(blue, red, 0.5, scene::ColorSpace::Diverging);
  EXPECT_GT(mid.r, 0.8);
  EXPECT_NEAR(mid.r, mid.g, 0.05);
  EXPECT_NEAR(mid.g, mid.b, 0.05);
  scene::Rgb end = scene::interpolate(blue, red, 0.0, scene::ColorSpace::Diverging);
  EXPECT_NEAR(end.b, blue.b, 2e-3);
}

TEST(ColorSpace, HsvTakesTheShorterWayRoundTheHueCircle) {
  scene::Rgb mid = scene::interpolate({1, 0, 0}, {0, 0, 1}, 0.5, scene::ColorSpace::HSV);
  EXPECT_NEAR(mid.r, 1, 1e-9);  // magenta, not green
  EXPECT_NEAR(mid.g, 0, 1e-9);
  EXPECT_NEAR(mid.b, 1, 1e-9);
}

TEST(OpacitySpec, ParsesEveryForm) {
  auto ramp = scene::parse_opacity_spec("ramp");
  ASSERT_EQ(ramp.size(), 2u);
  EXPECT_EQ(ramp[1].opacity, 1);
  auto part = scene::parse_opacity_spec("ramp:0.2,0.6");
  ASSERT_EQ(part.size(), 4u);
  EXPECT_EQ(part[1].x, 0.2);
  EXPECT_EQ(part[2].x, 0.6);
  auto flat = scene::parse_opacity_spec("flat:0.3");
  EXPECT_EQ(flat[0].opacity, 0.3);
  auto pairs = scene::parse_opacity_spec("0,0, 0.5,0.1, 1,0.9");
  ASSERT_EQ(pairs.size(), 3u);
  EXPECT_EQ(pairs[2].opacity, 0.9);
  EXPECT_THAT(error_of([] { scene::parse_opacity_spec("0,0,1"); }), HasSubstr("pairs"));
  EXPECT_THAT(error_of([] { scene::parse_opacity_spec("flat:2"); }), HasSubstr("[0, 1]"));
  EXPECT_THAT(error_of([] { scene::parse_opacity_spec("ramp:0.8,0.2"); }), HasSubstr("A < B"));
}

TEST(Presets, BuiltInsExistAndAreValid) {
  for (const char* name : {"Grayscale", "Cool to Warm", "Viridis (matplotlib)", "Black-Body Radiation", "CT-Bone"}) {
    auto tf = scene::builtin_preset(name);
    ASSERT_TRUE(tf.has_value()) << name;
    EXPECT_EQ(tf->lo(), 0);
    EXPECT_EQ(tf->hi(), 1);
    if (!tf->opacities.empty()) tf->validate(name);
  }
  EXPECT_TRUE(scene::builtin_preset("viridis").has_value());
  EXPECT_FALSE(scene::builtin_preset("no such map").has_value());
  // Viridis starts dark purple and ends yellow, as matplotlib's does.
  auto v = scene::builtin_preset("Viridis");
  EXPECT_NEAR(v->color(0).b, 0.329415, 1e-6);
  EXPECT_NEAR(v->color(1).r, 0.993248, 1e-6);
}

TEST(Presets, ReadsParaViewJson) {
  testing::TempDir dir;
  testing::write_file(dir / "maps.json", R"([
    {"Name": "first", "ColorSpace": "RGB", "RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1]},
    {"Name": "Hot Stuff", "ColorSpace": "Lab", "RGBPoints": [-5, 1, 0, 0, 5, 1, 1, 0],
     "Points": [-5, 0, 0.5, 0, 5, 0.75, 0.5, 0]}])");
  scene::TransferFunction tf = scene::load_paraview_preset(dir / "maps.json", std::string("hot stuff"));
  EXPECT_EQ(tf.name, "Hot Stuff");
  EXPECT_EQ(tf.color_space, scene::ColorSpace::Lab);
  ASSERT_EQ(tf.colors.size(), 2u);
  EXPECT_EQ(tf.colors[0].x, -5);
  ASSERT_EQ(tf.opacities.size(), 2u);
  EXPECT_EQ(tf.opacities[1].opacity, 0.75);
  EXPECT_EQ(scene::load_paraview_preset(dir / "maps.json", std::nullopt).name, "first");
  EXPECT_THAT(error_of([&] { scene::load_paraview_preset(dir / "maps.json", std::string("nope")); }),
              HasSubstr("has: first, Hot Stuff"));
}

TEST(Presets, RefusesBadParaViewJson) {
  using nlohmann::json;
  EXPECT_THAT(error_of([] { scene::paraview_preset(json::parse(R"({"RGBPoints": [0, 1, 1]})"), "x"); }),
              HasSubstr("groups of 4"));
  EXPECT_THAT(error_of([] { scene::paraview_preset(json::parse(R"({"RGBPoints": []})"), "x"); }),
              HasSubstr("no colour points"));
  EXPECT_THAT(error_of([] { scene::paraview_preset(json::parse(R"({"RGBPoints": [0, "a", 1, 1]})"), "x"); }),
              HasSubstr("non-number"));
  EXPECT_THAT(error_of([] { scene::paraview_preset(json::parse(R"({"IndexedColors": [1, 0, 0]})"), "x"); }),
              HasSubstr("categorical"));
  EXPECT_THAT(error_of([] { scene::paraview_preset(json::parse(R"({"ColorSpace": "CMYK", "RGBPoints": [0,0,0,0]})"), "x"); }),
              HasSubstr("ColorSpace"));
  testing::TempDir dir;
  testing::write_file(dir / "broken.json", "{ not json");
  EXPECT_THAT(error_of([&] { scene::load_paraview_preset(dir / "broken.json", std::nullopt); }),
              HasSubstr("not valid JSON"));
}

TEST(TransferFunction, ValidateNamesEmptyAndOutOfOrderNodes) {
  scene::TransferFunction empty;
  EXPECT_THAT(error_of([&] { empty.validate("t"); }), HasSubstr("no colour points"));
  scene::TransferFunction tf = two_nodes(0.5, 0);
  tf.opacities.clear();
  EXPECT_THAT(error_of([&] { tf.validate("t"); }), HasSubstr("no opacity points"));
  tf = two_nodes(0.5, 0);
  std::swap(tf.colors[0], tf.colors[1]);
  EXPECT_THAT(error_of([&] { tf.validate("t"); }), HasSubstr("increasing x order"));
  tf = two_nodes(0.5, 0);
  tf.opacities[0].opacity = 1.5;
  EXPECT_THAT(error_of([&] { tf.validate("t"); }), HasSubstr("[0, 1]"));
}

}  // namespace
}  // namespace scrim
