#include "default_scene.hpp"

#include <nlohmann/json.hpp>

namespace scrim::app {

namespace {

// The dissertation's combustion case (synthetic, so nothing has to be read), lit, seen from
// a three-quarter view.
constexpr const char* kDefaultScene = R"({
  "volume": "synthetic:combustion:160",
  "image": {"width": 640, "height": 800},
  "camera": {"projection": "perspective", "fov": 30, "azimuth": 35, "elevation": 12, "zoom": 1.15},
  "transfer_function": {"preset": "Black-Body Radiation", "opacity": "0,0, 0.12,0, 0.3,0.04, 0.6,0.35, 1,0.8"},
  "render": {"step": 0.5, "shade": true},
  "background": [0.08, 0.09, 0.11]
})";

}  // namespace

scene::Scene default_scene() {
  return scene::scene_from_json(nlohmann::json::parse(kDefaultScene), {}, "(built-in default)");
}

}  // namespace scrim::app
