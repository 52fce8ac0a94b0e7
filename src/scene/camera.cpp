#include "scrim/scene/camera.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "scrim/base/error.hpp"

namespace scrim::scene {

namespace {
constexpr double kDegree = std::numbers::pi / 180.0;
}

Camera::Camera(Vec3d eye, Vec3d at, Vec3d up, int width, int height, double fov_deg,
               bool orthographic, double ortho_height)
    : eye_(eye), at_(at), up_(up), width_(width), height_(height), fov_deg_(fov_deg),
      ortho_height_(ortho_height), ortho_(orthographic) {
  if (width <= 0 || height <= 0)
    throw Error(cat("image size ", width, "x", height, " is empty; give --size WxH with W, H ≥ 1"));
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(eye[a]) || !std::isfinite(at[a]) || !std::isfinite(up[a]))
      throw Error(cat("camera has a non-finite eye (", eye, "), look-at point (", at, ") or up (", up, ")"));
  Vec3d view = at - eye;
  double distance = length(view);
  if (!(distance > 1e-12 * std::max(1.0, length(eye))))
    throw Error(cat("camera eye (", eye, ") equals the look-at point; move --eye or --at apart"));
  w_ = view / distance;
  if (!(length(up) > 0)) throw Error("camera up vector is zero; give --up x,y,z (e.g. 0,1,0)");
  Vec3d right = cross(w_, up);
  if (!(length(right) > 1e-9 * length(up)))
    throw Error(cat("camera up vector (", up, ") is parallel to the view direction (", w_,
                    "); choose another --up"));
  u_ = normalize(right);
  v_ = cross(u_, w_);
  double aspect = static_cast<double>(width) / height;
  if (orthographic) {
    if (!(ortho_height > 0) || !std::isfinite(ortho_height))
      throw Error(cat("--ortho-height ", ortho_height, " must be positive"));
    half_h_ = ortho_height / 2;
  } else {
    if (!(fov_deg > 0 && fov_deg < 180))
      throw Error(cat("--fov ", fov_deg, " must lie strictly between 0 and 180 degrees"));
    half_h_ = std::tan(fov_deg * kDegree / 2);
  }
  half_w_ = half_h_ * aspect;
}

Camera Camera::orbit(const Box3d& bounds, double azimuth_deg, double elevation_deg, double zoom,
                     Vec3d up, int width, int height, double fov_deg, bool orthographic) {
  if (!(zoom > 0) || !std::isfinite(zoom)) throw Error(cat("--zoom ", zoom, " must be positive"));
  if (!(std::fabs(elevation_deg) < 90))
    throw Error(cat("--elevation ", elevation_deg,
                    " must lie strictly between -90 and 90 degrees (at ±90 the up vector is the view "
                    "direction; use --eye/--at/--up for such views)"));
  if (!(length(up) > 0)) throw Error("camera up vector is zero; give --up x,y,z (e.g. 0,1,0)");
  if (width <= 0 || height <= 0)
    throw Error(cat("image size ", width, "x", height, " is empty; give --size WxH with W, H ≥ 1"));
  // A frame around `up`: y = up, z = the part of +z perpendicular to it (+x if up is ±z).
  Vec3d y = normalize(up);
  Vec3d z0 = Vec3d{0, 0, 1} - y * dot(Vec3d{0, 0, 1}, y);
  if (length(z0) < 1e-6) z0 = Vec3d{1, 0, 0} - y * dot(Vec3d{1, 0, 0}, y);
  z0 = normalize(z0);
  Vec3d x0 = cross(y, z0);
  double az = azimuth_deg * kDegree, el = elevation_deg * kDegree;
  Vec3d dir = x0 * (std::sin(az) * std::cos(el)) + y * std::sin(el) + z0 * (std::cos(az) * std::cos(el));

  Vec3d centre = (bounds.lo + bounds.hi) * 0.5;
  double radius = std::max(length(bounds.hi - bounds.lo) * 0.5, 1e-9);
  double aspect = static_cast<double>(width) / height;
  if (orthographic) {
    double h = 2 * radius / zoom / std::min(1.0, aspect);
    return Camera(centre + dir * (3 * radius), centre, up, width, height, fov_deg, true, h);
  }
  if (!(fov_deg > 0 && fov_deg < 180))
    throw Error(cat("--fov ", fov_deg, " must lie strictly between 0 and 180 degrees"));
  double half = fov_deg * kDegree / 2;
  double half_x = std::atan(std::tan(half) * aspect);
  double distance = radius / std::sin(std::min(half, half_x)) / zoom;
  return Camera(centre + dir * distance, centre, up, width, height, fov_deg, false, 1.0);
}

Camera Camera::through_lens(double lens_x, double lens_y, double focal_depth) const {
  if (!(focal_depth > 0) || !std::isfinite(focal_depth))
    throw Error(cat("focal depth ", focal_depth, " must be positive (a distance in front of the eye)"));
  Camera c = *this;
  c.lens_ = u_ * lens_x + v_ * lens_y;
  c.focal_depth_ = focal_depth;
  return c;
}

