#include "scrim/scene/presets.hpp"

#include <nlohmann/json.hpp>

#include "scrim/base/error.hpp"
#include "scrim/base/files.hpp"
#include "scrim/base/strings.hpp"

namespace scrim::scene {

namespace {

TransferFunction make(const char* name, ColorSpace space, std::initializer_list<double> rgb_points,
                      std::initializer_list<double> opacity_points = {}) {
  TransferFunction tf;
  tf.name = name;
  tf.color_space = space;
  std::vector<double> c(rgb_points), o(opacity_points);
  for (std::size_t i = 0; i + 3 < c.size(); i += 4) tf.colors.push_back({c[i], {c[i + 1], c[i + 2], c[i + 3]}});
  for (std::size_t i = 0; i + 1 < o.size(); i += 2) tf.opacities.push_back({o[i], o[i + 1]});
  return tf;
}

const std::vector<TransferFunction>& builtins() {
  static const std::vector<TransferFunction> presets = {
      make("Grayscale", ColorSpace::RGB, {0, 0, 0, 0, 1, 1, 1, 1}),
      // Moreland's cool-to-warm diverging map: its two end colours and a neutral middle,
      // interpolated in Msh space.
      make("Cool to Warm", ColorSpace::Diverging,
           {0, 0.231373, 0.298039, 0.752941, 0.5, 0.865003, 0.865003, 0.865003, 1, 0.705882,
            0.0156863, 0.14902}),
      // matplotlib's viridis sampled at 33 points (interpolated in Lab between them).
      make("Viridis (matplotlib)", ColorSpace::Lab,
           {0.0000, 0.267004, 0.004874, 0.329415, 0.03125, 0.277018, 0.050344, 0.375715,
            0.0625, 0.282327, 0.094955, 0.417331, 0.09375, 0.282884, 0.135920, 0.453427,
            0.1250, 0.278826, 0.175490, 0.483397, 0.15625, 0.270595, 0.214069, 0.507052,
            0.1875, 0.258965, 0.251537, 0.524736, 0.21875, 0.244972, 0.287675, 0.537260,
            0.2500, 0.229739, 0.322361, 0.545706, 0.28125, 0.214298, 0.355619, 0.551184,
            0.3125, 0.199430, 0.387607, 0.554642, 0.34375, 0.185556, 0.418570, 0.556753,
            0.3750, 0.172719, 0.448791, 0.557885, 0.40625, 0.160665, 0.478540, 0.558115,
            0.4375, 0.149039, 0.508051, 0.557250, 0.46875, 0.137770, 0.537492, 0.554906,
            0.5000, 0.127568, 0.566949, 0.550556, 0.53125, 0.120565, 0.596422, 0.543611,
            0.5625, 0.120638, 0.625828, 0.533488, 0.59375, 0.132268, 0.655014, 0.519661,
            0.6250, 0.157851, 0.683765, 0.501686, 0.65625, 0.196571, 0.711827, 0.479221,
            0.6875, 0.246070, 0.738910, 0.452024, 0.71875, 0.304148, 0.764704, 0.419943,
            0.7500, 0.369214, 0.788888, 0.382914, 0.78125, 0.440137, 0.811138, 0.340967,
            0.8125, 0.515992, 0.831158, 0.294279, 0.84375, 0.595839, 0.848717, 0.243329,
            0.8750, 0.678489, 0.863742, 0.189503, 0.90625, 0.762373, 0.876424, 0.137064,
            0.9375, 0.845561, 0.887322, 0.099702, 0.96875, 0.926106, 0.897330, 0.104071,
            1.0000, 0.993248, 0.906157, 0.143936}),
      make("Black-Body Radiation", ColorSpace::RGB,
           {0, 0, 0, 0, 0.39, 0.901961, 0, 0, 0.58, 0.901961, 0.901961, 0, 1, 1, 1, 1}),
      // For CT: soft tissue transparent, a flesh tone rising into bone white; opacity picks out
      // the dense part (the shape of ParaView's CT-Bone volume preset, on a unit range).
      make("CT-Bone", ColorSpace::RGB,
           {0, 0, 0, 0, 0.30, 0.73, 0.25, 0.30, 0.45, 0.91, 0.82, 0.55, 1, 1, 1, 1},
           {0, 0, 0.30, 0, 0.45, 0.55, 1, 0.75}),
  };
  return presets;
}

std::vector<double> numbers(const nlohmann::json& j, const char* key, const std::string& source) {
  std::vector<double> v;
  if (!j.contains(key)) return v;
  if (!j[key].is_array()) throw Error(cat("preset ", source, ": \"", key, "\" must be a list of numbers"));
  for (const auto& x : j[key]) {
    // The type, not x.dump(): a deeply nested value would recurse as deep to print.
    if (!x.is_number()) throw Error(cat("preset ", source, ": \"", key, "\" holds a non-number (", x.type_name(), ")"));
    v.push_back(x.get<double>());
  }
  return v;
}

// The string `key` of a preset object, `fallback` when absent; an Error when not a string.
std::string string_field(const nlohmann::json& j, const char* key, const std::string& fallback,
                         const std::string& source) {
  if (!j.contains(key) || j[key].is_null()) return fallback;
  if (!j[key].is_string())
    throw Error(cat("preset ", source, ": \"", key, "\" must be a string, not ", j[key].type_name()));
  return j[key].get<std::string>();
}

}  // namespace

std::vector<std::string> builtin_preset_names() {
  std::vector<std::string> names;
  for (const TransferFunction& tf : builtins()) names.push_back(tf.name);
  return names;
}

std::optional<TransferFunction> builtin_preset(const std::string& name) {
  std::string key = to_lower(trim(name));
  for (const TransferFunction& tf : builtins()) {
    std::string n = to_lower(tf.name);
    // "Viridis" finds "Viridis (matplotlib)".
    if (n == key || n.rfind(key + " (", 0) == 0) return tf;
  }
  return std::nullopt;
}

TransferFunction paraview_preset(const nlohmann::json& j, const std::string& source) {
  if (!j.is_object()) throw Error(cat("preset ", source, " must be a JSON object with \"RGBPoints\""));
  TransferFunction tf;
  tf.name = string_field(j, "Name", source, source);
  std::string space = to_lower(string_field(j, "ColorSpace", "RGB", source));
  if (space == "rgb") tf.color_space = ColorSpace::RGB;
  else if (space == "lab" || space == "cielab") tf.color_space = ColorSpace::Lab;
  else if (space == "hsv") tf.color_space = ColorSpace::HSV;
  else if (space == "diverging") tf.color_space = ColorSpace::Diverging;
  else if (space == "step") tf.color_space = ColorSpace::RGB;  // nodes are duplicated for steps
  else throw Error(cat("preset ", source, ": unknown \"ColorSpace\" '", space, "'; use RGB, Lab, HSV or Diverging"));
  if (j.contains("IndexedColors") && !j.contains("RGBPoints"))
    throw Error(cat("preset ", source, " is a categorical (IndexedColors) map; volume rendering needs ",
                    "a continuous map with \"RGBPoints\""));
  std::vector<double> rgb = numbers(j, "RGBPoints", source);
  if (rgb.size() % 4 != 0)
    throw Error(cat("preset ", source, ": \"RGBPoints\" holds ", rgb.size(), " numbers; it must be ",
                    "groups of 4 (x, r, g, b)"));
  for (std::size_t i = 0; i < rgb.size(); i += 4) tf.colors.push_back({rgb[i], {rgb[i + 1], rgb[i + 2], rgb[i + 3]}});
  std::vector<double> pts = numbers(j, "Points", source);
  if (pts.size() % 4 != 0)
    throw Error(cat("preset ", source, ": \"Points\" holds ", pts.size(), " numbers; it must be ",
                    "groups of 4 (x, opacity, midpoint, sharpness)"));
  for (std::size_t i = 0; i < pts.size(); i += 4) tf.opacities.push_back({pts[i], pts[i + 1], pts[i + 2], pts[i + 3]});
  if (tf.colors.empty())
    throw Error(cat("transfer function ", source, " has no colour points; give at least one ",
                    "(\"RGBPoints\": [x, r, g, b, ...])"));
  return tf;
}

TransferFunction load_paraview_preset(const std::filesystem::path& path, const std::optional<std::string>& name) {
  std::string text = read_text_file(path, "transfer function");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // parse_error says where: "at line 2, column 9"
    throw Error(cat("transfer function '", path.string(), "' is not valid JSON: ", e.what()));
  }
  std::string source = cat("'", path.string(), "'");
  if (j.is_array()) {
    if (j.empty()) throw Error(cat("transfer function ", source, " holds an empty list of presets"));
    std::vector<std::string> names;
    for (const auto& p : j) {
      std::string n = p.is_object() ? string_field(p, "Name", "", cat(source, " (entry ", names.size() + 1, ")")) : std::string();
      names.push_back(n);
      if (!name || to_lower(n) == to_lower(*name)) return paraview_preset(p, cat(source, " (", n, ")"));
    }
    std::string list;
    for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
    throw Error(cat("transfer function ", source, " has no preset named '", *name, "'; it has: ", list));
  }
  if (name && j.is_object()) {
    // One preset, asked for by name: it must be that one.
    const std::string n = string_field(j, "Name", "", source);
    if (to_lower(n) != to_lower(*name))
      throw Error(cat("transfer function ", source, " holds one preset, named '", n, "', not '", *name, "'; give ",
                      path.string(), n.empty() ? "" : ":" + n, " (or the file alone)"));
  }
  return paraview_preset(j, source);
}

}  // namespace scrim::scene
