#include "scrim/scene/scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <type_traits>

#include <nlohmann/json.hpp>

#include "scrim/base/error.hpp"
#include "scrim/base/files.hpp"
#include "scrim/base/strings.hpp"
#include "scrim/scene/presets.hpp"

namespace scrim::scene {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

// Reads typed fields of one JSON object and rejects keys it was not asked about.
class Fields {
 public:
  Fields(const json& j, std::string where) : j_(j), where_(std::move(where)) {
    if (!j.is_object()) throw Error(cat(where_, " must be a JSON object"));
  }
  ~Fields() noexcept(false) {
    if (std::uncaught_exceptions()) return;
    for (const auto& [key, value] : j_.items())
      if (!seen_.count(key)) {
        std::string known;
        for (const std::string& k : seen_) known += (known.empty() ? "" : ", ") + k;
        throw Error(cat(where_, ": unknown key \"", key, "\"; known keys are ", known));
      }
  }
  bool has(const std::string& key) {
    seen_.insert(key);
    return j_.contains(key) && !j_[key].is_null();
  }
  template <typename T>
  void get(const std::string& key, T& out) {
    if (!has(key)) return;
    out = convert<T>(j_[key], key);
  }
  template <typename T>
  void get(const std::string& key, std::optional<T>& out) {
    if (!has(key)) return;
    T v{};
    get(key, v);
    out = v;
  }
  void get(const std::string& key, Vec3d& out) {
    if (!has(key)) return;
    std::array<double, 3> a{};
    get(key, a);
    out = {a[0], a[1], a[2]};
  }
  void get(const std::string& key, std::optional<Vec3d>& out) {
    if (!has(key)) return;
    Vec3d v;
    get(key, v);
    out = v;
  }
  const json& operator[](const std::string& key) {
    seen_.insert(key);
    return j_[key];
  }

 private:
  template <typename T>
  struct is_std_array : std::false_type {};
  template <typename E, std::size_t N>
  struct is_std_array<std::array<E, N>> : std::true_type {};

  // nlohmann's get<int>() of 1e300 is a float-to-int cast out of range (undefined behaviour),
  // so whole numbers, and lists of them, are checked here; other types go through get<T>().
  template <typename T>
  T convert(const json& v, const std::string& key) const {
    if constexpr (is_std_array<T>::value) {
      T out{};
      if (!v.is_array() || v.size() != out.size())
        throw Error(cat(where_, ": \"", key, "\" must be a list of ", out.size(), " numbers, not ", shown(v)));
      for (std::size_t i = 0; i < out.size(); ++i) out[i] = convert<typename T::value_type>(v[i], key);
      return out;
    } else if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
      using L = std::numeric_limits<T>;
      if (v.is_number_unsigned()) {
        if (v.get<uint64_t>() <= static_cast<uint64_t>(L::max())) return static_cast<T>(v.get<uint64_t>());
      } else if (v.is_number_integer()) {
        const auto i = v.get<int64_t>();
        if (i >= static_cast<int64_t>(L::lowest()) && (i < 0 || static_cast<uint64_t>(i) <= static_cast<uint64_t>(L::max())))
          return static_cast<T>(i);
      } else if (v.is_number_float()) {
        const auto d = v.get<double>();
        if (d == std::floor(d) && d >= static_cast<double>(L::lowest()) && d < static_cast<double>(L::max()) + 1.0)
          return static_cast<T>(d);
      }
      if (!v.is_number()) throw Error(cat(where_, ": \"", key, "\" has the wrong type (", shown(v), ")"));
      throw Error(cat(where_, ": \"", key, "\" must be a whole number from ", +L::lowest(), " to ", +L::max(),
                      ", not ", shown(v)));
    } else {
      try {
        return v.get<T>();
      } catch (const json::exception&) {
        throw Error(cat(where_, ": \"", key, "\" has the wrong type (", shown(v), ")"));
      }
    }
  }

  // A value for a message: short scalars as written, lists and objects by their size (dump()
  // recurses as deep as the value nests).
  static std::string shown(const json& v) {
    if (v.is_array()) return cat("a list of ", v.size());
    if (v.is_object()) return cat("an object of ", v.size(), " keys");
    std::string text = v.dump();
    return text.size() > 60 ? text.substr(0, 57) + "..." : text;
  }

