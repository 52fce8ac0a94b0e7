#include "view_request.hpp"

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "scrim/base/error.hpp"
#include "scrim/base/strings.hpp"
#include "scrim/composite/compositor.hpp"
#include "scrim/scene/presets.hpp"

namespace scrim::app {

namespace {

double number(const nlohmann::json& v, const std::string& key, double lo, double hi) {
  if (!v.is_number() || !std::isfinite(v.get<double>()) || v.get<double>() < lo || v.get<double>() > hi)
    throw Error(cat("'", key, "' must be a number in [", lo, ", ", hi, "]"));
  return v.get<double>();
}

}  // namespace

ViewRequest parse_view_request(const std::string& text, int64_t time_steps) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception&) {
    throw Error("the view request is not valid JSON");
  }
  if (!j.is_object()) throw Error("the view request must be a JSON object");
  ViewRequest r;
  for (const auto& [key, v] : j.items()) {
    if (key == "azimuth") r.azimuth = number(v, key, -1e6, 1e6);
    else if (key == "elevation") r.elevation = number(v, key, -89, 89);
    else if (key == "zoom") r.zoom = number(v, key, 0.05, 50);
    else if (key == "width") r.width = static_cast<int>(number(v, key, 16, kMaxServedSide));
    else if (key == "height") r.height = static_cast<int>(number(v, key, 16, kMaxServedSide));
    else if (key == "interacting") {
      if (!v.is_boolean()) throw Error("'interacting' must be true or false");
      r.interacting = v.get<bool>();
    } else if (key == "preset") {
      const std::vector<std::string> names = scene::builtin_preset_names();
      if (!v.is_string() || std::find(names.begin(), names.end(), v.get<std::string>()) == names.end())
        throw Error("'preset' must name a built-in preset (see /info)");
      r.preset = v.get<std::string>();
    } else if (key == "compositor") {
      bool known = false;
      if (v.is_string())
        for (const composite::CompositorInfo& c : composite::registry()) known |= c.name == v.get<std::string>() && c.ordered;
      if (!known) throw Error("'compositor' must name a compositor (see /info)");
      r.compositor = v.get<std::string>();
    } else if (key == "opacity") {
      if (!v.is_array() || v.size() < 4 || v.size() % 2 || v.size() > 2 * kMaxOpacityPoints)
        throw Error(cat("'opacity' must be [x, a, x, a, ...]: 2 to ", kMaxOpacityPoints, " points"));
      std::vector<double> points;
      for (std::size_t i = 0; i < v.size(); ++i) {
        points.push_back(number(v[i], "opacity", 0, 1));
        if (i % 2 == 0 && i >= 2 && points[i] <= points[i - 2])
          throw Error("'opacity' points must have increasing x");
      }
      r.opacity = points;
    } else if (key == "focus") {
      r.focus_given = true;
      if (v.is_null()) continue;
      if (!v.is_array() || v.size() != 2) throw Error("'focus' must be [x, y] (a pixel) or null");
      r.focus = std::array<double, 2>{number(v[0], "focus", 0, kMaxServedSide), number(v[1], "focus", 0, kMaxServedSide)};
    } else if (key == "time_step") {
      const bool index = v.is_number_integer() && v.get<int64_t>() >= 0;
      if (index && v.get<int64_t>() < time_steps) r.time_step = v.get<int64_t>();
      else if (time_steps == 1)
        throw Error("'time_step' must be 0: the server was started on a single volume, not a time series");
      else
        throw Error(cat("'time_step' must be a step index from 0 to ", time_steps - 1, " (the series has ",
                        time_steps, " steps)"));
    } else {
      throw Error(cat("unknown key '", key, "' in the view request"));
    }
  }
  return r;
}

scene::Scene apply_view_request(const scene::Scene& base, const ViewRequest& r) {
  scene::Scene s = base;
  if (r.azimuth || r.elevation || r.zoom) {
    s.camera.eye.reset();  // the page orbits
    s.camera.at.reset();
  }
  if (r.azimuth) s.camera.azimuth = *r.azimuth;
  if (r.elevation) s.camera.elevation = *r.elevation;
  if (r.zoom) s.camera.zoom = *r.zoom;
  if (r.width) s.width = *r.width;
  if (r.height) s.height = *r.height;
  if (r.preset) {
    s.transfer_function = {};
    s.transfer_function.preset = *r.preset;
    if (base.transfer_function.range) s.transfer_function.range = base.transfer_function.range;
  }
  if (r.opacity) {
    std::string spec;
    for (double x : *r.opacity) spec += (spec.empty() ? "" : ",") + precise(x);
    s.transfer_function.opacity = spec;
  }
  if (r.compositor) s.compositing.compositor = *r.compositor;
  int focus_x = 0, focus_y = 0;
  if (r.focus) {
    focus_x = std::clamp(static_cast<int>(std::lround((*r.focus)[0])), 0, s.width - 1);
    focus_y = std::clamp(static_cast<int>(std::lround((*r.focus)[1])), 0, s.height - 1);
  }
  if (r.interacting) {  // half the size while the user drags
    const int w = std::max(16, s.width / 2), h = std::max(16, s.height / 2);
    focus_x = focus_x * w / s.width;
    focus_y = focus_y * h / s.height;
    s.width = w;
    s.height = h;
  }
  if (r.focus_given) {
    s.depth_of_field = {};
    if (r.focus) {
      s.depth_of_field.slices = true;
      s.depth_of_field.focus_pixel = std::array<double, 2>{double(focus_x), double(focus_y)};
    }
  }
  return s;
}

std::string view_of(const scene::Scene& s) {
  nlohmann::json j = {{"azimuth", s.camera.azimuth}, {"elevation", s.camera.elevation}, {"zoom", s.camera.zoom},
                      {"width", s.width},           {"height", s.height},                {"compositor", s.compositing.compositor}};
  if (auto preset = scene::builtin_preset(s.transfer_function.preset)) j["preset"] = preset->name;
  if (s.depth_of_field.focus_pixel) j["focus"] = {(*s.depth_of_field.focus_pixel)[0], (*s.depth_of_field.focus_pixel)[1]};
  return j.dump();
}

}  // namespace scrim::app
