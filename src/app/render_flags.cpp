#include "render_flags.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <array>
#include <cmath>

#include "cli_values.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/strings.hpp"

namespace scrim::app {

bool RenderFlags::given(const std::string& name) const { return opts.at(name)->count() > 0; }

void add_render_options(CLI::App& app, RenderFlags& flags) {
  RenderFlags* f = &flags;
  CLI::App* cmd = &app;
  auto& o = f->opts;
  auto add = [&](const std::string& name, auto& var, const std::string& help) {
    CLI::Option* opt = cmd->add_option(name, var, help);
    std::string key = name.substr(0, name.find(','));
    if (key.rfind("--", 0) != 0 && name.find(",--") != std::string::npos) key = name.substr(name.find(",--") + 1);
    o[key] = opt;
    return opt;
  };
  add("volume", f->volume,
      "Volume: FILE.nrrd, FILE.nhdr, FILE.vti[:ARRAY], FILE.h5[:/DATASET], FILE.raw[.gz] (with --dims/--type) or synthetic:box|sphere|"
      "marschner-lobb|combustion[:N|:XxYxZ]; none renders the built-in default scene");
  add("--scene", f->scene_file, "Scene JSON file; flags given here override it");
  cmd->add_flag("--print-scene", f->print_scene, "Print the effective scene as JSON and exit");
  add("-o,--output", f->output, "Output image: .png (8-bit) or .npy (float32 H×W×4 premultiplied RGBA)")
      ->capture_default_str();
  add("--timings", f->timings, "Write load/render/write seconds, rays and samples as JSON");
  add("--trace", f->trace, "Write a per-rank timeline of every phase (Chrome trace JSON: open in Perfetto)");

  add("--dims", f->dims, "Raw volume size X,Y,Z");
  add("--type", f->type, "Raw voxel type: uint8 int8 uint16 int16 uint32 int32 float32 float64");
  add("--endian", f->endian, "Raw byte order: little (default) or big");
  add("--spacing", f->spacing, "Raw voxel spacing sx,sy,sz (default 1,1,1)");
  add("--header-skip", f->header_skip, "Bytes to skip at the start of a raw file (default 0)");
  add("--nan-value", f->nan_value, "Value that NaN/Inf voxels are replaced with (default 0)");

  add("--size", f->size, "Image size WxH (default 512x512)");
  add("--width", f->width, "Image width");
  add("--height", f->height, "Image height");
  add("--azimuth", f->azimuth, "Orbit camera: degrees about the up axis (default 30)");
  add("--elevation", f->elevation, "Orbit camera: degrees above the horizontal (default 20)");
  add("--zoom", f->zoom, "Orbit camera: magnification, 1 frames the volume's bounding sphere");
  add("--eye", f->eye, "Explicit camera position x,y,z (world)");
  add("--at", f->at, "Look-at point x,y,z (default the volume centre)");
  add("--up", f->up, "Up vector x,y,z (default 0,1,0)");
  add("--fov", f->fov, "Vertical field of view in degrees (perspective, default 30)");
  cmd->add_flag("--ortho", f->ortho, "Orthographic projection");
  cmd->add_flag("--perspective", f->perspective, "Perspective projection (the default)");
  add("--ortho-height", f->ortho_height, "Orthographic view height in world units (implies --ortho)");

  add("--tf", f->tf, "Transfer function: a built-in preset (see --list-presets) or ParaView preset FILE.json[:NAME]");
  add("--opacity", f->opacity, "Opacity over the range: ramp | ramp:A,B | flat:A | x,a,x,a,... (x in [0,1])");
  add("--range", f->range, "Scalar range lo,hi the transfer function spans (default: the data range)");
  cmd->add_flag("--preset-range", f->preset_range, "Keep a preset file's own scalar values (do not rescale)");
  cmd->add_flag("--list-presets", f->list_presets, "List the built-in transfer-function presets and exit");

  add("--step", f->step, "Sample distance in voxels (default 0.5)");
  add("--ert-threshold", f->ert,
      "Early ray termination opacity (default 0.99; 1 switches it off). Each brick stops its rays on its own opacity, so "
      "a distributed image may differ from the single-process one by up to 1 minus this");
  o["--exact"] = cmd->add_flag("--exact", f->exact,
                               "Early ray termination at 0.99999: a distributed image equals the single-process one "
                               "within 1e-5 (the default 0.99 allows 0.01), at nearly the same speed");
  cmd->add_flag("--no-skip", f->no_skip, "Switch empty-space skipping off (it never changes the image)");
  cmd->add_flag("--skip", f->skip, "Switch empty-space skipping on (the default)");
  cmd->add_flag("--shade", f->shade, "Blinn-Phong headlight shading from gradients");
  cmd->add_flag("--no-shade", f->no_shade, "No shading (the default)");
  add("--ambient", f->ambient, "Shading: ambient coefficient (default 0.1)");
  add("--diffuse", f->diffuse, "Shading: diffuse coefficient (default 0.7)");
  add("--specular", f->specular, "Shading: specular coefficient (default 0.2)");
  add("--specular-power", f->specular_power, "Shading: specular exponent (default 10)");
  add("--opacity-unit", f->opacity_unit, "Opacity unit distance in world units (default: the smallest spacing)");
  add("--threads", f->threads, "OpenMP threads (default: all)");
  add("--simd", f->simd, "Ray marcher: auto (default: the widest this build has), avx512, avx2 or scalar");
  add("--background", f->background, "Background colour r,g,b in [0,1] for PNG (default 0,0,0)");
  cmd->add_flag("--transparent", f->transparent, "PNG with alpha instead of a background");

  add("--compositor", f->compositor, "Compositing algorithm under mpirun (--list-compositors)")->capture_default_str();
  const std::size_t before = cmd->get_options().size();
  f->compositing.add_to(*cmd);
  const std::vector<CLI::Option*> all = cmd->get_options();
  f->compositing_options.assign(all.begin() + static_cast<std::ptrdiff_t>(before), all.end());
  cmd->add_flag("--list-compositors", f->list_compositors, "List the compositing algorithms and exit");
  add("--renderer", f->renderer,
      "ray: ray casting; slice: view-aligned slices (what --dof uses; without it, the same image within sampling); "
      "gl: ray casting on the GPU (GLSL compute shader, headless EGL)")
      ->check(CLI::IsMember({"ray", "slice", "gl"}))
      ->capture_default_str();
  o["--dof"] = cmd->add_flag("--dof", f->dof, "Depth of field, slice-based (Schott et al., ch. 3); focus with --focus-*");
  add("--aperture", f->aperture,
      "Lens diameter in world units (default with --dof: the largest circle of confusion is 1/40 of the image height)");
  add("--focus-depth", f->focus_depth, "Focal plane at this view depth (distance from the eye along the view)");
  add("--focus-point", f->focus_point, "Focus on this world point x,y,z");
  add("--focus-pixel", f->focus_pixel,
      "Focus on the feature under pixel X,Y: the depth where its ray reaches 0.5 accumulated opacity");
  add("--dof-reference", f->dof_reference,
      "Thin-lens reference instead: N ray-cast lens samples over the aperture, averaged");
  o["--flip"] = cmd->add_flag("--flip", f->flip,
                "Turn the camera 180 degrees about the volume centre so that the focused feature comes to the front");
  add("--dof-slab-blur", f->dof_slab_blur,
      "Slices whose blur σ differ by at most this (pixels) are blurred as one slab; 0: every slice alone "
      "(default: 0.25 per 512 pixels of image height)");
}


void apply_flags(const RenderFlags& f, scene::Scene& s) {
  // A file option given an empty name (an unset shell variable) would be dropped without a word.
  for (const char* option : {"volume", "--scene", "--timings", "--trace", "--tf"})
    if (f.opts.count(option) && f.given(option) && f.opts.at(option)->results().back().empty())
      throw Error(cat(option == std::string("volume") ? "the volume" : option, " is given an empty name; give a file",
                      option == std::string("volume") ? " (or leave it out for the built-in scene)" : ""));
  if (!f.volume.empty()) {
    s.volume.path = f.volume;
    s.volume.time.clear();  // a scene's step was of its own volume
  }
  if (f.given("--dims")) s.volume.dims = parse_dims(f.dims);
  if (f.given("--type")) s.volume.type = f.type;
  if (f.given("--endian")) s.volume.endian = f.endian;
  if (f.given("--spacing")) s.volume.spacing = parse_vec3(f.spacing, "--spacing");
  if (f.given("--header-skip")) {
    const long long skip = parse_integer(f.header_skip, "--header-skip");
    if (skip < 0) throw Error(cat("--header-skip ", skip, " must not be negative"));
    s.volume.header_skip = skip;
  }
  if (f.given("--nan-value")) s.volume.nan_value = f.nan_value;

  if (f.given("--size")) std::tie(s.width, s.height) = parse_size(f.size, "--size");
  if (f.given("--width")) s.width = f.width;
  if (f.given("--height")) s.height = f.height;
  scene::CameraSpec& c = s.camera;
  if (f.given("--azimuth") || f.given("--elevation") || f.given("--zoom")) c.eye.reset();
  if (f.given("--azimuth")) c.azimuth = f.azimuth;
  if (f.given("--elevation")) c.elevation = f.elevation;
  if (f.given("--zoom")) c.zoom = f.zoom;
  if (f.given("--eye")) c.eye = parse_vec3(f.eye, "--eye");
  if (f.given("--at")) c.at = parse_vec3(f.at, "--at");
  if (f.given("--up")) c.up = parse_vec3(f.up, "--up");
  if (f.given("--fov")) c.fov = f.fov;
  if (f.ortho) c.orthographic = true;
  if (f.perspective) c.orthographic = false;
  if (f.given("--ortho-height")) {
    c.ortho_height = f.ortho_height;
    c.orthographic = true;
  }

  scene::TransferFunctionSpec& t = s.transfer_function;
  if (f.given("--tf")) {
    t.preset = f.tf;
    t.inline_function.reset();
  }
  if (f.given("--opacity")) t.opacity = f.opacity;
  if (f.given("--range")) {
    std::vector<double> r = parse_doubles(f.range, 2, "--range");
    t.range = std::make_pair(r[0], r[1]);
  }
  if (f.series_range && !t.range) t.range = f.series_range;  // a time series: its range over the steps
  if (f.preset_range) t.preset_range = true;

  scene::RenderSettings& r = s.render;
  if (f.given("--step")) r.step = f.step;
  if (f.exact && f.given("--ert-threshold"))
    throw Error("give --exact (early ray termination at 0.999995) or --ert-threshold, not both");
  if (f.given("--ert-threshold")) r.ert_threshold = f.ert;
  if (f.exact) r.ert_threshold = scene::kExactErtThreshold;
  if (f.no_skip) r.empty_space_skipping = false;
  if (f.skip) r.empty_space_skipping = true;
  if (f.shade) r.shade = true;
  if (f.no_shade) r.shade = false;
  if (f.given("--ambient")) r.lighting.ambient = f.ambient;
  if (f.given("--diffuse")) r.lighting.diffuse = f.diffuse;
  if (f.given("--specular")) r.lighting.specular = f.specular;
  if (f.given("--specular-power")) r.lighting.specular_power = f.specular_power;
  if (f.given("--threads")) r.threads = f.threads;
  if (f.given("--simd")) r.simd = f.simd;
  if (f.given("--opacity-unit")) r.opacity_unit_distance = f.opacity_unit;
  if (f.given("--background")) {
    Vec3d b = parse_vec3(f.background, "--background");
    s.background = {b.x, b.y, b.z};
  }
  if (f.transparent) s.transparent = true;
  if (f.given("--renderer")) s.renderer = f.renderer;

  scene::DepthOfFieldSpec& d = s.depth_of_field;
  if (f.dof) {
    d.slices = true;
    d.reference_samples.reset();
  }
  if (f.given("--dof-reference")) {
    d.reference_samples = f.dof_reference;
    if (!f.dof) d.slices = false;
  }
  if (f.dof_implied && !d.any()) d.slices = true;
  if (f.given("--aperture")) d.aperture = f.aperture;
  // One way to focus: a --focus-* flag replaces the scene's.
  const int focus_flags = f.given("--focus-depth") + f.given("--focus-point") + f.given("--focus-pixel");
  if (focus_flags > 1) throw Error("give one of --focus-depth, --focus-point and --focus-pixel, not several");
  if (focus_flags == 1) {
    d.focus_depth.reset();
    d.focus_point.reset();
    d.focus_pixel.reset();
  }
  if (f.given("--focus-depth")) d.focus_depth = f.focus_depth;
  if (f.given("--focus-point")) d.focus_point = parse_vec3(f.focus_point, "--focus-point");
  if (f.given("--focus-pixel")) {
    const std::vector<double> v = parse_doubles(f.focus_pixel, 2, "--focus-pixel");
    d.focus_pixel = std::array<double, 2>{v[0], v[1]};
  }
  if (f.flip) d.flip = true;
  if (f.given("--dof-slab-blur")) d.slab_blur = f.dof_slab_blur;

  if (f.given("--compositor")) s.compositing.compositor = f.compositor;
  for (const CLI::Option* opt : f.compositing_options) {
    if (opt->count() == 0) continue;
    const std::string key = opt->get_name().substr(2);  // "--radix" → "radix"
    s.compositing.options[key] = opt->get_expected_max() == 0 ? "true" : opt->results().back();
  }
}

CompositeFlags compositing_flags(const scene::CompositingSpec& spec, CLI::App& parser) {
  CompositeFlags flags;
  flags.add_to(parser);
  std::vector<std::string> args;
  for (const auto& [key, value] : spec.options) {
    const CLI::Option* opt = key == "help" ? nullptr : parser.get_option_no_throw("--" + key);
    if (!opt) {
      std::string known;
      for (const CLI::Option* o : parser.get_options())
        if (o->get_name().rfind("--", 0) == 0 && o->get_name() != "--help")
          known += (known.empty() ? "" : ", ") + o->get_name().substr(2);
      throw Error(cat("compositing option \"", key, "\" is not an option of scrim render; the compositing options are ",
                      known));
    }
    if (opt->get_expected_max() == 0) {
      if (value != "true" && value != "false")
        throw Error(cat("compositing option \"", key, "\" is a flag: give true or false, not '", value, "'"));
      if (value == "true") args.push_back("--" + key);
    } else {
      if (value.empty()) throw Error(cat("--", key, " is given an empty value; give one, or leave the option out"));
      args.push_back("--" + key);
      args.push_back(value);
    }
  }
  std::reverse(args.begin(), args.end());  // CLI11 takes a vector of arguments last first
  try {
    parser.parse(args);
  } catch (const CLI::ParseError& e) {
    throw Error(cat("compositing options: ", e.what()));
  }
  return flags;
}

}  // namespace scrim::app