  const json& j_;
  std::string where_;
  std::set<std::string> seen_;
};

json vec(const Vec3d& v) { return json::array({v.x, v.y, v.z}); }


std::string resolve(const std::string& name, const fs::path& base) {
  if (name.empty() || name.rfind("synthetic:", 0) == 0) return name;
  fs::path p(name);
  return p.is_absolute() || base.empty() ? name : (base / p).string();
}

bool looks_like_file(const std::string& preset) {
  std::string lower = to_lower(preset);
  return lower.find(".json") != std::string::npos;
}

}  // namespace

Scene scene_from_json(const json& j, const fs::path& base, const std::string& source) {
  Scene s;
  Fields top(j, cat("scene ", source));
  if (top.has("volume")) {
    const json& v = top["volume"];
    if (v.is_string()) {
      s.volume.path = resolve(v.get<std::string>(), base);
    } else {
      Fields f(v, cat("scene ", source, " \"volume\""));
      f.get("path", s.volume.path);
      s.volume.path = resolve(s.volume.path, base);
      f.get("dims", s.volume.dims);
      f.get("type", s.volume.type);
      f.get("endian", s.volume.endian);
      f.get("spacing", s.volume.spacing);
      f.get("header_skip", s.volume.header_skip);
      f.get("nan_value", s.volume.nan_value);
      if (f.has("time")) {  // a number (time value or index) or its text, as --time takes it
        const json& t = f["time"];
        if (!t.is_number() && !t.is_string())
          throw Error(cat("scene ", source, " \"volume\": \"time\" must be a number or a string (a step's time "
                          "value, else its index)"));
        s.volume.time = t.is_string() ? t.get<std::string>() : t.dump();
      }
    }
  }
  if (top.has("image")) {
    Fields f(top["image"], cat("scene ", source, " \"image\""));
    f.get("width", s.width);
    f.get("height", s.height);
  }
  if (top.has("camera")) {
    Fields f(top["camera"], cat("scene ", source, " \"camera\""));
    CameraSpec& c = s.camera;
    std::string projection = c.orthographic ? "orthographic" : "perspective";
    f.get("projection", projection);
    if (projection != "perspective" && projection != "orthographic")
      throw Error(cat("scene ", source, ": camera \"projection\" must be perspective or orthographic"));
    c.orthographic = projection == "orthographic";
    f.get("fov", c.fov);
    f.get("ortho_height", c.ortho_height);
    f.get("azimuth", c.azimuth);
    f.get("elevation", c.elevation);
    f.get("zoom", c.zoom);
    f.get("eye", c.eye);
    f.get("at", c.at);
    f.get("up", c.up);
  }
  if (top.has("transfer_function")) {
    Fields f(top["transfer_function"], cat("scene ", source, " \"transfer_function\""));
    TransferFunctionSpec& t = s.transfer_function;
    f.get("preset", t.preset);
    if (looks_like_file(t.preset)) t.preset = resolve(t.preset, base);
    f.get("opacity", t.opacity);
    std::optional<std::array<double, 2>> range;
    f.get("range", range);
    if (range) t.range = std::make_pair((*range)[0], (*range)[1]);
    f.get("preset_range", t.preset_range);
    if (f.has("colormap")) t.inline_function = paraview_preset(f["colormap"], cat(source, " colormap"));
  }
  if (top.has("render")) {
    Fields f(top["render"], cat("scene ", source, " \"render\""));
    RenderSettings& r = s.render;
    f.get("step", r.step);
    f.get("ert_threshold", r.ert_threshold);
    f.get("empty_space_skipping", r.empty_space_skipping);
    f.get("shade", r.shade);
    f.get("threads", r.threads);
    f.get("simd", r.simd);
    f.get("opacity_unit_distance", r.opacity_unit_distance);
    f.get("renderer", s.renderer);
    if (f.has("lighting")) {
      Fields l(f["lighting"], cat("scene ", source, " \"render\".\"lighting\""));
      l.get("ambient", r.lighting.ambient);
      l.get("diffuse", r.lighting.diffuse);
      l.get("specular", r.lighting.specular);
      l.get("specular_power", r.lighting.specular_power);
    }
  }
  if (top.has("depth_of_field")) {
    Fields f(top["depth_of_field"], cat("scene ", source, " \"depth_of_field\""));
    DepthOfFieldSpec& d = s.depth_of_field;
    f.get("slices", d.slices);
    f.get("reference_samples", d.reference_samples);
    f.get("aperture", d.aperture);
    f.get("focus_depth", d.focus_depth);
    f.get("focus_point", d.focus_point);
    f.get("focus_pixel", d.focus_pixel);
    f.get("flip", d.flip);
    f.get("slab_blur", d.slab_blur);
  }
  if (top.has("compositing")) {
    Fields f(top["compositing"], cat("scene ", source, " \"compositing\""));
    f.get("compositor", s.compositing.compositor);
    if (f.has("options")) {
      const json& options = f["options"];
      if (!options.is_object())
        throw Error(cat("scene ", source, ": \"compositing\".\"options\" must be an object of option names and values"));
      for (const auto& [key, value] : options.items()) {
        if (!value.is_string() && !value.is_number() && !value.is_boolean())
          throw Error(cat("scene ", source, ": compositing option \"", key, "\" must be a string, a number or true/false"));
        s.compositing.options[key] = value.is_string() ? value.get<std::string>() : value.dump();
      }
    }
  }
  if (top.has("background")) {
    Vec3d bg;
    top.get("background", bg);
    s.background = {bg.x, bg.y, bg.z};
  }
  top.get("transparent", s.transparent);
  return s;
}

