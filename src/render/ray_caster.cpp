#include "scrim/render/ray_caster.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "lattice.hpp"
#include "march_avx2.hpp"
#include "march_scalar.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/timer.hpp"

namespace scrim::render {

namespace {

constexpr int kTile = 16;

bool inside(const MarchContext& c, const float g[3]) {
  return c.lo[0] <= g[0] && g[0] < c.hi[0] && c.lo[1] <= g[1] && g[1] < c.hi[1] && c.lo[2] <= g[2] &&
         g[2] < c.hi[2];
}

// The lattice samples of the ray inside the owned box: [first, last]; false when there are none.
bool sample_range(const MarchContext& c, const Lattice& L, bool from_origin, int64_t& first, int64_t& last) {
  double klo = from_origin ? 0.0 : -std::numeric_limits<double>::infinity();
  double khi = std::numeric_limits<double>::infinity();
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
  if (from_origin) first = std::max<int64_t>(first, 0);
  float g[3];
  while (first <= last && (L.at(first, g), !inside(c, g))) ++first;
  while (last >= first && (L.at(last, g), !inside(c, g))) --last;
  return first <= last;
}

// Cell of a sample inside the owned box (g ≥ 0, so truncation is floor).
inline void cell_of(const float g[3], int64_t cell[3]) {
  for (int a = 0; a < 3; ++a) cell[a] = static_cast<int64_t>(g[a] * (1.0f / MacroCellGrid::kCell));
}

inline bool in_cell(const Lattice& L, int64_t k, const int64_t cell[3]) {
  float g[3];
  int64_t c[3];
  L.at(k, g);
  cell_of(g, c);
  return c[0] == cell[0] && c[1] == cell[1] && c[2] == cell[2];
}

// Walks the macro cells a ray crosses (a 3-D DDA, Amanatides & Woo, in units of the lattice
// index k) and marches the samples of the visible ones. A sample is skipped only when its
// float position is verified to lie in an invisible cell: positions are monotone in k on every
// axis and a cell is a box, so checking the two ends of a cell's run proves every sample between
// them. The ends are found exactly, so consecutive invisible cells skip without a gap.
template <typename March>
bool march_through_cells(const MacroCellGrid& cells, const Lattice& L, int64_t first, int64_t last,
                         RenderStats& stats, March march) {
  constexpr double M = MacroCellGrid::kCell;
  float g[3];
  int64_t cell[3];
  L.at(first, g);
  cell_of(g, cell);
  double next[3], delta[3];
  int step[3];
  for (int a = 0; a < 3; ++a) {
    if (L.dg[a] == 0) {
      next[a] = delta[a] = std::numeric_limits<double>::infinity();
      step[a] = 0;
      continue;
    }
    step[a] = L.dg[a] > 0 ? 1 : -1;
    double boundary = static_cast<double>(cell[a] + (step[a] > 0 ? 1 : 0)) * M;
    next[a] = (boundary - L.g0[a]) / L.dg[a];
    delta[a] = M / std::fabs(static_cast<double>(L.dg[a]));
  }
  const Vec3i& lo = cells.first();
  const Vec3i hi = cells.first() + cells.count();
  int64_t k = first;      // first sample not yet marched or skipped
  int64_t entry = first;  // estimated first sample of the current cell
  while (k <= last) {
    const int axis = next[0] <= next[1] ? (next[0] <= next[2] ? 0 : 2) : (next[1] <= next[2] ? 1 : 2);
    const double exit = next[axis];
    // Estimated last sample of the cell; clamp before converting (exit may be infinite).
    const int64_t last_in = static_cast<int64_t>(std::min(std::ceil(exit) - 1, static_cast<double>(last)));
    const bool inside_grid = lo.x <= cell[0] && cell[0] < hi.x && lo.y <= cell[1] && cell[1] < hi.y &&
                             lo.z <= cell[2] && cell[2] < hi.z;
    if (inside_grid && !cells.visible(cell[0], cell[1], cell[2])) {
      // The cell's exact first and last samples, found from the estimates by checking float
      // positions (the estimates are off by at most a sample or two).
      int64_t s0 = std::max(k, entry), s1 = last_in;
      bool found0 = s0 <= s1 && in_cell(L, s0, cell), found1 = false;
      if (found0) {
        for (int i = 0; i < 2 && s0 > k && in_cell(L, s0 - 1, cell); ++i) --s0;
      } else {
        for (int i = 0; i < 2 && !found0 && s0 < s1; ++i) found0 = in_cell(L, ++s0, cell);
      }
      if (found0) {
        found1 = in_cell(L, s1, cell);
        if (found1) {
          for (int i = 0; i < 2 && s1 < last && in_cell(L, s1 + 1, cell); ++i) ++s1;
        } else {
          for (int i = 0; i < 2 && !found1 && s1 > s0; ++i) found1 = in_cell(L, --s1, cell);
        }
      }
      if (found0 && found1) {
        if (s0 > k && march(k, s0 - 1)) return true;
        stats.samples_skipped += s1 - s0 + 1;
        k = s1 + 1;
      }
    }
    if (!(exit <= static_cast<double>(last))) break;  // the ray leaves the brick in this cell
    entry = static_cast<int64_t>(std::ceil(exit));
    cell[axis] += step[axis];
    next[axis] += delta[axis];
  }
  return k <= last && march(k, last);
}

// A marcher walks runs of samples; its State accumulates one ray.
template <typename T>
struct ScalarMarcher {
  using State = RayState;
  ScalarSampler<T> sampler;
  bool march(const MarchContext& c, const Lattice& L, const float light[3], int64_t k, int64_t end, State& s,
             int64_t& samples) const {
    return march_scalar(c, sampler, L, light, k, end, s, samples);
  }
  static RayState finish(const State& s) { return s; }
};

#ifdef SCRIM_HAVE_AVX2_MARCHER
template <typename T>
struct Avx2Marcher {
  using State = SimdRay;
  SimdSampler<T> sampler;
  bool march(const MarchContext& c, const Lattice& L, const float light[3], int64_t k, int64_t end, State& s,
             int64_t& samples) const {
    return march_avx2(c, sampler, L, light, k, end, s, samples);
  }
  static RayState finish(const State& s) {
    RayState out;
    s.finish(out);
    return out;
  }
};
#endif

template <typename Marcher>
void render_tile(const MarchContext& c, const Marcher& marcher, const scene::Camera& camera, const volume::Grid& grid,
                 double step, image::Image& out, const Rect& tile, RenderStats& stats) {
  for (int y = tile.y0; y < tile.y1; ++y) {
    float* px = out.row(y) + 4 * (tile.x0 - out.rect().x0);
    for (int x = tile.x0; x < tile.x1; ++x, px += 4) {
      scene::Ray ray = camera.pixel_ray(x, y);
      Vec3d g0 = grid.index(ray.origin);
      Vec3d dg = ray.direction * step / grid.spacing;
      Lattice L{{static_cast<float>(g0.x), static_cast<float>(g0.y), static_cast<float>(g0.z)},
                {static_cast<float>(dg.x), static_cast<float>(dg.y), static_cast<float>(dg.z)}};
      RayState result;
      int64_t first, last;
      if (sample_range(c, L, ray.t_min == 0, first, last)) {
        ++stats.rays;
        const float light[3] = {static_cast<float>(-ray.direction.x), static_cast<float>(-ray.direction.y),
                                static_cast<float>(-ray.direction.z)};
        typename Marcher::State state;
        auto march = [&](int64_t from, int64_t to) {
          return marcher.march(c, L, light, from, to, state, stats.samples);
        };
        const bool done = c.cells ? march_through_cells(*c.cells, L, first, last, stats, march) : march(first, last);
        stats.rays_terminated += done;
        result = Marcher::finish(state);
      }
      px[0] = result.r;
      px[1] = result.g;
      px[2] = result.b;
      px[3] = 1 - result.t;
    }
  }
}

}  // namespace

Box3d whole_volume_box(const volume::Grid& grid) { return {{0, 0, 0}, Vec3d(grid.dims - Vec3i{1, 1, 1})}; }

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
  Rect rect = owned_.empty() || grid.dims.x < 2 || grid.dims.y < 2 || grid.dims.z < 2 ? Rect{}
                                                                                      : camera.screen_rect(world);
  out.image = image::Image(camera.width(), camera.height(), rect, image::Image::Uninitialised{});
  out.depth = camera.depth_range(world).first;
  if (rect.empty()) return out;

