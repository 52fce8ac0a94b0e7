// Scene files: JSON holds every setting and round-trips through to_json; unknown keys and wrong
// types are refused by name; relative paths follow the scene file; the transfer function is
// rescaled to the data range unless told otherwise; bad settings are refused with a message.
#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <cmath>

#include <nlohmann/json.hpp>

#include "scrim/base/error.hpp"
#include "scrim/scene/scene.hpp"
#include "test_support.hpp"

namespace scrim {
namespace {

using ::testing::HasSubstr;
using nlohmann::json;

std::string error_of(auto&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

const char* kFull = R"({
  "volume": {"path": "vol.raw", "dims": [10, 20, 30], "type": "uint16", "endian": "big",
             "spacing": [1, 2, 3], "header_skip": 12, "nan_value": -1},
  "image": {"width": 300, "height": 200},
  "camera": {"projection": "orthographic", "ortho_height": 55, "eye": [1, 2, 3], "at": [4, 5, 6], "up": [0, 0, 1]},
  "transfer_function": {"preset": "Viridis", "opacity": "ramp:0.1,0.9", "range": [5, 50], "preset_range": false},
  "render": {"step": 0.25, "ert_threshold": 0.95, "empty_space_skipping": false, "shade": true, "threads": 2,
             "opacity_unit_distance": 2.5,
             "lighting": {"ambient": 0.3, "diffuse": 0.5, "specular": 0.4, "specular_power": 20}},
  "background": [0.1, 0.2, 0.3],
  "transparent": true
})";

TEST(SceneFile, ReadsEveryField) {
  scene::Scene s = scene::scene_from_json(json::parse(kFull), "/data/scenes", "test");
  EXPECT_EQ(s.volume.path, "/data/scenes/vol.raw");
  EXPECT_EQ((*s.volume.dims)[2], 30);
  EXPECT_EQ(s.volume.type, "uint16");
  EXPECT_EQ(s.volume.endian, "big");
  EXPECT_EQ(s.volume.spacing->z, 3);
  EXPECT_EQ(s.volume.header_skip, 12);
  EXPECT_EQ(s.volume.nan_value, -1);
  EXPECT_EQ(s.width, 300);
  EXPECT_TRUE(s.camera.orthographic);
  EXPECT_EQ(*s.camera.ortho_height, 55);
  EXPECT_EQ(s.camera.eye->y, 2);
  EXPECT_EQ(s.camera.up.z, 1);
  EXPECT_EQ(s.transfer_function.preset, "Viridis");
  EXPECT_EQ(s.transfer_function.range->second, 50);
  EXPECT_EQ(s.render.step, 0.25);
  EXPECT_FALSE(s.render.empty_space_skipping);
  EXPECT_TRUE(s.render.shade);
  EXPECT_EQ(s.render.lighting.specular_power, 20);
  EXPECT_EQ(*s.render.opacity_unit_distance, 2.5);
  EXPECT_EQ(s.background.b, 0.3);
  EXPECT_TRUE(s.transparent);
}

TEST(SceneFile, RoundTripsThroughJson) {
  scene::Scene s = scene::scene_from_json(json::parse(kFull), "/data/scenes", "test");
  json once = scene::to_json(s);
  json twice = scene::to_json(scene::scene_from_json(once, "", "again"));
  EXPECT_EQ(once, twice);
  // The orbit form round-trips too.
  scene::Scene orbit;
  orbit.volume.path = "synthetic:sphere";
  orbit.camera.azimuth = 12;
  orbit.camera.elevation = -7;
  orbit.camera.zoom = 1.5;
  json o = scene::to_json(orbit);
  scene::Scene back = scene::scene_from_json(o, "", "orbit");
  EXPECT_EQ(back.camera.azimuth, 12);
  EXPECT_EQ(back.camera.elevation, -7);
  EXPECT_FALSE(back.camera.eye.has_value());
}

TEST(SceneFile, RefusesUnknownKeysAndWrongTypes) {
  EXPECT_THAT(error_of([] { scene::scene_from_json(json::parse(R"({"camara": {}})"), "", "s.json"); }),
              HasSubstr("unknown key \"camara\""));
  EXPECT_THAT(error_of([] { scene::scene_from_json(json::parse(R"({"render": {"stepp": 1}})"), "", "s.json"); }),
              HasSubstr("unknown key \"stepp\""));
  EXPECT_THAT(error_of([] { scene::scene_from_json(json::parse(R"({"image": {"width": "big"}})"), "", "s.json"); }),
              HasSubstr("\"width\" has the wrong type"));
  EXPECT_THAT(error_of([] { scene::scene_from_json(json::parse(R"({"camera": {"projection": "fisheye"}})"), "", "s"); }),
              HasSubstr("perspective or orthographic"));
}

TEST(SceneFile, LoadReportsJsonSyntaxErrors) {
  testing::TempDir dir;
  testing::write_file(dir / "bad.json", "{\"image\": {\"width\": 3,, }");
  EXPECT_THAT(error_of([&] { scene::load_scene(dir / "bad.json"); }), HasSubstr("is not valid JSON"));
  EXPECT_THAT(error_of([&] { scene::load_scene(dir / "missing.json"); }), HasSubstr("cannot open scene file"));
}

TEST(SceneFile, RelativePathsFollowTheSceneFile) {
  testing::TempDir dir;
  std::filesystem::create_directories(dir / "sub");
  testing::write_file(dir / "sub" / "s.json",
                      R"({"volume": "v.nhdr", "transfer_function": {"preset": "maps/tf.json"}})");
  scene::Scene s = scene::load_scene(dir / "sub" / "s.json");
  EXPECT_EQ(s.volume.path, (dir / "sub" / "v.nhdr").string());
  EXPECT_EQ(s.transfer_function.preset, (dir / "sub" / "maps/tf.json").string());
  scene::Scene syn = scene::scene_from_json(json::parse(R"({"volume": "synthetic:box"})"), dir.path(), "s");
  EXPECT_EQ(syn.volume.path, "synthetic:box");
}

TEST(TransferFunctionSpec, RescalesToTheDataRangeByDefault) {
  scene::TransferFunctionSpec spec;
  spec.preset = "Grayscale";
  scene::TransferFunction tf = scene::make_transfer_function(spec, 10, 30);
  EXPECT_EQ(tf.lo(), 10);
  EXPECT_EQ(tf.hi(), 30);
  EXPECT_NEAR(tf.opacity(20), 0.5, 1e-12);  // the default ramp
  spec.range = std::make_pair(0.0, 100.0);
  EXPECT_EQ(scene::make_transfer_function(spec, 10, 30).hi(), 100);
  spec.range.reset();
  spec.opacity = "flat:0.25";
  EXPECT_EQ(scene::make_transfer_function(spec, 10, 30).opacity(12), 0.25);
  // A constant volume still gets a usable range.
  EXPECT_GT(scene::make_transfer_function(spec, 7, 7).hi(), 7);
}

TEST(TransferFunctionSpec, PresetRangeKeepsAFilesOwnValues) {
  testing::TempDir dir;
  testing::write_file(dir / "hu.json", R"({"Name": "HU", "RGBPoints": [-1000, 0, 0, 0, 3000, 1, 1, 1],
                                           "Points": [-1000, 0, 0.5, 0, 3000, 1, 0.5, 0]})");
  scene::TransferFunctionSpec spec;
  spec.preset = (dir / "hu.json").string();
  spec.preset_range = true;
  scene::TransferFunction tf = scene::make_transfer_function(spec, 0, 255);
  EXPECT_EQ(tf.lo(), -1000);
  EXPECT_EQ(tf.hi(), 3000);
  spec.preset_range = false;
  EXPECT_EQ(scene::make_transfer_function(spec, 0, 255).hi(), 255);
  spec.preset = "NoSuchPreset";
  EXPECT_THAT(error_of([&] { scene::make_transfer_function(spec, 0, 1); }), HasSubstr("Cool to Warm"));
}