Scene load_scene(const fs::path& path) {
  std::string text = read_text_file(path, "scene file");
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for a number like 1e999
    throw Error(cat("scene file '", path.string(), "' is not valid JSON: ", e.what()));
  }
  return scene_from_json(j, path.parent_path(), cat("'", path.string(), "'"));
}

json to_json(const Scene& s) {
  json j;
  json v = {{"path", s.volume.path}};
  if (s.volume.dims) v["dims"] = *s.volume.dims;
  if (!s.volume.type.empty()) v["type"] = s.volume.type;
  if (s.volume.dims) v["endian"] = s.volume.endian;
  if (s.volume.spacing) v["spacing"] = vec(*s.volume.spacing);
  if (s.volume.header_skip) v["header_skip"] = s.volume.header_skip;
  v["nan_value"] = s.volume.nan_value;
  if (!s.volume.time.empty()) v["time"] = s.volume.time;
  j["volume"] = v;
  j["image"] = {{"width", s.width}, {"height", s.height}};
  const CameraSpec& c = s.camera;
  json cam = {{"projection", c.orthographic ? "orthographic" : "perspective"}, {"up", vec(c.up)}};
  if (c.orthographic) {
    if (c.ortho_height) cam["ortho_height"] = *c.ortho_height;
  } else {
    cam["fov"] = c.fov;
  }
  if (c.eye) {
    cam["eye"] = vec(*c.eye);
    if (c.at) cam["at"] = vec(*c.at);
  } else {
    cam["azimuth"] = c.azimuth;
    cam["elevation"] = c.elevation;
    cam["zoom"] = c.zoom;
  }
  j["camera"] = cam;
  const TransferFunctionSpec& t = s.transfer_function;
  json tf = {{"preset", t.preset}, {"preset_range", t.preset_range}};
  if (t.opacity) tf["opacity"] = *t.opacity;
  if (t.range) tf["range"] = {t.range->first, t.range->second};
  if (t.inline_function) {
    const TransferFunction& f = *t.inline_function;
    json rgb = json::array(), pts = json::array();
    for (const ColorNode& n : f.colors) rgb.insert(rgb.end(), {n.x, n.color.r, n.color.g, n.color.b});
    for (const OpacityNode& n : f.opacities) pts.insert(pts.end(), {n.x, n.opacity, n.midpoint, n.sharpness});
    const char* spaces[] = {"RGB", "Lab", "HSV", "Diverging"};
    tf["colormap"] = {{"Name", f.name}, {"ColorSpace", spaces[static_cast<int>(f.color_space)]}, {"RGBPoints", rgb}};
    if (!pts.empty()) tf["colormap"]["Points"] = pts;
  }
  j["transfer_function"] = tf;
  const RenderSettings& r = s.render;
  json render = {{"step", r.step},
                 {"ert_threshold", r.ert_threshold},
                 {"empty_space_skipping", r.empty_space_skipping},
                 {"shade", r.shade},
                 {"threads", r.threads},
                 {"simd", r.simd},
                 {"lighting",
                  {{"ambient", r.lighting.ambient},
                   {"diffuse", r.lighting.diffuse},
                   {"specular", r.lighting.specular},
                   {"specular_power", r.lighting.specular_power}}}};
  if (r.opacity_unit_distance) render["opacity_unit_distance"] = *r.opacity_unit_distance;
  if (!s.renderer.empty()) render["renderer"] = s.renderer;
  j["render"] = render;
  const DepthOfFieldSpec& d = s.depth_of_field;
  if (d.any() || d.aperture || d.focus_depth || d.focus_point || d.focus_pixel || d.flip || d.slab_blur) {
    json dof = {{"slices", d.slices}, {"flip", d.flip}};
    if (d.reference_samples) dof["reference_samples"] = *d.reference_samples;
    if (d.aperture) dof["aperture"] = *d.aperture;
    if (d.focus_depth) dof["focus_depth"] = *d.focus_depth;
    if (d.focus_point) dof["focus_point"] = vec(*d.focus_point);
    if (d.focus_pixel) dof["focus_pixel"] = {(*d.focus_pixel)[0], (*d.focus_pixel)[1]};
    if (d.slab_blur) dof["slab_blur"] = *d.slab_blur;
    j["depth_of_field"] = dof;
  }
  j["compositing"] = {{"compositor", s.compositing.compositor}, {"options", s.compositing.options}};
  j["background"] = {s.background.r, s.background.g, s.background.b};
  j["transparent"] = s.transparent;
  return j;
}