  const double unit = settings_.opacity_unit_distance.value_or(min_component(grid.spacing));
  ClassificationTable table(tf_, step_world_, unit);
  std::optional<MacroCellGrid> cells;
  if (settings_.empty_space_skipping) {
    cells.emplace(data_, owned_);
    // Where the transfer function leaves no cell invisible, walking cells would only cost.
    if (cells->classify(table) == cells->cell_count()) cells.reset();
  }
  std::vector<float> specular(kSpecularEntries);
  for (int i = 0; i < kSpecularEntries; ++i)
    specular[static_cast<std::size_t>(i)] = static_cast<float>(
        std::pow(static_cast<double>(i) / (kSpecularEntries - 1), settings_.lighting.specular_power));

  MarchContext c{};
  for (int a = 0; a < 3; ++a) {
    c.lo[a] = static_cast<float>(owned_.lo[a]);
    c.hi[a] = static_cast<float>(owned_.hi[a]);
    c.inv_two_spacing[a] = static_cast<float>(0.5 / grid.spacing[a]);
    c.grid_max[a] = static_cast<float>(grid.dims[a] - 1);
  }
  c.table = &table;
  c.cells = cells ? &*cells : nullptr;
  c.min_transmittance = settings_.ert_threshold >= 1 ? -1.0f : static_cast<float>(1 - settings_.ert_threshold);
  c.shade = settings_.shade;
  c.ambient = static_cast<float>(settings_.lighting.ambient);
  c.diffuse = static_cast<float>(settings_.lighting.diffuse);
  c.specular = static_cast<float>(settings_.lighting.specular);
  c.specular_table = specular.data();

