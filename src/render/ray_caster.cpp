#include "scrim/render/ray_caster.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "scrim/base/error.hpp"
#include "scrim/base/timer.hpp"
#include "scrim/render/classification.hpp"
#include "scrim/render/macro_cells.hpp"

namespace scrim::render {

namespace {

constexpr int kTile = 16;

// Trilinear interpolation in a brick, at global voxel coordinates, clamped to the whole grid
// (never to the brick), so that a brick and the whole volume compute identical values.
template <typename T>
struct Trilinear {
  const T* voxels;
  int64_t nx, nxy;   // brick strides
  Vec3i lo;          // global index of the brick's first voxel
  Vec3i last_cell;   // dims − 2: the largest lower corner of an interpolation cell

  float operator()(float gx, float gy, float gz) const {
    int64_t ix = std::clamp<int64_t>(static_cast<int64_t>(std::floor(gx)), 0, last_cell.x);
    int64_t iy = std::clamp<int64_t>(static_cast<int64_t>(std::floor(gy)), 0, last_cell.y);
    int64_t iz = std::clamp<int64_t>(static_cast<int64_t>(std::floor(gz)), 0, last_cell.z);
    float fx = gx - static_cast<float>(ix), fy = gy - static_cast<float>(iy), fz = gz - static_cast<float>(iz);
    const T* p = voxels + (iz - lo.z) * nxy + (iy - lo.y) * nx + (ix - lo.x);
    float c00 = lerp(p[0], p[1], fx), c10 = lerp(p[nx], p[nx + 1], fx);
    float c01 = lerp(p[nxy], p[nxy + 1], fx), c11 = lerp(p[nxy + nx], p[nxy + nx + 1], fx);
    return lerp(lerp(c00, c10, fy), lerp(c01, c11, fy), fz);
  }
  static float lerp(float a, float b, float t) { return a + t * (b - a); }
};

// Sample k of a ray sits at g0 + k·dg (global voxel coordinates). One fused multiply-add per
// axis, the same wherever it is evaluated, so that every brick agrees on every sample position.
struct Lattice {
  float g0[3], dg[3];
  void at(int64_t k, float g[3]) const {
    float kf = static_cast<float>(k);
    for (int a = 0; a < 3; ++a) g[a] = std::fma(kf, dg[a], g0[a]);
  }
};

struct Context {
  const scene::Camera* camera;
  const volume::Grid* grid;
  float lo[3], hi[3];  // owned box
  double step;         // world
  const ClassificationTable* table;
  const MacroCellGrid* cells;  // null: no skipping
  float ert;                   // > 1: off
  bool shade;
  scene::Lighting light;
  float inv_two_spacing[3];
  float grid_max[3];
};

bool inside(const Context& c, const float g[3]) {
  return c.lo[0] <= g[0] && g[0] < c.hi[0] && c.lo[1] <= g[1] && g[1] < c.hi[1] && c.lo[2] <= g[2] &&
         g[2] < c.hi[2];
}

// The lattice samples of the ray inside the owned box: [first, last], empty when first > last.
bool sample_range(const Context& c, const Lattice& L, double k_min, int64_t& first, int64_t& last) {
  double klo = k_min, khi = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (L.dg[a] == 0) {
      if (!(c.lo[a] <= L.g0[a] && L.g0[a] < c.hi[a])) return false;
      continue;
    }
    double k1 = (static_cast<double>(c.lo[a]) - L.g0[a]) / L.dg[a];
    double k2 = (static_cast<double>(c.hi[a]) - L.g0[a]) / L.dg[a];
    if (k1 > k2) std::swap(k1, k2);
    klo = std::max(klo, k1);
    khi = std::min(khi, k2);
  }
  if (!(klo <= khi + 2)) return false;
  // The double-precision slab test brackets the range; the float positions decide it exactly.
  first = static_cast<int64_t>(std::ceil(klo)) - 1;
  last = static_cast<int64_t>(std::floor(khi)) + 1;
  if (k_min == 0) first = std::max<int64_t>(first, 0);
  float g[3];
  while (first <= last && (L.at(first, g), !inside(c, g))) ++first;
  while (last >= first && (L.at(last, g), !inside(c, g))) --last;
  return first <= last;
}

void cell_of(const float g[3], int64_t cell[3]) {
  for (int a = 0; a < 3; ++a)
    cell[a] = static_cast<int64_t>(std::floor(g[a] * (1.0f / MacroCellGrid::kCell)));
}

// Last sample index, from k on, whose position stays in `cell`.
int64_t cell_exit(const Lattice& L, const int64_t cell[3], int64_t k, int64_t last) {
  double end = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (L.dg[a] == 0) continue;
    double boundary = static_cast<double>(L.dg[a] > 0 ? cell[a] + 1 : cell[a]) * MacroCellGrid::kCell;
    double t = (boundary - L.g0[a]) / L.dg[a];
    end = std::min(end, L.dg[a] > 0 ? std::ceil(t) - 1 : std::floor(t));
  }
  int64_t e = static_cast<int64_t>(std::clamp(end, static_cast<double>(k), static_cast<double>(last)));
  auto in_cell = [&](int64_t i) {
    float g[3];
    int64_t c[3];
    L.at(i, g);
    cell_of(g, c);
    return c[0] == cell[0] && c[1] == cell[1] && c[2] == cell[2];
  };
  while (e > k && !in_cell(e)) --e;
  while (e < last && in_cell(e + 1)) ++e;
  return e;
}