void validate(const Scene& s) {
  if (s.width <= 0 || s.height <= 0 || s.width > 65536 || s.height > 65536)
    throw Error(cat("image size ", s.width, "x", s.height, " must be between 1x1 and 65536x65536"));
  const RenderSettings& r = s.render;
  if (!(r.step > 0) || !std::isfinite(r.step))
    throw Error(cat("--step ", r.step, " must be a positive sample distance (in voxels, e.g. 0.5)"));
  if (r.step < 1e-3)
    throw Error(cat("--step ", r.step, " is too small (more than 1000 samples per voxel); use 0.001 or more"));
  if (!(r.ert_threshold > 0 && r.ert_threshold <= 1))
    throw Error(cat("--ert-threshold ", precise(r.ert_threshold), " must lie in (0, 1]; 1 switches early ray termination off"));
  if (r.threads < 0) throw Error(cat("--threads ", r.threads, " must be 0 (all) or more"));
  if (r.simd != "auto" && r.simd != "avx512" && r.simd != "avx2" && r.simd != "scalar")
    throw Error(cat("--simd '", r.simd, "' must be auto, avx512, avx2 or scalar"));
  if (r.opacity_unit_distance && !(*r.opacity_unit_distance > 0 && std::isfinite(*r.opacity_unit_distance)))
    throw Error(cat("--opacity-unit ", *r.opacity_unit_distance, " must be a positive, finite distance (world units)"));
  const Lighting& l = r.lighting;
  for (double v : {l.ambient, l.diffuse, l.specular})
    if (!(v >= 0) || !std::isfinite(v)) throw Error("lighting coefficients must be non-negative");
  if (!(l.specular_power >= 0) || !std::isfinite(l.specular_power))
    throw Error(cat("--specular-power ", l.specular_power, " must be a non-negative, finite exponent"));
  if (!std::isfinite(s.volume.nan_value))
    throw Error(cat("--nan-value ", s.volume.nan_value, " must be a finite value (what NaN and Inf voxels become)"));
  // A lit sample's colour is c·(ambient + diffuse·n·l) + specular·α: with c ≤ α (premultiplied)
  // it stays at or below α only while the three sum to at most 1.
  if (r.shade && l.ambient + l.diffuse + l.specular > 1 + 1e-9)
    throw Error(cat("--ambient ", l.ambient, " + --diffuse ", l.diffuse, " + --specular ", l.specular, " = ",
                    l.ambient + l.diffuse + l.specular,
                    " exceeds 1: a lit sample would be brighter than its opacity allows (premultiplied colour above "
                    "alpha); choose coefficients that sum to at most 1 (the defaults 0.1, 0.7, 0.2 sum to 1)"));
  if (!s.renderer.empty() && s.renderer != "ray" && s.renderer != "slice" && s.renderer != "gl")
    throw Error(cat("--renderer '", s.renderer, "' must be ray, slice or gl"));
  validate_depth_of_field(s);
  for (double c : {s.background.r, s.background.g, s.background.b})
    if (!(c >= 0 && c <= 1)) throw Error("--background r,g,b values must lie in [0, 1]");
  if (s.transfer_function.range) {
    auto [lo, hi] = *s.transfer_function.range;
    if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi))
      throw Error(cat("--range ", lo, ",", hi, " must be two finite values with lo < hi"));
    if (const std::string why = classification_range_problem(lo, hi); !why.empty())
      throw Error(cat("--range ", lo, ",", hi, ": ", why));
  }
}

