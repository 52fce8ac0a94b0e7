#include "scrim/scene/camera.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <limits>
#include <numbers>

#include "scrim/base/error.hpp"
#include "scrim/base/strings.hpp"

namespace scrim::scene {

namespace {

constexpr double kDegree = std::numbers::pi / 180.0;


// `up` scaled to unit length without overflow (--up 1e308,1e308,0 is the direction 1,1,0).
Vec3d unit_up(const Vec3d& up) {
  const double largest = std::max({std::fabs(up.x), std::fabs(up.y), std::fabs(up.z)});
  if (!(largest > 0)) throw Error("camera up vector is zero; give --up x,y,z (e.g. 0,1,0)");
  return normalize(up / largest);
}

}  // namespace

Camera::Camera(Vec3d eye, Vec3d at, Vec3d up, int width, int height, double fov_deg,
               bool orthographic, double ortho_height)
    : eye_(eye), at_(at), up_(up), width_(width), height_(height), fov_deg_(fov_deg),
      ortho_height_(ortho_height), ortho_(orthographic) {
  if (width <= 0 || height <= 0)
    throw Error(cat("image size ", width, "x", height, " is empty; give --size WxH with W, H ≥ 1"));
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(eye[a]) || !std::isfinite(at[a]) || !std::isfinite(up[a]))
      throw Error(cat("camera has a non-finite eye (", eye, "), look-at point (", at, ") or up (", up, ")"));
  for (int a = 0; a < 3; ++a)
    if (!(std::fabs(eye[a]) <= kMaxWorldDistance && std::fabs(at[a]) <= kMaxWorldDistance))
      throw Error(cat("camera eye (", eye, ") or look-at point (", at, ") lies beyond ±", kMaxWorldDistance,
                      " world units, where the camera's double arithmetic (squares of distances) overflows; give "
                      "--eye and --at nearer the volume"));
  Vec3d view = at - eye;
  double distance = length(view);
  // Relative tests only: a volume of spacing 1e-12 has its eye 1e-11 from its centre.
  if (!(distance > 1e-12 * std::max(length(eye), length(at))) || !(distance > 0))
    throw Error(cat("camera eye (", eye, ") equals the look-at point; move --eye or --at apart"));
  if (!(distance <= kMaxWorldDistance))
    throw Error(cat("camera eye (", eye, ") and look-at point (", at, ") lie more than ", kMaxWorldDistance,
                    " world units apart, beyond what the camera's double arithmetic (squares of distances) holds; "
                    "bring --eye closer"));
  w_ = view / distance;
  // An up vector whose length overflows (1e308,1e308,0) is used as its direction.
  const Vec3d up_used = std::isnormal(length(up)) ? up : unit_up(up);
  if (!(length(up_used) > 0)) throw Error("camera up vector is zero; give --up x,y,z (e.g. 0,1,0)");
  Vec3d right = cross(w_, up_used);
  if (!(length(right) > 1e-9 * length(up_used)))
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
  if (!std::isfinite(azimuth_deg)) throw Error(cat("--azimuth ", azimuth_deg, " must be a finite angle in degrees"));
  // Within 1e-6° of ±90 the view direction and the up vector are parallel to double precision.
  if (!(std::fabs(elevation_deg) < 90 - 1e-6))
    throw Error(cat("--elevation ", precise(elevation_deg),
                    " must lie strictly between -90 and 90 degrees (at ±90 the up vector is the view "
                    "direction; use --eye/--at/--up for such views)"));
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(up[a])) throw Error(cat("camera up vector (", up, ") is not finite; give --up x,y,z (e.g. 0,1,0)"));
  if (width <= 0 || height <= 0)
    throw Error(cat("image size ", width, "x", height, " is empty; give --size WxH with W, H ≥ 1"));
  // A frame around `up`: y = up, z = the part of +z perpendicular to it (+x if up is ±z).
  Vec3d y = std::isnormal(length(up)) ? normalize(up) : unit_up(up);
  Vec3d z0 = Vec3d{0, 0, 1} - y * dot(Vec3d{0, 0, 1}, y);
  if (length(z0) < 1e-6) z0 = Vec3d{1, 0, 0} - y * dot(Vec3d{1, 0, 0}, y);
  z0 = normalize(z0);
  Vec3d x0 = cross(y, z0);
  double az = azimuth_deg * kDegree, el = elevation_deg * kDegree;
  Vec3d dir = x0 * (std::sin(az) * std::cos(el)) + y * std::sin(el) + z0 * (std::cos(az) * std::cos(el));

  Vec3d centre = (bounds.lo + bounds.hi) * 0.5;
  // A single point has no size to frame: a unit one stands in (relative to the box, not an
  // absolute floor, which would push the eye far from a volume of spacing 1e-12).
  double radius = length(bounds.hi - bounds.lo) * 0.5;
  if (!(radius > 0)) radius = std::max(1.0, length(centre));
  double aspect = static_cast<double>(width) / height;
  if (orthographic) {
    double h = 2 * radius / zoom / std::min(1.0, aspect);
    if (!(h <= kMaxWorldDistance))
      throw Error(cat("--zoom ", zoom, " makes the orthographic view ", h, " world units high, beyond what the camera's "
                      "double arithmetic holds; use a larger --zoom"));
    return Camera(centre + dir * (3 * radius), centre, up, width, height, fov_deg, true, h);
  }
  if (!(fov_deg > 0 && fov_deg < 180))
    throw Error(cat("--fov ", fov_deg, " must lie strictly between 0 and 180 degrees"));
  double half = fov_deg * kDegree / 2;
  double half_x = std::atan(std::tan(half) * aspect);
  double distance = radius / std::sin(std::min(half, half_x)) / zoom;
  if (!(distance <= kMaxWorldDistance))
    throw Error(cat("--zoom ", zoom, " and --fov ", fov_deg, " put the orbiting eye ", distance,
                    " world units from the volume centre, beyond what the camera's double arithmetic holds; use a "
                    "larger --zoom or a wider --fov"));
  if (!(distance > 1e-9 * std::max(radius, length(centre))))
    throw Error(cat("--zoom ", zoom, " puts the orbiting eye ", distance,
                    " world units from the volume centre, too close to tell apart from it; use a --zoom of at most ",
                    zoom * distance / (1e-9 * std::max(radius, length(centre)))));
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
    if (!ortho_ && dot(point - eye_, w_) <= 1e-9 * length(point - eye_))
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