template <typename T>
void render_tile(const Context& c, const Trilinear<T>& sample, image::Image& out, const Rect& tile,
                 RenderStats& stats) {
  const volume::Grid& grid = *c.grid;
  for (int y = tile.y0; y < tile.y1; ++y) {
    float* row = out.row(y) + 4 * (tile.x0 - out.rect().x0);
    for (int x = tile.x0; x < tile.x1; ++x, row += 4) {
      scene::Ray ray = c.camera->pixel_ray(x, y);
      Vec3d g0 = grid.index(ray.origin);
      Vec3d dg = ray.direction * c.step / grid.spacing;
      Lattice L{{static_cast<float>(g0.x), static_cast<float>(g0.y), static_cast<float>(g0.z)},
                {static_cast<float>(dg.x), static_cast<float>(dg.y), static_cast<float>(dg.z)}};
      float R = 0, G = 0, B = 0, A = 0;
      int64_t first, last;
      if (sample_range(c, L, ray.t_min == 0 ? 0.0 : -std::numeric_limits<double>::infinity(), first, last)) {
        ++stats.rays;
        const float lx = static_cast<float>(-ray.direction.x), ly = static_cast<float>(-ray.direction.y),
                    lz = static_cast<float>(-ray.direction.z);
        int64_t k = first;
        bool done = false;
        while (k <= last && !done) {
          int64_t end = last;
          if (c.cells) {
            float g[3];
            int64_t cell[3];
            L.at(k, g);
            cell_of(g, cell);
            end = cell_exit(L, cell, k, last);
            if (!c.cells->visible(cell[0], cell[1], cell[2])) {
              stats.samples_skipped += end - k + 1;
              k = end + 1;
              continue;
            }
          }
          for (; k <= end; ++k) {
            float g[3];
            L.at(k, g);
            ++stats.samples;
            image::Rgba s = c.table->classify(sample(g[0], g[1], g[2]));
            if (!(s.a > 0)) continue;
            if (c.shade) {
              auto clampf = [](float v, float hi) { return v < 0 ? 0 : (v > hi ? hi : v); };
              float gx = sample(clampf(g[0] + 1, c.grid_max[0]), g[1], g[2]) -
                         sample(clampf(g[0] - 1, c.grid_max[0]), g[1], g[2]);
              float gy = sample(g[0], clampf(g[1] + 1, c.grid_max[1]), g[2]) -
                         sample(g[0], clampf(g[1] - 1, c.grid_max[1]), g[2]);
              float gz = sample(g[0], g[1], clampf(g[2] + 1, c.grid_max[2])) -
                         sample(g[0], g[1], clampf(g[2] - 1, c.grid_max[2]));
              gx *= c.inv_two_spacing[0];
              gy *= c.inv_two_spacing[1];
              gz *= c.inv_two_spacing[2];
              float len = std::sqrt(gx * gx + gy * gy + gz * gz);
              float lit = static_cast<float>(c.light.ambient), spec = 0;
              if (len > 0) {
                // Two-sided headlight: light and viewer both at the eye.
                float ndl = std::fabs(gx * lx + gy * ly + gz * lz) / len;
                lit += static_cast<float>(c.light.diffuse) * ndl;
                spec = static_cast<float>(c.light.specular) *
                       std::pow(ndl, static_cast<float>(c.light.specular_power));
              }
              s.r = s.r * lit + s.a * spec;
              s.g = s.g * lit + s.a * spec;
              s.b = s.b * lit + s.a * spec;
            }
            float t = 1 - A;
            R += t * s.r;
            G += t * s.g;
            B += t * s.b;
            A += t * s.a;
            if (A >= c.ert) {
              ++stats.rays_terminated;
              done = true;
              break;
            }
          }
        }
      }
      row[0] = R;
      row[1] = G;
      row[2] = B;
      row[3] = A;
    }
  }
}

}  // namespace

