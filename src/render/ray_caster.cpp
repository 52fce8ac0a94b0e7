#include "scrim/render/ray_caster.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <exception>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "lattice.hpp"
#include "row_pairs.hpp"
#include "march_packet.hpp"
#include "scrim/image/sparse_image.hpp"
#include "march_scalar.hpp"
#include "scrim/render/macro_cells.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/timer.hpp"
#include "scrim/render/classification.hpp"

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

// A marcher walks runs of samples; its State accumulates one ray.
template <typename T>
struct ScalarMarcher {
  using State = RayState;
  ScalarSampler<T> sampler;
  bool march(const MarchContext& c, const Lattice& L, const float light[3], int64_t k, int64_t end, State& s,
             RenderStats& stats, float exponent) const {
    return march_scalar(c, sampler, L, light, k, end, s, stats, exponent);
  }
  static RayState finish(const State& s) { return s; }
};


// Sets up pixel (x, y)'s ray through the owned box (c.lo, c.hi).
PixelRay setup_ray(const MarchContext& c, const scene::Camera& camera, const volume::Grid& grid, double step,
                   bool slices, int x, int y) {
  scene::Ray ray = camera.pixel_ray(x, y);
  Vec3d g0 = grid.index(ray.origin);
  Vec3d dg = ray.direction * step / grid.spacing;
  PixelRay p{};
  p.exponent = 1;
  if (slices) {
    // Plane j at view depth j·Δs lies at t_j = (j·Δs − z_origin) / cos θ on this ray.
    const double cos_theta = dot(ray.direction, camera.forward());
    const double z_origin = dot(ray.origin - camera.eye(), camera.forward());
    g0 = g0 - ray.direction * (z_origin / cos_theta) / grid.spacing;
    dg = dg / cos_theta;
    p.exponent = static_cast<float>(1 / cos_theta);
  }
  for (int a = 0; a < 3; ++a) {
    p.g0[a] = static_cast<float>(g0[a]);
    p.dg[a] = static_cast<float>(dg[a]);
    p.light[a] = static_cast<float>(-ray.direction[a]);
  }
  const Lattice L{{p.g0[0], p.g0[1], p.g0[2]}, {p.dg[0], p.dg[1], p.dg[2]}};
  if (!sample_range(c, L, ray.t_min == 0, p.first, p.last)) {
    p.first = 1;
    p.last = 0;
  }
  return p;
}

// Pixel (x, y)'s ray: from the frame's ray table when there is one, else set up now.
PixelRay pixel_ray(const MarchContext& c, const scene::Camera& camera, const volume::Grid& grid, double step,
                   const Slices* slices, const RayTable* table, int x, int y) {
  if (table)
    return table->rays[static_cast<std::size_t>(int64_t{y - table->rect.y0} * table->rect.width() + (x - table->rect.x0))];
  return setup_ray(c, camera, grid, step, slices != nullptr, x, y);
}

