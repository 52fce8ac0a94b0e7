// FocusPlanner (focus_planning.hpp).
#include "focus_planning.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>

#include "render_session.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/strings.hpp"
#include "scrim/comm/collective_error.hpp"

namespace scrim::app {

FocusChoice FocusPlanner::resolve(const scene::Camera& camera) const {
  const scene::DepthOfFieldSpec& d = spec_;
  const Vec3d centre = (grid_.world_bounds().lo + grid_.world_bounds().hi) * 0.5;
  auto depth_of = [&](const Vec3d& p) { return dot(p - camera.eye(), camera.forward()); };
  FocusChoice out;
  if (d.focus_pixel) {
    const std::string pixel = cat((*d.focus_pixel)[0], ",", (*d.focus_pixel)[1]);
    const double px = (*d.focus_pixel)[0] + 0.5, py = (*d.focus_pixel)[1] + 0.5;
    const std::vector<render::OpacitySample> ray = whole_ray(camera, px, py);
    double transmittance = 1;
    std::optional<double> t_hit;
    for (const render::OpacitySample& s : ray) {
      transmittance *= 1 - s.alpha;
      if (1 - transmittance >= 0.5) {
        t_hit = s.t;
        break;
      }
    }
    comm::collectively(world_, [&] {
      if (!t_hit)
        throw Error(cat("--focus-pixel ", pixel, ": the ray of that pixel gathers only ",
                        std::to_string(1 - transmittance).substr(0, 5), " opacity, never 0.5; pick a pixel on a visible feature"));
    });
    const scene::Ray r = camera.ray(px, py);
    out.point = r.origin + r.direction * *t_hit;
    out.how = cat("--focus-pixel ", pixel);
    out.feature = true;
  } else if (d.focus_point) {
    out.point = *d.focus_point;
    out.how = cat("--focus-point ", *d.focus_point);
    out.feature = true;
  } else if (d.focus_depth) {
    const scene::Ray r = camera.ray(camera.width() / 2.0, camera.height() / 2.0);
    out.point = r.origin + r.direction * ((*d.focus_depth - depth_of(r.origin)) / dot(r.direction, camera.forward()));
    out.how = cat("--focus-depth ", *d.focus_depth);
  } else {
    out.point = centre;
    out.how = "the volume centre (no --focus-* given)";
  }
  out.depth = depth_of(out.point);
  comm::collectively(world_, [&] {
    if (!(out.depth > 0) && !camera.orthographic())
      throw Error(cat("the focal plane (", out.how, ") lies at depth ", out.depth,
                      ", at or behind the eye; focus on something in front of the camera"));
  });
  return out;
}

double FocusPlanner::occluding(const scene::Camera& camera, const Vec3d& point) const {
  const Vec3d p = camera.project(point);
  if (!(p.x >= 0 && p.x < camera.width() && p.y >= 0 && p.y < camera.height())) return 0;
  const double px = std::floor(p.x) + 0.5, py = std::floor(p.y) + 0.5;
  // Material clearly in front of the point: what its ray gathers before 5 % of the volume's
  // depth ahead of it.
  const auto [near, far] = depth_range(camera);
  const double gap = 0.05 * (far - near), depth = p.z;
  const scene::Ray r = camera.ray(px, py);
  const double cos_theta = dot(r.direction, camera.forward()), z_origin = dot(r.origin - camera.eye(), camera.forward());
  double transmittance = 1;
  for (const render::OpacitySample& s : whole_ray(camera, px, py))
    if (z_origin + s.t * cos_theta < depth - gap) transmittance *= 1 - s.alpha;
  return 1 - transmittance;
}

std::vector<render::OpacitySample> FocusPlanner::whole_ray(const scene::Camera& camera, double px, double py) const {
  std::vector<render::OpacitySample> mine;
  comm::collectively(world_, [&] {
    if (caster_) mine = caster_->opacity_samples(camera, px, py);
  });
  const std::string text = mine.empty() ? std::string()
                                        : std::string(reinterpret_cast<const char*>(mine.data()),
                                                      mine.size() * sizeof(render::OpacitySample));
  const std::vector<std::string> parts = world_.gather(text, kDisplayRank);
  std::string merged;
  for (const std::string& p : parts) merged += p;
  merged = world_.broadcast(merged, kDisplayRank);
  std::vector<render::OpacitySample> all(merged.size() / sizeof(render::OpacitySample));
  if (!all.empty()) std::memcpy(all.data(), merged.data(), all.size() * sizeof(render::OpacitySample));
  std::sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.t < b.t; });
  return all;
}

scene::Camera FocusPlanner::flipped(const scene::Camera& camera) const {
  const Box3d b = grid_.world_bounds();
  const Vec3d centre = (b.lo + b.hi) * 0.5, up = camera.true_up();
  // 180° about the axis through the centre along up: x ↦ 2 (x·up) up − x.
  auto turn = [&](const Vec3d& p) {
    const Vec3d d = p - centre;
    return centre + up * (2 * dot(d, up)) - d;
  };
  return scene::Camera(turn(camera.eye()), turn(camera.at()), camera.up(), camera.width(), camera.height(),
                       camera.fov_deg(), camera.orthographic(), camera.ortho_height());
}

double FocusPlanner::centre_depth(const scene::Camera& camera) const {
  const Box3d b = grid_.world_bounds();
  return dot((b.lo + b.hi) * 0.5 - camera.eye(), camera.forward());
}

std::pair<double, double> FocusPlanner::depth_range(const scene::Camera& camera) const {
  return camera.depth_range(grid_.world_bounds());
}

double FocusPlanner::largest_circle_px(const scene::Camera& camera, const render::Lens& lens) const {
  // c(z) falls toward the focal plane from either side: its largest value is at an end.
  const auto [near, far] = depth_range(camera);
  const double step = step_ * min_component(grid_.spacing);
  return std::max(render::circle_of_confusion_px(camera, lens, std::max(near, step)),
                  render::circle_of_confusion_px(camera, lens, far));
}

double FocusPlanner::default_aperture(const scene::Camera& camera, double focal_depth) const {
  const double per_unit = largest_circle_px(camera, render::Lens{1.0, focal_depth});
  return per_unit > 0 ? camera.height() / 40.0 / per_unit : 0;
}

}  // namespace scrim::app