  const int tiles_x = (rect.width() + kTile - 1) / kTile, tiles_y = (rect.height() + kTile - 1) / kTile;
  const int tiles = tiles_x * tiles_y;
  const int threads = settings_.threads > 0 ? settings_.threads : omp_get_max_threads();
  int64_t rays = 0, samples = 0, skipped = 0, terminated = 0;
  auto run = [&](const auto& marcher) {
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) reduction(+ : rays, samples, skipped, terminated)
    for (int i = 0; i < tiles; ++i) {
      int tx = i % tiles_x, ty = i / tiles_x;
      Rect tile{rect.x0 + tx * kTile, rect.y0 + ty * kTile, std::min(rect.x1, rect.x0 + (tx + 1) * kTile),
                std::min(rect.y1, rect.y0 + (ty + 1) * kTile)};
      RenderStats s;
      render_tile(c, marcher, camera, grid, step_world_, out.image, tile, s);
      rays += s.rays;
      samples += s.samples;
      skipped += s.samples_skipped;
      terminated += s.rays_terminated;
    }
  };
  const Vec3i n = data_.extent();
  const Box3i& region = data_.region();
  volume::dispatch(data_.type(), [&](auto t) {
    using T = decltype(t);
#ifdef SCRIM_HAVE_AVX2_MARCHER
    // 32-bit gather offsets: the SIMD marcher takes bricks of fewer than 2³¹ voxels.
    if constexpr (sizeof(T) <= 4) {
      if (data_.voxel_count() < (int64_t{1} << 31) - 2 * (n.x * n.y + n.x)) {
        SimdSampler<T> s{reinterpret_cast<const unsigned char*>(data_.data<T>()),
                         static_cast<int>(n.x),
                         static_cast<int>(n.x * n.y),
                         _mm256_set1_epi32(static_cast<int>(region.lo.x)),
                         _mm256_set1_epi32(static_cast<int>(region.lo.y)),
                         _mm256_set1_epi32(static_cast<int>(region.lo.z))};
        run(Avx2Marcher<T>{s});
        return;
      }
    }
#endif
    run(ScalarMarcher<T>{{data_.data<T>(), n.x, n.x * n.y, {region.lo.x, region.lo.y, region.lo.z}}});
  });
  out.stats = {rays, samples, skipped, terminated, clock.seconds()};
  return out;
}

}  // namespace scrim::render