std::string classification_range_problem(double lo, double hi) {
  // Samples are interpolated and looked up in float32: the table's scale 4095 / (hi − lo) and
  // every value of the range must be float numbers, and 4,096 entries must be told apart.
  constexpr double kFloatMax = 3.4e38;
  const double magnitude = std::max(std::fabs(lo), std::fabs(hi)), span = hi - lo;
  if (!(magnitude <= kFloatMax))
    return cat("values beyond ±3.4e38 do not fit float32, in which scrim interpolates and classifies samples; "
               "rescale the data or the range");
  if (!(span <= kFloatMax))
    return "the span hi − lo exceeds 3.4e38, more than float32 (in which samples are classified) can hold; "
           "choose a narrower range";
  // The table index v·scale + offset is computed in float32: its rounding, about
  // |v|·scale·2^-24 entries, must stay within 8 of the 4,096.
  if (!(span >= 1e-30) || !(span >= magnitude * 0x1p-15))
    return "the span hi − lo is too narrow for float32 (in which samples are classified) to tell its 4,096 "
           "transfer-function entries apart; choose a wider range";
  return {};
}

void validate_depth_of_field(const Scene& s) {
  const DepthOfFieldSpec& d = s.depth_of_field;
  const int focus = d.focus_depth.has_value() + d.focus_point.has_value() + d.focus_pixel.has_value();
  if (d.slices && d.reference_samples)
    throw Error("give --dof (slice-based depth of field) or --dof-reference N (the thin-lens reference), not both");
  if ((focus > 0 || d.aperture || d.flip) && !d.any())
    throw Error("--aperture, --focus-depth, --focus-point, --focus-pixel and --flip need --dof (or --dof-reference N)");
  if (d.reference_samples && s.renderer == "gl")
    throw Error("--dof-reference ray casts its lens samples on the CPU; it cannot use --renderer gl (drop --renderer)");
  if (d.slices && !s.renderer.empty() && s.renderer != "slice")
    throw Error(cat("--dof renders view-aligned slices; it cannot use --renderer ", s.renderer, " (drop --renderer)"));
  if (d.reference_samples && *d.reference_samples < 1)
    throw Error(cat("--dof-reference ", *d.reference_samples, " must be at least 1 lens sample (e.g. 64)"));
  if (d.reference_samples && *d.reference_samples > kMaxLensSamples)
    throw Error(cat("--dof-reference ", *d.reference_samples, " is more than ", kMaxLensSamples,
                    " lens samples: each is a whole render of the volume (the README's reference takes 64); "
                    "give at most ", kMaxLensSamples));
  if (d.aperture && !(*d.aperture >= 0 && std::isfinite(*d.aperture)))
    throw Error(cat("--aperture ", *d.aperture, " must be a lens diameter ≥ 0 in world units"));
  if (d.slab_blur && !(*d.slab_blur >= 0 && std::isfinite(*d.slab_blur)))
    throw Error(cat("--dof-slab-blur ", *d.slab_blur, " must be ≥ 0 (pixels; 0 blurs after every slice)"));
  if (focus > 1) throw Error("give one of --focus-depth, --focus-point and --focus-pixel, not several");
  if (d.focus_depth && !(*d.focus_depth > 0 && std::isfinite(*d.focus_depth)))
    throw Error(cat("--focus-depth ", *d.focus_depth, " must be a positive distance from the eye"));
  if (d.focus_point)
    for (int a = 0; a < 3; ++a)
      if (!std::isfinite((*d.focus_point)[a]))
        throw Error(cat("--focus-point ", *d.focus_point, " must be a finite world point x,y,z"));
  if (d.focus_pixel) {
    const double x = (*d.focus_pixel)[0], y = (*d.focus_pixel)[1];
    if (!(x >= 0 && x < s.width && y >= 0 && y < s.height) || x != std::floor(x) || y != std::floor(y))
      throw Error(cat("--focus-pixel ", x, ",", y, " must be a pixel X,Y of the ", s.width, "x", s.height,
                      " image (whole numbers, 0 ≤ X < ", s.width, ", 0 ≤ Y < ", s.height, ")"));
  }
}

