// The options of `scrim render`, and how they override a scene.
#pragma once

#include <map>
#include <optional>
#include <utility>
#include <string>
#include <vector>

#include "composite_flags.hpp"
#include "scrim/scene/scene.hpp"

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace scrim::app {

struct RenderFlags {
  std::string volume, scene_file, output = "scrim.png", timings, trace;
  bool print_scene = false, list_presets = false, list_compositors = false;
  // Distributed rendering.
  std::string compositor = "radix-k";
  CompositeFlags compositing;
  std::vector<CLI::Option*> compositing_options;  // the options CompositeFlags registered
  // Volume reading.
  std::string dims, type, endian, spacing, header_skip;
  double nan_value = 0;
  // Image and camera.
  std::string size, eye, at, up;
  int width = 0, height = 0;
  double azimuth = 0, elevation = 0, zoom = 1, fov = 30, ortho_height = 1;
  bool ortho = false, perspective = false;
  // Transfer function.
  std::string tf, opacity, range;
  bool preset_range = false;
  // Rendering.
  double step = 0.5, ert = 0.99, opacity_unit = 1;
  bool exact = false;
  bool no_skip = false, skip = false, shade = false, no_shade = false;
  double ambient = 0, diffuse = 0, specular = 0, specular_power = 0;
  int threads = 0;
  std::string simd;
  std::string background;
  bool transparent = false;
  // Slice-based rendering and depth of field (ch. 3).
  std::string renderer = "ray";
  bool dof = false, flip = false;
  double aperture = 0, focus_depth = 0, dof_slab_blur = 0.25;
  std::string focus_point, focus_pixel;
  int dof_reference = 0;
  bool dof_implied = false;  // scrim sweep: depth of field always (slices, unless the thin-lens reference is asked for)

  // A time series' range over its steps (time_movie.cpp), unless --range or the scene gives one.
  std::optional<std::pair<double, double>> series_range;

  std::map<std::string, CLI::Option*> opts;
  bool given(const std::string& name) const;  // whether the option was on the command line
};

// Registers the options of `scrim render` on `cmd`, bound to `flags`.
void add_render_options(CLI::App& cmd, RenderFlags& flags);

// The flags given on the command line override the scene field by field.
void apply_flags(const RenderFlags& flags, scene::Scene& scene);

// The compositing flags a scene asks for: its options read by the command line's own parser (the
// scene's values, with the command line's applied over them by apply_flags). `parser` must
// outlive the flags' use of it (CompositeFlags keeps pointers into it).
CompositeFlags compositing_flags(const scene::CompositingSpec& spec, CLI::App& parser);

}  // namespace scrim::app