Camera Camera::expanded(int margin) const {
  if (margin < 0) throw InternalError("negative canvas margin");
  Camera c = *this;
  c.width_ = width_ + 2 * margin;
  c.height_ = height_ + 2 * margin;
  c.half_w_ = half_w_ * c.width_ / width_;
  c.half_h_ = half_h_ * c.height_ / height_;
  c.ortho_height_ = 2 * c.half_h_;
  if (!ortho_) c.fov_deg_ = 2 * std::atan(c.half_h_) / kDegree;
  return c;
}

Ray Camera::ray(double px, double py) const {
  Ray r = pinhole_ray(px, py);
  if (!has_lens()) return r;
  // Through the pinhole ray's point on the focal plane, from the lens point.
  const Vec3d focus = r.origin + r.direction * ((focal_depth_ - dot(r.origin - eye_, w_)) / dot(r.direction, w_));
  const Vec3d origin = r.origin + lens_;
  return {origin, normalize(focus - origin), r.t_min};
}

Vec3d Camera::project(const Vec3d& world) const {
  if (!has_lens()) return pinhole_project(world);
  // The lens ray through `world` meets the focal plane where the pinhole ray of its pixel does.
  const double depth = dot(world - eye_, w_);
  Vec3d p;
  if (ortho_)
    p = pinhole_project(world - lens_ * (1 - depth / focal_depth_));
  else
    p = pinhole_project(eye_ + lens_ + (world - eye_ - lens_) * (focal_depth_ / depth));
  return {p.x, p.y, depth};
}

Ray Camera::pinhole_ray(double px, double py) const {
  double sx = (2 * px / width_ - 1) * half_w_;
  double sy = (1 - 2 * py / height_) * half_h_;
  if (ortho_)
    return {eye_ + u_ * sx + v_ * sy, w_, -std::numeric_limits<double>::infinity()};
  return {eye_, normalize(w_ + u_ * sx + v_ * sy), 0.0};
}

Vec3d Camera::pinhole_project(const Vec3d& world) const {
  Vec3d q = world - eye_;
  double cx = dot(q, u_), cy = dot(q, v_), cz = dot(q, w_);
  double sx = ortho_ ? cx : cx / cz, sy = ortho_ ? cy : cy / cz;
  return {(sx / half_w_ + 1) * width_ / 2, (1 - sy / half_h_) * height_ / 2, cz};
}

Vec3d Camera::unproject(const Vec3d& p) const {
  double sx = (2 * p.x / width_ - 1) * half_w_;
  double sy = (1 - 2 * p.y / height_) * half_h_;
  double depth = p.z;
  if (ortho_) return eye_ + w_ * depth + u_ * sx + v_ * sy;
  return eye_ + (w_ + u_ * sx + v_ * sy) * depth;
}

Rect Camera::screen_rect(const Box3d& box) const {
  if (box.empty()) return {};
  Vec3d corners[8];
  for (int c = 0; c < 8; ++c) corners[c] = box.corner(c);
  return screen_rect(std::span<const Vec3d>(corners, 8));
}

Rect Camera::screen_rect(std::span<const Vec3d> points) const {
  Rect full{0, 0, width_, height_};
  if (points.empty()) return {};
  double lo_x = std::numeric_limits<double>::infinity(), hi_x = -lo_x, lo_y = lo_x, hi_y = -lo_x;
  for (const Vec3d& point : points) {
    if (!ortho_ && dot(point - eye_, w_) <= 1e-9 * std::max(1.0, length(point - eye_)))
      return full;  // a point at or behind the eye: the hull may cover any pixel
    Vec3d p = project(point);
    lo_x = std::min(lo_x, p.x);
    hi_x = std::max(hi_x, p.x);
    lo_y = std::min(lo_y, p.y);
    hi_y = std::max(hi_y, p.y);
  }
  // Pixel x is hit when its centre x + 0.5 lies in [lo_x, hi_x]; one pixel of margin on each
  // side absorbs rounding in the projection.
  auto clamp_int = [](double v, int lo, int hi) {
    return static_cast<int>(std::clamp(v, static_cast<double>(lo), static_cast<double>(hi)));
  };
  Rect r{clamp_int(std::floor(lo_x - 0.5), 0, width_), clamp_int(std::floor(lo_y - 0.5), 0, height_),
         clamp_int(std::floor(hi_x - 0.5) + 2, 0, width_), clamp_int(std::floor(hi_y - 0.5) + 2, 0, height_)};
  return r.empty() ? Rect{} : r;
}

std::pair<double, double> Camera::depth_range(const Box3d& box) const {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (int c = 0; c < 8; ++c) {
    double d = dot(box.corner(c) - eye_, w_);
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  if (!ortho_) lo = std::max(lo, 0.0);
  return {lo, hi};
}

}  // namespace scrim::scene
