#include "projection.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace scrim::icet {

namespace {
double& at(Matrix& m, int row, int col) { return m[static_cast<std::size_t>(4 * col + row)]; }
double at(const Matrix& m, int row, int col) { return m[static_cast<std::size_t>(4 * col + row)]; }

std::array<double, 4> apply(const Matrix& m, const std::array<double, 4>& v) {
  std::array<double, 4> out{};
  for (int row = 0; row < 4; ++row) {
    out[static_cast<std::size_t>(row)] = 0.0;
    for (int k = 0; k < 4; ++k) out[static_cast<std::size_t>(row)] += at(m, row, k) * v[static_cast<std::size_t>(k)];
  }
  return out;
}

Matrix from_state(const State& s, IceTEnum pname) {
  Matrix m{};
  const std::vector<IceTDouble> v = s.reals(pname);
  for (std::size_t i = 0; i < 16 && i < v.size(); ++i) m[i] = v[i];
  return m;
}

Viewport viewport_of(const State& s, IceTEnum pname, int index = 0) {
  const std::vector<IceTInt> v = s.integers(pname);
  const auto i = static_cast<std::size_t>(4 * index);
  return {v[i], v[i + 1], v[i + 2], v[i + 3]};
}
}  // namespace

Matrix multiply(const Matrix& a, const Matrix& b) {
  Matrix c{};
  for (int row = 0; row < 4; ++row)
    for (int col = 0; col < 4; ++col) {
      at(c, row, col) = 0.0;
      for (int k = 0; k < 4; ++k) at(c, row, col) += at(a, row, k) * at(b, k, col);
    }
  return c;
}

Matrix identity() { return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}; }

Matrix ortho(double left, double right, double bottom, double top, double znear, double zfar) {
  return {2.0 / (right - left), 0, 0, 0, 0, 2.0 / (top - bottom), 0, 0, 0, 0, -2.0 / (zfar - znear), 0,
          -(right + left) / (right - left), -(top + bottom) / (top - bottom), -(zfar + znear) / (zfar - znear), 1};
}

Matrix viewport_projection(const Viewport& g, IceTInt x, IceTInt y, IceTInt width, IceTInt height) {
  Matrix m{};
  m[0] = static_cast<double>(g[2]) / width;
  m[5] = static_cast<double>(g[3]) / height;
  m[10] = 1.0;
  m[12] = static_cast<double>(g[2] + 2 * g[0] - 2 * x - width) / width;
  m[13] = static_cast<double>(g[3] + 2 * g[1] - 2 * y - height) / height;
  m[15] = 1.0;
  return m;
}

Containment contained_viewport(const State& s) {
  const Viewport g = viewport_of(s, ICET_GLOBAL_VIEWPORT);
  // Normalised device x, y to pixels of the global display (with w kept for the division).
  Matrix to_pixels{};
  to_pixels[0] = g[2];
  to_pixels[5] = g[3];
  to_pixels[10] = 2.0;
  to_pixels[12] = g[2] + g[0] * 2.0;
  to_pixels[13] = g[3] + g[1] * 2.0;
  to_pixels[15] = 2.0;
  const Matrix total =
      multiply(to_pixels, multiply(from_state(s, ICET_PROJECTION_MATRIX), from_state(s, ICET_MODELVIEW_MATRIX)));

  const std::vector<IceTDouble> bounds = s.reals(ICET_GEOMETRY_BOUNDS);
  const std::size_t n = static_cast<std::size_t>(s.integer(ICET_NUM_BOUNDING_VERTS));
  std::vector<std::array<double, 4>> verts(n);
  for (std::size_t i = 0; i < n; ++i) verts[i] = apply(total, {bounds[3 * i], bounds[3 * i + 1], bounds[3 * i + 2], 1.0});

  double left = g[0] + g[2], right = g[0], bottom = g[1] + g[3], top = g[1];
  Containment c;
  auto take = [&](double x, double y) {
    if (left > x) left = x;
    if (right < x) right = x;
    if (bottom > y) bottom = y;
    if (top < y) top = y;
  };
  for (const auto& v : verts) {
    if (v[2] + v[3] >= 0.0) {  // in front of the near plane (z/w ≥ −1, written to survive w = 0)
      const double invw = 1.0 / v[3];
      const double x = v[0] * invw, y = v[1] * invw, z = v[2] * invw;
      take(x, y);
      if (c.znear > z) c.znear = z;
      if (c.zfar < z) c.zfar = z;
    } else {
      // Behind the near plane a perspective projection misleads; use where its segments to the
      // vertices in front cross the plane instead.
      for (const auto& w : verts) {
        if (w[2] + w[3] < 0.0) continue;
        const double t = (w[2] + w[3]) / (w[2] - v[2] + w[3] - v[3]);
        const double invw = 1.0 / ((v[3] - w[3]) * t + w[3]);
        take(((v[0] - w[0]) * t + w[0]) * invw, ((v[1] - w[1]) * t + w[1]) * invw);
        c.znear = -1.0;
      }
    }
  }
  left = std::floor(left);
  right = std::ceil(right);
  bottom = std::floor(bottom);
  top = std::ceil(top);
  if (left < g[0]) left = g[0];
  if (right > g[0] + g[2]) right = g[0] + g[2];
  if (bottom < g[1]) bottom = g[1];
  if (top > g[1] + g[3]) top = g[1] + g[3];
  if (c.znear < -1.0) c.znear = -1.0;
  if (c.zfar > 1.0) c.zfar = 1.0;
  c.viewport = {static_cast<IceTInt>(left), static_cast<IceTInt>(bottom), static_cast<IceTInt>(right - left),
                static_cast<IceTInt>(top - bottom)};
  return c;
}

Matrix tile_projection(const State& s, int tile) {
  const Viewport g = viewport_of(s, ICET_GLOBAL_VIEWPORT);
  const Viewport t = viewport_of(s, ICET_TILE_VIEWPORTS, tile);
  Matrix tile_proj = viewport_projection(g, t[0], t[1], t[2], t[3]);
  const IceTInt pw = s.integer(ICET_PHYSICAL_RENDER_WIDTH), ph = s.integer(ICET_PHYSICAL_RENDER_HEIGHT);
  if (pw != t[2] || ph != t[3])
    tile_proj = multiply(ortho(-1.0, 2.0 * pw / t[2] - 1.0, -1.0, 2.0 * ph / t[3] - 1.0, 1.0, -1.0), tile_proj);
  return multiply(tile_proj, from_state(s, ICET_PROJECTION_MATRIX));
}

Viewport intersect(const Viewport& a, const Viewport& b) {
  const IceTInt x0 = std::max(a[0], b[0]), y0 = std::max(a[1], b[1]);
  const IceTInt x1 = std::min(a[0] + a[2], b[0] + b[2]), y1 = std::min(a[1] + a[3], b[1] + b[3]);
  if (x1 - x0 > 0 && y1 - y0 > 0) return {x0, y0, x1 - x0, y1 - y0};
  return {-1000000, -1000000, 0, 0};
}

}  // namespace scrim::icet
