#include "camera_path.hpp"

#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>

#include "scrim/base/error.hpp"
#include "scrim/base/strings.hpp"

namespace scrim::app {

namespace {

constexpr double kDegree = 3.14159265358979323846 / 180;

// `v` turned by `angle` radians about the unit axis `k` (Rodrigues).
Vec3d rotated(const Vec3d& v, const Vec3d& k, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return v * c + cross(k, v) * s + k * (dot(k, v) * (1 - c));
}

double lerp(double a, double b, double u) { return a + (b - a) * u; }
Vec3d lerp(const Vec3d& a, const Vec3d& b, double u) { return a + (b - a) * u; }

Vec3d vec3_of(const nlohmann::json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 3 || !j[0].is_number() || !j[1].is_number() || !j[2].is_number())
    throw Error(cat(where, " must be three numbers [x, y, z]"));
  return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()};
}

}  // namespace

CameraPath CameraPath::orbit(const scene::CameraSpec& start, double degrees, int frames, const Vec3d& centre) {
  if (!std::isfinite(degrees)) throw Error(cat("--orbit ", degrees, " must be a finite angle in degrees"));
  CameraPath p;
  p.frames_ = frames;
  p.degrees_ = degrees;
  p.centre_ = centre;
  p.start_ = start;
  return p;
}

CameraPath CameraPath::from_file(const std::filesystem::path& path, const scene::CameraSpec& start, int frames) {
  std::ifstream in(path);
  if (!in) throw Error(cat("--camera-path ", path.string(), ": cannot read the file"));
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw Error(cat("--camera-path ", path.string(), " is not valid JSON: ", e.what()));
  }
  const std::string file = cat("--camera-path ", path.string());
  if (!j.is_object() || !j.contains("keys") || !j["keys"].is_array() || j["keys"].empty())
    throw Error(cat(file, ": expected {\"keys\": [{\"t\": 0, \"azimuth\": ...}, ...]} with at least one key"));
  for (const auto& [key, value] : j.items())
    if (key != "keys") throw Error(cat(file, ": unknown key '", key, "' (only \"keys\")"));
  CameraPath p;
  p.frames_ = frames;
  p.start_ = start;
  std::optional<bool> explicit_eye;
  for (std::size_t n = 0; n < j["keys"].size(); ++n) {
    const nlohmann::json& k = j["keys"][n];
    const std::string where = cat(file, ": keys[", n, "]");
    if (!k.is_object()) throw Error(cat(where, " must be an object"));
    CameraKey key{0, start};
    for (const auto& [name, value] : k.items()) {
      const std::string at = cat(where, ".", name);
      if (name == "eye" || name == "at" || name == "up") continue;
      if (name != "t" && name != "azimuth" && name != "elevation" && name != "zoom")
        throw Error(cat(where, ": unknown key '", name, "' (t, azimuth, elevation, zoom, eye, at, up)"));
      if (!value.is_number() || !std::isfinite(value.get<double>())) throw Error(cat(at, " must be a finite number"));
    }
    if (!k.contains("t")) throw Error(cat(where, " needs \"t\" (0 for the first frame … 1 for the last)"));
    key.t = k["t"].get<double>();
    if (key.t < 0 || key.t > 1 || (!p.keys_.empty() && key.t <= p.keys_.back().t))
      throw Error(cat(where, ".t ", key.t, " must lie in [0, 1] and grow from key to key"));
    const bool eye = k.contains("eye");
    if ((k.contains("at") || k.contains("up")) && !eye) throw Error(cat(where, ": \"at\" and \"up\" go with \"eye\""));
    if (eye && (k.contains("azimuth") || k.contains("elevation") || k.contains("zoom")))
      throw Error(cat(where, ": give either eye (at, up) or azimuth/elevation/zoom, not both"));
    if (explicit_eye && *explicit_eye != eye)
      throw Error(cat(where, ": every key gives the same kind of camera (all eye, or all azimuth/elevation/zoom)"));
    explicit_eye = eye;
    if (eye) {
      key.camera.eye = vec3_of(k["eye"], cat(where, ".eye"));
      if (k.contains("at")) key.camera.at = vec3_of(k["at"], cat(where, ".at"));
      if (k.contains("up")) key.camera.up = vec3_of(k["up"], cat(where, ".up"));
    } else {
      key.camera.eye.reset();
      key.camera.at.reset();
      if (k.contains("azimuth")) key.camera.azimuth = k["azimuth"].get<double>();
      if (k.contains("elevation")) key.camera.elevation = k["elevation"].get<double>();
      if (k.contains("zoom")) key.camera.zoom = k["zoom"].get<double>();
    }
    p.keys_.push_back(key);
  }
  if (explicit_eye && *explicit_eye)
    for (const CameraKey& k : p.keys_)
      if (k.camera.at.has_value() != p.keys_.front().camera.at.has_value())
        throw Error(cat(file, ": give \"at\" in every key or in none"));
  return p;
}

scene::CameraSpec CameraPath::at(int i) const {
  if (degrees_) {
    scene::CameraSpec c = start_;
    const double turn = *degrees_ * i / frames_;
    if (c.eye) {
      // An explicit eye turns about its look-at point.
      const Vec3d centre = c.at ? *c.at : centre_;
      const Vec3d axis = c.up * (1 / length(c.up));
      c.eye = centre + rotated(*c.eye - centre, axis, turn * kDegree);
    } else {
      c.azimuth += turn;
    }
    return c;
  }
  const double t = frames_ > 1 ? static_cast<double>(i) / (frames_ - 1) : 0;
  if (t <= keys_.front().t) return keys_.front().camera;
  if (t >= keys_.back().t) return keys_.back().camera;
  std::size_t n = 1;
  while (keys_[n].t < t) ++n;
  const CameraKey &a = keys_[n - 1], &b = keys_[n];
  const double u = (t - a.t) / (b.t - a.t);
  scene::CameraSpec c = a.camera;
  if (a.camera.eye) {
    c.eye = lerp(*a.camera.eye, *b.camera.eye, u);
    if (a.camera.at) c.at = lerp(*a.camera.at, *b.camera.at, u);
    c.up = lerp(a.camera.up, b.camera.up, u);
  } else {
    c.azimuth = lerp(a.camera.azimuth, b.camera.azimuth, u);
    c.elevation = lerp(a.camera.elevation, b.camera.elevation, u);
    c.zoom = lerp(a.camera.zoom, b.camera.zoom, u);
  }
  return c;
}

}  // namespace scrim::app