Camera make_camera(const CameraSpec& c, const Box3d& bounds, int width, int height) {
  if (c.eye) {
    Vec3d at = c.at ? *c.at : (bounds.lo + bounds.hi) * 0.5;
    double h = c.ortho_height ? *c.ortho_height : length(bounds.hi - bounds.lo);
    return Camera(*c.eye, at, c.up, width, height, c.fov, c.orthographic, h);
  }
  Camera cam = Camera::orbit(bounds, c.azimuth, c.elevation, c.zoom, c.up, width, height, c.fov,
                             c.orthographic);
  if (c.orthographic && c.ortho_height)
    cam = Camera(cam.eye(), cam.at(), c.up, width, height, c.fov, true, *c.ortho_height);
  if (c.at) cam = Camera(cam.eye() + (*c.at - cam.at()), *c.at, c.up, width, height, c.fov,
                         c.orthographic, cam.ortho_height());
  return cam;
}

TransferFunction make_transfer_function(const TransferFunctionSpec& spec, double data_lo, double data_hi) {
  TransferFunction tf;
  std::string source;
  if (spec.inline_function) {
    tf = *spec.inline_function;
    source = cat("'", tf.name, "'");
  } else if (auto builtin = builtin_preset(spec.preset)) {
    tf = *builtin;
    source = cat("'", tf.name, "'");
  } else if (looks_like_file(spec.preset)) {
    // FILE.json or FILE.json:NAME
    std::string file = spec.preset;
    std::optional<std::string> name;
    auto pos = to_lower(file).rfind(".json:");
    if (pos != std::string::npos) {
      name = file.substr(pos + 6);
      file = file.substr(0, pos + 5);
    }
    tf = load_paraview_preset(file, name);
    source = cat("'", file, "'");
  } else {
    std::string names;
    for (const std::string& n : builtin_preset_names()) names += (names.empty() ? "" : ", ") + n;
    throw Error(cat("unknown transfer function '", spec.preset, "'; use a built-in preset (", names,
                    ") or a ParaView preset file FILE.json"));
  }
  const double lo0 = tf.lo(), hi0 = tf.hi();
  if (spec.opacity) {
    tf.opacities = parse_opacity_spec(*spec.opacity);
    for (OpacityNode& n : tf.opacities) n.x = lo0 + n.x * (hi0 - lo0);
  } else if (tf.opacities.empty()) {
    tf.opacities = {{lo0, 0}, {hi0, 1}};
  }
  tf.validate(source);
  if (spec.range) return tf.rescaled(spec.range->first, spec.range->second);
  if (spec.preset_range) return tf;
  // A constant volume still gets a usable range, one float32 can classify however large its value.
  if (!(data_hi > data_lo)) data_hi = data_lo + std::max(1.0, std::fabs(data_lo) * 0x1p-10);
  return tf.rescaled(data_lo, data_hi);
}

double corrected_opacity(double a, double step, double unit) {
  if (a >= 1) return 1;
  return 1 - std::pow(1 - a, step / unit);
}

}  // namespace scrim::scene
