// Camera: look-at pinhole (perspective, vertical field of view) or orthographic (view height in
// world units), for an image of width × height pixels. Pixel (x, y) has its centre at
// (x + 0.5, y + 0.5); row 0 is the top of the image.
//
// Rays are parametrised by world distance t along a unit direction from a fixed origin per
// pixel — the eye (perspective) or the pixel's point on the plane through the eye
// (orthographic) — which is what makes the global sample lattice t = k·Δs possible.
#pragma once

#include <span>
#include <utility>

#include "scrim/base/box.hpp"
#include "scrim/base/rect.hpp"
#include "scrim/base/vec.hpp"

namespace scrim::scene {

struct Ray {
  Vec3d origin;
  Vec3d direction;  // unit length
  // Smallest t the ray may sample: 0 for perspective (nothing behind the eye), −∞ for
  // orthographic (the view volume is unbounded along the view axis).
  double t_min;
};

// The farthest apart two points of a scene may lie, in world units: the camera squares
// distances in double (1e150² is still finite).
constexpr double kMaxWorldDistance = 1e150;

class Camera {
 public:
  Camera() = default;
  // Throws Error when eye == at, up is parallel to the view direction, the field of view is
  // not in (0°, 180°), the orthographic height is not positive or the image is empty.
  Camera(Vec3d eye, Vec3d at, Vec3d up, int width, int height, double fov_deg, bool orthographic,
         double ortho_height);

  // Frames `bounds`: the eye orbits the box centre at azimuth (about `up`) and elevation (up
  // from the horizontal), starting from +z with +y up as ParaView does, close enough that the
  // box's bounding sphere fills the view at zoom 1.
  static Camera orbit(const Box3d& bounds, double azimuth_deg, double elevation_deg, double zoom,
                      Vec3d up, int width, int height, double fov_deg, bool orthographic);

  Ray ray(double px, double py) const;
  Ray pixel_ray(int x, int y) const { return ray(x + 0.5, y + 0.5); }

  // World point → (pixel x, pixel y, depth along the view axis).
  Vec3d project(const Vec3d& world) const;
  // Inverse of project.
  Vec3d unproject(const Vec3d& pixel_and_depth) const;

  // Pixels whose rays can meet `box`, clipped to the image (conservative by one pixel).
  Rect screen_rect(const Box3d& box) const;
  // Pixels whose rays can meet the convex hull of `points` (the same rule; empty for none).
  Rect screen_rect(std::span<const Vec3d> points) const;
  // Near and far depth (along the view axis) of `box`; near is ≥ 0 for perspective.
  std::pair<double, double> depth_range(const Box3d& box) const;

  // Thin lens (depth of field): the same view seen through the point `lens` (world units along
  // right() and true_up()) of a lens focused at view depth `focal_depth` > 0. Every pixel's ray
  // leaves from its pinhole origin shifted by the lens offset and passes through the pinhole
  // ray's point on the focal plane, so points on that plane project where they did and others
  // move with their circle of confusion. project() and screen_rect() follow the rays.
  Camera through_lens(double lens_x, double lens_y, double focal_depth) const;
  // The same rays on a canvas `margin` pixels larger on every side: canvas pixel (x + margin,
  // y + margin) is this camera's pixel (x, y) (depth of field blurs beyond the image's edge).
  Camera expanded(int margin) const;
  bool has_lens() const { return focal_depth_ > 0; }
  // Where the rays start (perspective: the eye, shifted by a lens offset) and which way they
  // all run (orthographic) — what visibility ordering needs.
  Vec3d centre_of_projection() const { return eye_ + lens_; }
  Vec3d ray_direction() const { return has_lens() ? normalize(w_ * focal_depth_ - lens_) : w_; }

  const Vec3d& eye() const { return eye_; }
  const Vec3d& at() const { return at_; }
  const Vec3d& up() const { return up_; }
  const Vec3d& forward() const { return w_; }
  const Vec3d& right() const { return u_; }
  const Vec3d& true_up() const { return v_; }
  int width() const { return width_; }
  int height() const { return height_; }
  double fov_deg() const { return fov_deg_; }
  bool orthographic() const { return ortho_; }
  double ortho_height() const { return ortho_height_; }

 private:
  Vec3d eye_, at_, up_{0, 1, 0};
  Vec3d u_, v_, w_;  // right, true up, forward
  int width_ = 0, height_ = 0;
  double fov_deg_ = 30, ortho_height_ = 1;
  bool ortho_ = false;
  double half_h_ = 0, half_w_ = 0;  // tan(fov/2)·(1, aspect) or ortho half sizes
  Vec3d lens_;                // lens offset in world units (through_lens); zero for a pinhole
  double focal_depth_ = 0;    // > 0 for a thin lens
  Ray pinhole_ray(double px, double py) const;
  Vec3d pinhole_project(const Vec3d& world) const;
};

}  // namespace scrim::scene
