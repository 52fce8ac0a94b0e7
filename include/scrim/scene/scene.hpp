// Scene: everything a render needs besides the voxels — which volume, image size, camera,
// transfer function, render settings — as one value that a JSON scene file holds and the
// command line overrides field by field. --print-scene writes it back as JSON.
#pragma once

#include <array>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <utility>

#include <nlohmann/json_fwd.hpp>

#include "scrim/base/box.hpp"
#include "scrim/scene/camera.hpp"
#include "scrim/scene/transfer_function.hpp"

namespace scrim::scene {

// Which volume, and how to read a headerless raw file. Plain fields: the volume part turns
// them into a reader.
struct VolumeSpec {
  std::string path;  // a file or synthetic:NAME[:N]
  std::optional<std::array<int64_t, 3>> dims;
  std::string type;  // voxel type of raw files
  std::string endian = "little";
  std::optional<Vec3d> spacing;
  int64_t header_skip = 0;
  double nan_value = 0;  // what NaN/Inf voxels are replaced with
  std::string time;       // a time series' step (its time value, else its index; as --time); empty: the first
};

struct CameraSpec {
  bool orthographic = false;
  double fov = 30;                     // vertical, degrees (perspective)
  std::optional<double> ortho_height;  // world units (orthographic); default frames the volume
  // Orbit framing, used unless an explicit eye is given.
  double azimuth = 30, elevation = 20, zoom = 1;
  // Explicit camera.
  std::optional<Vec3d> eye, at;
  Vec3d up{0, 1, 0};
};

struct TransferFunctionSpec {
  // A built-in preset name, or a ParaView preset JSON file (FILE.json or FILE.json:NAME).
  std::string preset = "Cool to Warm";
  std::optional<std::string> opacity;  // parse_opacity_spec syntax; default: the preset's, else ramp
  std::optional<std::pair<double, double>> range;  // scalar range; default: the data range
  bool preset_range = false;  // keep the preset's own values instead of rescaling them
  // A transfer function given inline in a scene file (ParaView preset object).
  std::optional<TransferFunction> inline_function;
};

struct Lighting {
  // vtkVolumeProperty's defaults.
  double ambient = 0.1, diffuse = 0.7, specular = 0.2, specular_power = 10;
};

struct RenderSettings {
  double step = 0.5;  // sample distance, in units of the smallest voxel spacing
  double ert_threshold = 0.99;  // early ray termination; 1 switches it off
  bool empty_space_skipping = true;
  bool shade = false;
  Lighting lighting;
  int threads = 0;  // 0: all the OpenMP threads
  // Which ray marcher: auto (the widest this build and CPU have), avx512, avx2 or scalar.
  std::string simd = "auto";
  std::optional<double> opacity_unit_distance;  // default: the smallest voxel spacing
};

// --exact: early ray termination this close to 1 bounds the difference between a distributed
// image and the single-process one by 1 − 0.999995 = 5e-6 (each brick stops its rays on its own
// opacity: what it leaves out is at most the transmittance at which it stopped).
constexpr double kExactErtThreshold = 0.999995;

// The thin-lens reference's largest lens-sample count: each sample is a whole render.
constexpr int kMaxLensSamples = 4096;

// Depth of field (ch. 3): slice-based (Schott et al.), or the thin-lens reference; at most one
// way to focus.
struct DepthOfFieldSpec {
  bool slices = false;        // --dof
  std::optional<int> reference_samples;  // --dof-reference N: N ray-cast lens samples instead
  std::optional<double> aperture;  // world units; default: the largest circle of confusion is 1/40 of the image height
  std::optional<double> focus_depth;
  std::optional<Vec3d> focus_point;
  std::optional<std::array<double, 2>> focus_pixel;  // X, Y (whole numbers inside the image)
  bool flip = false;  // view the focused feature from the other side of the volume centre
  std::optional<double> slab_blur;  // pixels; default 0.25 per 512 pixels of image height
  bool any() const { return slices || reference_samples.has_value(); }
  bool thin_lens() const { return reference_samples.has_value(); }
};

// How the ranks composite under mpirun: the compositor and its options, as the command line's
// option names (without "--") and values ("true" for a flag); the app reads them with the same
// parser as the command line.
struct CompositingSpec {
  std::string compositor = "radix-k";
  std::map<std::string, std::string> options;
};

struct Scene {
  VolumeSpec volume;
  int width = 512, height = 512;
  CameraSpec camera;
  TransferFunctionSpec transfer_function;
  RenderSettings render;
  std::string renderer;  // ray, slice or gl; empty: ray (slices with depth of field)
  DepthOfFieldSpec depth_of_field;
  CompositingSpec compositing;
  Rgb background{0, 0, 0};
  bool transparent = false;
};

// Reads a scene object; relative file names are taken relative to `base_dir`. Unknown keys
// and wrong types throw Error naming `source` and the key.
Scene scene_from_json(const nlohmann::json& j, const std::filesystem::path& base_dir,
                      const std::string& source);
Scene load_scene(const std::filesystem::path& path);
nlohmann::json to_json(const Scene& scene);

// Checks the values a user can get wrong (step, thresholds, sizes, lighting, range, depth of
// field).
void validate(const Scene& scene);
// The checks of the depth-of-field settings alone (part of validate).
void validate_depth_of_field(const Scene& scene);
// Why samples classified over [lo, hi] in float32 would not be right (values or span beyond
// float32, a span too narrow to tell the table's entries apart); empty when they are.
std::string classification_range_problem(double lo, double hi);

// The camera of `spec` for a volume with world bounds `bounds`.
Camera make_camera(const CameraSpec& spec, const Box3d& bounds, int width, int height);

// The transfer function of `spec`, rescaled to its range (default `data_lo`..`data_hi`).
TransferFunction make_transfer_function(const TransferFunctionSpec& spec, double data_lo, double data_hi);

// Opacity correction: opacity a per `unit` of distance, for a step of `step`.
double corrected_opacity(double a, double step, double unit);

}  // namespace scrim::scene