TEST(Scene, ValidateRefusesBadSettings) {
  auto check = [](auto change, const char* text) {
    scene::Scene s;
    change(s);
    EXPECT_THAT(error_of([&] { scene::validate(s); }), HasSubstr(text));
  };
  check([](scene::Scene& s) { s.render.step = 0; }, "--step");
  check([](scene::Scene& s) { s.render.step = -1; }, "--step");
  check([](scene::Scene& s) { s.render.ert_threshold = 0; }, "--ert-threshold");
  check([](scene::Scene& s) { s.render.ert_threshold = 1.5; }, "--ert-threshold");
  check([](scene::Scene& s) { s.width = 0; }, "image size");
  check([](scene::Scene& s) { s.background = {2, 0, 0}; }, "--background");
  check([](scene::Scene& s) { s.transfer_function.range = std::make_pair(5.0, 5.0); }, "--range");
  check([](scene::Scene& s) { s.render.threads = -2; }, "--threads");
  scene::Scene fine;
  EXPECT_NO_THROW(scene::validate(fine));
}

TEST(Scene, CorrectedOpacityFollowsParaView) {
  EXPECT_NEAR(scene::corrected_opacity(0.5, 1, 1), 0.5, 1e-12);
  EXPECT_NEAR(scene::corrected_opacity(0.5, 2, 1), 0.75, 1e-12);
  EXPECT_NEAR(scene::corrected_opacity(0.5, 0.5, 1), 1 - std::sqrt(0.5), 1e-12);
  EXPECT_EQ(scene::corrected_opacity(1.0, 0.1, 1), 1.0);
}

}  // namespace
}  // namespace scrim