Box3d whole_volume_box(const volume::Grid& grid) {
  return {{0, 0, 0}, Vec3d(grid.dims - Vec3i{1, 1, 1})};
}

Box3i required_region(const Box3d& owned, const volume::Grid& grid, bool shade) {
  int64_t ghost = shade ? 2 : 1;
  Box3i r;
  for (int a = 0; a < 3; ++a) {
    r.lo[a] = std::max<int64_t>(0, static_cast<int64_t>(std::floor(owned.lo[a])) - (shade ? 1 : 0));
    r.hi[a] = std::min<int64_t>(grid.dims[a], static_cast<int64_t>(std::ceil(owned.hi[a])) + ghost);
  }
  return r;
}

RayCaster::RayCaster(const volume::Volume& data, const Box3d& owned, const scene::TransferFunction& tf,
                     const scene::RenderSettings& settings)
    : data_(data), owned_(owned), tf_(tf), settings_(settings) {
  const volume::Grid& g = data.grid();
  step_world_ = settings.step * min_component(g.spacing);
  Box3i need = required_region(owned, g, settings.shade);
  if (!owned.empty() && !data.region().contains(need))
    throw InternalError(cat("brick data ", data.region(), " does not hold the voxels ", need,
                            " that rendering the box ", owned, " reads"));
}

PartialImage RayCaster::render(const scene::Camera& camera) const {
  Stopwatch clock;
  const volume::Grid& grid = data_.grid();
  PartialImage out;
  Box3d world{grid.world(owned_.lo), grid.world(owned_.hi)};
  Rect rect = owned_.empty() || grid.dims.x < 2 || grid.dims.y < 2 || grid.dims.z < 2
                  ? Rect{}
                  : camera.screen_rect(world);
  out.image = image::Image(camera.width(), camera.height(), rect, image::Image::Uninitialised{});
  out.depth = camera.depth_range(world).first;
  if (rect.empty()) return out;

  const double unit = settings_.opacity_unit_distance.value_or(min_component(grid.spacing));
  ClassificationTable table(tf_, step_world_, unit);
  std::optional<MacroCellGrid> cells;
  if (settings_.empty_space_skipping) {
    cells.emplace(data_, owned_);
    cells->classify(table);
  }
  Context c{};
  c.camera = &camera;
  c.grid = &grid;
  for (int a = 0; a < 3; ++a) {
    c.lo[a] = static_cast<float>(owned_.lo[a]);
    c.hi[a] = static_cast<float>(owned_.hi[a]);
    c.inv_two_spacing[a] = static_cast<float>(0.5 / grid.spacing[a]);
    c.grid_max[a] = static_cast<float>(grid.dims[a] - 1);
  }
  c.step = step_world_;
  c.table = &table;
  c.cells = cells ? &*cells : nullptr;
  c.ert = settings_.ert_threshold >= 1 ? 2.0f : static_cast<float>(settings_.ert_threshold);
  c.shade = settings_.shade;
  c.light = settings_.lighting;

  const int tiles_x = (rect.width() + kTile - 1) / kTile, tiles_y = (rect.height() + kTile - 1) / kTile;
  const int tiles = tiles_x * tiles_y;
  const int threads = settings_.threads > 0 ? settings_.threads : omp_get_max_threads();
  int64_t rays = 0, samples = 0, skipped = 0, terminated = 0;
  volume::dispatch(data_.type(), [&](auto t) {
    using T = decltype(t);
    const Vec3i n = data_.extent();
    Trilinear<T> sample{data_.data<T>(), n.x, n.x * n.y, data_.region().lo,
                        max(grid.dims - Vec3i{2, 2, 2}, Vec3i{0, 0, 0})};
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) reduction(+ : rays, samples, skipped, terminated)
    for (int i = 0; i < tiles; ++i) {
      int tx = i % tiles_x, ty = i / tiles_x;
      Rect tile{rect.x0 + tx * kTile, rect.y0 + ty * kTile, std::min(rect.x1, rect.x0 + (tx + 1) * kTile),
                std::min(rect.y1, rect.y0 + (ty + 1) * kTile)};
      RenderStats s;
      render_tile(c, sample, out.image, tile, s);
      rays += s.rays;
      samples += s.samples;
      skipped += s.samples_skipped;
      terminated += s.rays_terminated;
    }
  });
  out.stats = {rays, samples, skipped, terminated, clock.seconds()};
  return out;
}

}  // namespace scrim::render
