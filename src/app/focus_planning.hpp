// FocusPlanner: where a depth-of-field frame focuses and how wide its lens opens — the focal
// plane the scene asks for (--focus-depth, --focus-point, --focus-pixel; the volume centre by
// default), the opacity in front of a focused feature, the flipped view, and the default
// aperture — over the whole volume, on every rank.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "scrim/comm/communicator.hpp"
#include "scrim/render/depth_of_field.hpp"
#include "scrim/render/ray_caster.hpp"
#include "scrim/scene/scene.hpp"
#include "scrim/volume/volume.hpp"

namespace scrim::app {

// Where the focal plane went, and why.
struct FocusChoice {
  double depth = 0;   // view depth of the focal plane
  Vec3d point;        // the world point focused on (on the centre ray for a bare depth)
  std::string how;    // for the report: "--focus-pixel 120,80", "the volume centre", ...
  bool feature = false;    // focused on a feature (a pixel or a point), not a bare depth
  double occluding = 0;    // opacity in front of the feature on its pixel (see FocusPlanner::occluding)
};

class FocusPlanner {
 public:
  // `step`: the sampling step in voxels (--step); `caster`: this rank's brick's caster (null on
  // a rank without a brick), which must outlive the planner.
  FocusPlanner(const comm::Communicator& world, const volume::Grid& grid, double step,
               const scene::DepthOfFieldSpec& spec, const render::RayCaster* caster)
      : world_(world), grid_(grid), step_(step), spec_(spec), caster_(caster) {}

  // The focal plane the scene asks for, seen through `camera` (collective).
  FocusChoice resolve(const scene::Camera& camera) const;
  // The opacity that `point`'s pixel ray gathers in front of it — more than 5 % of the volume's
  // depth before the point's depth (0 when the point lies outside the image; collective).
  double occluding(const scene::Camera& camera, const Vec3d& point) const;
  // The camera turned 180° about the volume centre (about the camera's up).
  scene::Camera flipped(const scene::Camera& camera) const;
  // The view depth of the volume centre.
  double centre_depth(const scene::Camera& camera) const;
  // Near and far view depth of the whole volume.
  std::pair<double, double> depth_range(const scene::Camera& camera) const;
  // The aperture whose largest circle of confusion over the volume is 1/40 of the image height.
  double default_aperture(const scene::Camera& camera, double focal_depth) const;
  // The largest circle of confusion over the volume, in pixels.
  double largest_circle_px(const scene::Camera& camera, const render::Lens& lens) const;

 private:
  // The opacity samples of pixel (px, py)'s ray over the whole volume, ordered by t, on every rank.
  std::vector<render::OpacitySample> whole_ray(const scene::Camera& camera, double px, double py) const;

  const comm::Communicator& world_;
  volume::Grid grid_;
  double step_;
  scene::DepthOfFieldSpec spec_;
  const render::RayCaster* caster_;
};

}  // namespace scrim::app