template <typename Marcher>
void render_tile(const MarchContext& c, const Marcher& marcher, const scene::Camera& camera, const volume::Grid& grid,
                 double step, const Slices* slices, const uint8_t* hidden, const RayTable* table, image::Image& out,
                 const Rect& tile, RenderStats& stats) {
  for (int y = tile.y0; y < tile.y1; ++y) {
    float* px = out.row(y) + 4 * (tile.x0 - out.rect().x0);
    for (int x = tile.x0; x < tile.x1; ++x, px += 4) {
      if (hidden && hidden[int64_t{y} * out.width() + x]) {
        px[0] = px[1] = px[2] = px[3] = 0;
        continue;
      }
      const PixelRay p = pixel_ray(c, camera, grid, step, slices, table, x, y);
      const Lattice L{{p.g0[0], p.g0[1], p.g0[2]}, {p.dg[0], p.dg[1], p.dg[2]}};
      RayState result;
      int64_t first = p.first, last = p.last;
      if (slices) {
        first = std::max(first, slices->first);
        last = std::min(last, slices->last - 1);
      }
      if (first <= last) {
        ++stats.rays;
        typename Marcher::State state;
        const bool done = marcher.march(c, L, p.light, first, last, state, stats, p.exponent);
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

#ifdef SCRIM_HAVE_SIMD_MARCHER
// The tile in packets of 4 × (W / 4) pixels, one ray per lane (march_packet.hpp).
template <typename T, typename S>
void render_tile_packets(const MarchContext& c, const SimdSampler<T, S>& sampler, const scene::Camera& camera,
                         const volume::Grid& grid, double step, const Slices* slices, const uint8_t* hidden,
                         const RayTable* table, image::Image& out, const Rect& tile, RenderStats& stats) {
  constexpr int W = S::W, kPacketWidth = 4, kPacketHeight = W / kPacketWidth;
  enum { kG0 = 0, kDg = 3, kLight = 6, kExponent = 9, kFirst, kLast, kFields };
  PixelRay own[W];  // the rays set up here when there is no ray table
  for (int y0 = tile.y0; y0 < tile.y1; y0 += kPacketHeight)
    for (int x0 = tile.x0; x0 < tile.x1; x0 += kPacketWidth) {
      // First each lane's samples (most pixels of a thin slab have none in it), then the rest
      // of the lanes' rays, only for a packet with some samples.
      const PixelRay* ray[W];
      int64_t first[W], last[W];
      int64_t k0 = std::numeric_limits<int64_t>::max(), k1 = std::numeric_limits<int64_t>::min();
      for (int l = 0; l < W; ++l) {
        const int x = x0 + l % kPacketWidth, y = y0 + l / kPacketWidth;
        first[l] = 1;
        last[l] = 0;
        ray[l] = nullptr;
        if (x >= tile.x1 || y >= tile.y1 || (hidden && hidden[int64_t{y} * out.width() + x])) continue;
        if (table) {
          ray[l] = &table->rays[static_cast<std::size_t>(int64_t{y - table->rect.y0} * table->rect.width() + (x - table->rect.x0))];
        } else {
          own[l] = setup_ray(c, camera, grid, step, slices != nullptr, x, y);
          ray[l] = &own[l];
        }
        const int64_t f = slices ? std::max(ray[l]->first, slices->first) : ray[l]->first;
        const int64_t e = slices ? std::min(ray[l]->last, slices->last - 1) : ray[l]->last;
        if (f > e) continue;
        first[l] = f;
        last[l] = e;
        k0 = std::min(k0, f);
        k1 = std::max(k1, e);
        ++stats.rays;
      }
      PacketState<S> state;
      if (k0 <= k1) {
        Packet<S> packet;
        alignas(64) float lane[kFields][W];
        for (int l = 0; l < W; ++l) {
          const bool some = first[l] <= last[l];
          // A lane without samples gets finite values: masked lanes still compute (0 · NaN is NaN).
          for (int a = 0; a < 3; ++a) {
            lane[kG0 + a][l] = some ? ray[l]->g0[a] : 0.0f;
            lane[kDg + a][l] = some ? ray[l]->dg[a] : 0.0f;
            lane[kLight + a][l] = some ? ray[l]->light[a] : 0.0f;
          }
          lane[kExponent][l] = some ? ray[l]->exponent : 1.0f;
          lane[kFirst][l] = some ? static_cast<float>(first[l] - k0) : 1.0f;
          lane[kLast][l] = some ? static_cast<float>(last[l] - k0) : 0.0f;
        }
        for (int a = 0; a < 3; ++a) {
          packet.g0[a] = S::load(lane[kG0 + a]);
          packet.dg[a] = S::load(lane[kDg + a]);
          packet.light[a] = S::load(lane[kLight + a]);
        }
        packet.exponent = S::load(lane[kExponent]);
        packet.first = S::load(lane[kFirst]);
        packet.last = S::load(lane[kLast]);
        packet.restep = c.restep;
        packet.k0 = k0;
        packet.k1 = k1;
        stats.rays_terminated += std::popcount(march_packet(c, sampler, packet, state, stats));
      }
      alignas(64) float r[W], g[W], b[W], t[W];
      S::store(r, state.r);
      S::store(g, state.g);
      S::store(b, state.b);
      S::store(t, state.t);
      for (int l = 0; l < W; ++l) {
        const int x = x0 + l % kPacketWidth, y = y0 + l / kPacketWidth;
        if (x >= tile.x1 || y >= tile.y1) continue;
        float* px = out.row(y) + 4 * (x - out.rect().x0);
        px[0] = r[l];
        px[1] = g[l];
        px[2] = b[l];
        px[3] = 1 - t[l];
      }
    }
}
#endif

}  // namespace

std::vector<std::string> available_marchers() {
  std::vector<std::string> paths;
#ifdef SCRIM_HAVE_AVX512
  paths.push_back("avx512");
#endif
#ifdef SCRIM_HAVE_AVX2
  paths.push_back("avx2");
#endif
  paths.push_back("scalar");
  return paths;
}

std::string marcher_path(const std::string& requested) {
  std::vector<std::string> paths = available_marchers();
  if (requested == "auto") return paths.front();
  if (std::find(paths.begin(), paths.end(), requested) != paths.end()) return requested;
  std::string list;
  for (const std::string& p : paths) list += (list.empty() ? "" : ", ") + p;
  throw Error(cat("--simd ", requested, " is not in this build (compiled for this CPU with -march=native); it has ",
                  list, " — use --simd auto"));
}

namespace {

// The marcher `requested` resolves to, without throwing for one this build lacks (render() does).
std::string marcher_path_or_scalar(const std::string& requested) {
  const std::vector<std::string> paths = available_marchers();
  if (requested == "auto") return paths.front();
  return std::find(paths.begin(), paths.end(), requested) != paths.end() ? requested : "scalar";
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
  check_data();
  if (settings.empty_space_skipping && !owned.empty()) cells_ = std::make_shared<const MacroCellGrid>(data, owned);
  // The SIMD marcher reads a cell's voxels four at a time from rows interleaved in pairs.
  if (marcher_path_or_scalar(settings.simd) != "scalar" && !owned.empty() && RowPairs::fits(data))
    row_pairs_ = std::make_shared<const RowPairs>(data, settings.threads);
  set_transfer_function(tf);
  specular_.resize(kSpecularEntries);
  for (int i = 0; i < kSpecularEntries; ++i)
    specular_[static_cast<std::size_t>(i)] = static_cast<float>(
        std::pow(static_cast<double>(i) / (kSpecularEntries - 1), settings_.lighting.specular_power));
}

RayCaster::RayCaster(const volume::Volume& data, const Box3d& owned, const RayCaster& like)
    : data_(data),
      owned_(owned),
      tf_(like.tf_),
      settings_(like.settings_),
      step_world_(like.step_world_),
      table_(like.table_),
      specular_(like.specular_) {
  check_data();
  if (settings_.empty_space_skipping && !owned.empty()) cells_ = std::make_shared<const MacroCellGrid>(data, owned);
  if (&data == &like.data_)
    row_pairs_ = like.row_pairs_;
  else if (marcher_path_or_scalar(settings_.simd) != "scalar" && !owned.empty() && RowPairs::fits(data))
    row_pairs_ = std::make_shared<const RowPairs>(data, settings_.threads);
  classify_cells();
}

void RayCaster::check_data() const {
  const Box3i need = required_region(owned_, data_.grid(), settings_.shade);
  if (!owned_.empty() && !data_.region().contains(need))
    throw InternalError(cat("brick data ", data_.region(), " does not hold the voxels ", need,
                            " that rendering the box ", owned_, " reads"));
}

void RayCaster::set_transfer_function(const scene::TransferFunction& tf) {
  tf_ = tf;
  const double unit = settings_.opacity_unit_distance.value_or(min_component(data_.grid().spacing));
  table_ = std::make_shared<const ClassificationTable>(tf_, step_world_, unit);
  classify_cells();
}

void RayCaster::classify_cells() {
  visibility_.clear();
  if (cells_) {
    visibility_ = cells_->classify(*table_);
    // Testing a step's cells costs about an eighth of sampling it: below a fifth of the cells
    // invisible, skipping cannot pay for itself.
    const auto invisible = std::count(visibility_.begin(), visibility_.end(), 0);
    if (5 * invisible < cells_->cell_count()) visibility_.clear();
  }
}

Rect expected_rect(const volume::Grid& grid, const Box3d& owned, const scene::Camera& camera) {
  if (owned.empty() || grid.dims.x < 2 || grid.dims.y < 2 || grid.dims.z < 2) return Rect{};
  return camera.screen_rect(Box3d{grid.world(owned.lo), grid.world(owned.hi)});
}

RayTable RayCaster::ray_table(const scene::Camera& camera, bool slices) const {
  const volume::Grid& grid = data_.grid();
  RayTable table;
  table.rect = expected_rect(grid, owned_, camera);
  table.slices = slices;
  table.rays.resize(static_cast<std::size_t>(table.rect.area()));
  MarchContext c{};
  for (int a = 0; a < 3; ++a) {
    c.lo[a] = static_cast<float>(owned_.lo[a]);
    c.hi[a] = static_cast<float>(owned_.hi[a]);
  }
  const Rect& r = table.rect;
  const int threads = settings_.threads > 0 ? settings_.threads : omp_get_max_threads();
#pragma omp parallel for schedule(dynamic, 8) num_threads(threads)
  for (int y = r.y0; y < r.y1; ++y)
    for (int x = r.x0; x < r.x1; ++x)
      table.rays[static_cast<std::size_t>(int64_t{y - r.y0} * r.width() + (x - r.x0))] =
          setup_ray(c, camera, grid, step_world_, slices, x, y);
  return table;
}

PartialImage RayCaster::render(const scene::Camera& camera, const std::function<void()>& progress,
                               const std::optional<Slices>& slices, const uint8_t* hidden, const RayTable* ray_table) const {
  if (ray_table && (ray_table->slices != slices.has_value() || ray_table->rect != expected_rect(data_.grid(), owned_, camera)))
    throw InternalError("RayCaster::render given a ray table of another camera or mode");
  Stopwatch clock;
  const volume::Grid& grid = data_.grid();
  PartialImage out;
  Box3d world{grid.world(owned_.lo), grid.world(owned_.hi)};
  Rect rect = expected_rect(grid, owned_, camera);
  if (slices && !rect.empty()) {
    const double near = static_cast<double>(slices->first) * step_world_;
    const double far = static_cast<double>(slices->last - 1) * step_world_;
    rect = slices->first >= slices->last ? Rect{} : intersect(rect, slab_screen_rect(camera, world, near, far));
    if (rect.empty()) rect = Rect{};
  }
  out.image = image::Image(camera.width(), camera.height(), rect, image::Image::Uninitialised{});
  out.depth = camera.depth_range(world).first;
  if (rect.empty()) return out;

  const ClassificationTable& table = *table_;
  const std::vector<int>& visibility = visibility_;
  const std::vector<float>& specular = specular_;

  MarchContext c{};
  for (int a = 0; a < 3; ++a) {
    c.lo[a] = static_cast<float>(owned_.lo[a]);
    c.hi[a] = static_cast<float>(owned_.hi[a]);
    c.inv_two_spacing[a] = static_cast<float>(0.5 / grid.spacing[a]);
    c.grid_max[a] = static_cast<float>(grid.dims[a] - 1);
  }
  c.table = &table;
  c.visibility = visibility.empty() ? nullptr : visibility.data();
  if (cells_) {
    for (int a = 0; a < 3; ++a) c.cell_first[a] = static_cast<float>(cells_->first()[a]);
    c.cell_stride_y = static_cast<float>(cells_->count().x);
    c.cell_stride_z = static_cast<float>(cells_->count().x * cells_->count().y);
  }
  c.min_transmittance = settings_.ert_threshold >= 1 ? -1.0f : static_cast<float>(1 - settings_.ert_threshold);
  c.shade = settings_.shade;
  c.ambient = static_cast<float>(settings_.lighting.ambient);
  c.diffuse = static_cast<float>(settings_.lighting.diffuse);
  c.specular = static_cast<float>(settings_.lighting.specular);
  c.specular_table = specular.data();

  const int tiles_x = (rect.width() + kTile - 1) / kTile, tiles_y = (rect.height() + kTile - 1) / kTile;
  const int tiles = tiles_x * tiles_y;
  std::vector<Rect> shown(static_cast<std::size_t>(tiles));  // each tile's footprint
  std::vector<int32_t> row_active(static_cast<std::size_t>(rect.height()), 0);
  const int threads = settings_.threads > 0 ? settings_.threads : omp_get_max_threads();
  int64_t rays = 0, samples = 0, skipped = 0, jumped = 0, terminated = 0;
  const Slices* slice_ptr = slices ? &*slices : nullptr;
  // Off the view axis, slices need each sample's opacity re-corrected.
  c.restep = slices && !camera.orthographic();
  // An exception must not leave the parallel region (that terminates the process): the first
  // one that `progress` (DSRB's scheduler, a compositing step) throws is kept, later progress
  // calls are skipped, and it is rethrown after the region.
  std::exception_ptr progress_failure;
  auto run = [&](const auto& render_one) {
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) reduction(+ : rays, samples, skipped, jumped, terminated)
    for (int i = 0; i < tiles; ++i) {
      int tx = i % tiles_x, ty = i / tiles_x;
      Rect tile{rect.x0 + tx * kTile, rect.y0 + ty * kTile, std::min(rect.x1, rect.x0 + (tx + 1) * kTile),
                std::min(rect.y1, rect.y0 + (ty + 1) * kTile)};
      RenderStats s;
      render_one(tile, s);
      // What the tile shows, read while it is still in cache: the tight rect's share of it, and its
      // rows' counts (tiles of the same rows run on other threads).
      int32_t counts[kTile];
      shown[static_cast<std::size_t>(i)] = image::active_bounds(out.image, tile, counts);
      for (int y = tile.y0; y < tile.y1; ++y)
        if (counts[y - tile.y0] > 0)
          std::atomic_ref<int32_t>(row_active[static_cast<std::size_t>(y - rect.y0)]).fetch_add(counts[y - tile.y0], std::memory_order_relaxed);
      // The team's first thread is the calling thread (MPI_THREAD_FUNNELED allows it MPI).
      if (omp_get_thread_num() == 0 && progress && !progress_failure) {  // only thread 0 touches it
        try {
          progress();
        } catch (...) {
          progress_failure = std::current_exception();
        }
      }
      rays += s.rays;
      samples += s.samples;
      skipped += s.samples_skipped;
      jumped += s.samples_jumped;
      terminated += s.rays_terminated;
    }
  };
  const Vec3i n = data_.extent();
  const Box3i& region = data_.region();
  const std::string path = marcher_path(settings_.simd);
  volume::dispatch(data_.type(), [&](auto t) {
    using T = decltype(t);
    // 32-bit gather offsets: the SIMD marchers take bricks of fewer than 2³¹ voxels, and no
    // float64 voxels.
    [[maybe_unused]] const bool simd_fits = sizeof(T) <= 4 && data_.voxel_count() < (int64_t{1} << 31) - 2 * (n.x * n.y + n.x);
#ifdef SCRIM_HAVE_SIMD_MARCHER
    [[maybe_unused]] auto simd_run = [&](auto traits) {
      using S = decltype(traits);
      if constexpr (sizeof(T) <= 4) {
        SimdSampler<T, S> s{reinterpret_cast<const unsigned char*>(data_.data<T>()),
                            row_pairs_ ? row_pairs_->bytes() : nullptr,
                            static_cast<int>(n.x),
                            static_cast<int>(n.x * n.y),
                            S::set1i(static_cast<int>(region.lo.x)),
                            S::set1i(static_cast<int>(region.lo.y)),
                            S::set1i(static_cast<int>(region.lo.z)),
                            S::set1i(static_cast<int>(grid.dims.x - 2)),
                            S::set1i(static_cast<int>(grid.dims.y - 2)),
                            S::set1i(static_cast<int>(grid.dims.z - 2))};
        run([&](const Rect& tile, RenderStats& stats) {
          render_tile_packets(c, s, camera, grid, step_world_, slice_ptr, hidden, ray_table, out.image, tile, stats);
        });
      }
    };
#endif
#ifdef SCRIM_HAVE_AVX512
    if (path == "avx512" && simd_fits) return simd_run(simd::Avx512{});
#endif
#ifdef SCRIM_HAVE_AVX2
    if ((path == "avx2" || path == "avx512") && simd_fits) return simd_run(simd::Avx2{});
#endif
    const ScalarMarcher<T> marcher{{data_.data<T>(),
                                    n.x,
                                    n.x * n.y,
                                    {region.lo.x, region.lo.y, region.lo.z},
                                    {grid.dims.x - 2, grid.dims.y - 2, grid.dims.z - 2}}};
    run([&](const Rect& tile, RenderStats& stats) {
      render_tile(c, marcher, camera, grid, step_world_, slice_ptr, hidden, ray_table, out.image, tile, stats);
    });
  });
  if (progress_failure) std::rethrow_exception(progress_failure);
  // The tight rect: compositors send, receive and blend only what it holds.
  Rect tight;
  for (const Rect& t : shown) tight = bounding(tight, t);
  if (tight != rect) {
    out.image = tight.empty() ? image::Image(camera.width(), camera.height(), Rect{}) : out.image.cropped(tight, threads);
    row_active = tight.empty() ? std::vector<int32_t>{}
                               : std::vector<int32_t>(row_active.begin() + (tight.y0 - rect.y0), row_active.begin() + (tight.y1 - rect.y0));
  }
  out.row_active = std::move(row_active);
  out.stats = {.rays = rays, .samples = samples, .samples_skipped = skipped, .samples_jumped = jumped,
               .rays_terminated = terminated, .seconds = clock.seconds()};
  return out;
}

Slices slices_between(double near, double far, double spacing) {
  if (!(near <= far) || !(spacing > 0)) return {0, 0};
  return {static_cast<int64_t>(std::ceil(near / spacing)), static_cast<int64_t>(std::floor(far / spacing)) + 1};
}

Rect slab_screen_rect(const scene::Camera& camera, const Box3d& box, double near, double far) {
  if (box.empty() || !(near <= far)) return {};
  // The vertices of box ∩ {near ≤ depth ≤ far}: the box's corners inside the slab and where its
  // edges cross the two planes.
  auto depth = [&](const Vec3d& p) { return dot(p - camera.eye(), camera.forward()); };
  std::vector<Vec3d> points;
  for (int c = 0; c < 8; ++c) {
    const Vec3d p = box.corner(c);
    if (near <= depth(p) && depth(p) <= far) points.push_back(p);
  }
  for (int a = 0; a < 8; ++a)
    for (int b = a + 1; b < 8; ++b) {
      if (__builtin_popcount(static_cast<unsigned>(a ^ b)) != 1) continue;  // not an edge
      const Vec3d p = box.corner(a), q = box.corner(b);
      const double dp = depth(p), dq = depth(q);
      for (double plane : {near, far})
        if ((dp - plane) * (dq - plane) < 0) points.push_back(p + (q - p) * ((plane - dp) / (dq - dp)));
    }
  return camera.screen_rect(std::span<const Vec3d>(points));
}

std::vector<OpacitySample> RayCaster::opacity_samples(const scene::Camera& camera, double px, double py) const {
  std::vector<OpacitySample> out;
  if (owned_.empty()) return out;
  const volume::Grid& grid = data_.grid();
  const scene::Ray ray = camera.ray(px, py);
  const Vec3d g0 = grid.index(ray.origin), dg = ray.direction * step_world_ / grid.spacing;
  const Lattice L{{static_cast<float>(g0.x), static_cast<float>(g0.y), static_cast<float>(g0.z)},
                  {static_cast<float>(dg.x), static_cast<float>(dg.y), static_cast<float>(dg.z)}};
  MarchContext c{};
  for (int a = 0; a < 3; ++a) {
    c.lo[a] = static_cast<float>(owned_.lo[a]);
    c.hi[a] = static_cast<float>(owned_.hi[a]);
  }
  int64_t first, last;
  if (!sample_range(c, L, ray.t_min == 0, first, last)) return out;
  const Vec3i n = data_.extent();
  const Box3i& region = data_.region();
  volume::dispatch(data_.type(), [&](auto t) {
    using T = decltype(t);
    const ScalarSampler<T> sample{data_.data<T>(), n.x, n.x * n.y, {region.lo.x, region.lo.y, region.lo.z},
                                  {grid.dims.x - 2, grid.dims.y - 2, grid.dims.z - 2}};
    for (int64_t k = first; k <= last; ++k) {
      float g[3];
      L.at(k, g);
      const float a = table_->classify(sample(g[0], g[1], g[2])).a;
      if (a > 0) out.push_back({static_cast<float>(static_cast<double>(k) * step_world_), a});
    }
  });
  return out;
}

}  // namespace scrim::render
