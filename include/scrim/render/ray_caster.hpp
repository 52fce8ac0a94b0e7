// RayCaster: CPU direct volume rendering of one brick (or of the whole volume) on the global
// sample lattice.
//
// For each pixel centre a ray is cast from the camera's fixed per-pixel origin; sample k lies
// at t = k·Δs, Δs = step × (smallest voxel spacing). The brick takes exactly the lattice samples
// whose position falls in its owned half-open box [lo, hi) (global voxel coordinates), classifies
// them with the transfer function (trilinear interpolation, opacity corrected for Δs), and
// accumulates front to back in premultiplied RGBA. Bricks that tile the volume and are
// composited in visibility order therefore give the whole render, with no seams.
//
// Optional: early ray termination, empty-space skipping (macro cells; never changes the image),
// Blinn-Phong headlight shading from central-difference gradients. Pixels are rendered in tiles
// by OpenMP threads with dynamic scheduling; each pixel's result is independent of the thread
// count.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <memory>
#include <string>
#include <vector>

#include "scrim/base/box.hpp"
#include "scrim/image/image.hpp"
#include "scrim/scene/camera.hpp"
#include "scrim/scene/scene.hpp"
#include "scrim/scene/transfer_function.hpp"
#include "scrim/volume/volume.hpp"

namespace scrim::render {

class MacroCellGrid;
class ClassificationTable;
class RowPairs;

struct RenderStats {
  int64_t rays = 0;             // pixels whose ray meets the brick
  int64_t samples = 0;          // samples classified
  int64_t samples_skipped = 0;  // lattice samples skipped as empty space
  int64_t samples_jumped = 0;   // of those, the ones an empty-space jump passed without a look
  int64_t rays_terminated = 0;  // rays stopped early by ERT
  double seconds = 0;
};

// A brick's rendering: its pixels, its depth (nearest distance of the box along the view axis —
// informative; visibility order comes from the k-d tree) and what it cost. The image's rect is
// tight: the bounding box of its pixels with alpha > 0, found tile by tile while rendering (empty
// when every pixel is transparent); it lies inside the rect the box projects to
// (expected_rect). `row_active` counts those pixels in each row of it, for compositors that
// balance their regions by work.
struct PartialImage {
  image::Image image;
  double depth = 0;
  RenderStats stats;
  std::vector<int32_t> row_active;  // by row of image.rect(), from its y0
};

// The ray marchers this build has, widest first: some of avx512, avx2, and always scalar.
std::vector<std::string> available_marchers();
// The marcher `requested` (auto, avx512, avx2, scalar) resolves to; throws Error if absent.
std::string marcher_path(const std::string& requested);

// The screen rect a brick's partial image covers: what the box `owned` (global voxel
// coordinates) projects to; empty for an empty box or a volume too thin to sample. Every rank
// can compute it for every brick, before rendering.
Rect expected_rect(const volume::Grid& grid, const Box3d& owned, const scene::Camera& camera);

// Index box a whole volume owns: [0, dims − 1) on each axis.
Box3d whole_volume_box(const volume::Grid& grid);

// Voxels a brick's data must hold around its owned box: 1 for trilinear interpolation, 2 with
// shading (central differences one voxel away), as a box of global voxel indices.
Box3i required_region(const Box3d& owned, const volume::Grid& grid, bool shade);

// View-aligned slices (the slice-based renderer of ch. 3): instead of at t = k·Δs along each
// ray, samples lie on the planes perpendicular to the view direction at view depth z_j = j·Δs
// — on pixel (x, y)'s ray at t_j = (z_j − z_origin) / cos θ — and only planes first ≤ j < last
// are taken. Opacity is corrected for each pixel's real step Δs / cos θ. For an orthographic
// camera the planes are exactly the ray caster's lattice.
struct Slices {
  int64_t first = std::numeric_limits<int64_t>::min(), last = std::numeric_limits<int64_t>::max();
};

// Plane indices [first, last) whose depths z_j = j·spacing lie in [near, far] (view depths).
Slices slices_between(double near, double far, double spacing);

// The screen rect of the part of `box` (world) between view depths near and far: the bounds of
// the projected vertices of that convex piece (one pixel of margin), clipped to the image.
Rect slab_screen_rect(const scene::Camera& camera, const Box3d& box, double near, double far);

// One sample along a ray: its distance t along the ray and its corrected opacity.
struct OpacitySample {
  float t, alpha;
};

// What a brick's ray through one pixel needs, computed once per camera: its sample lattice,
// the samples inside the brick, the re-correction exponent of view-aligned slices, the light.
struct PixelRay {
  float g0[3], dg[3];
  float exponent, light[3];
  int64_t first, last;  // first > last: the ray misses the brick
};
struct RayTable {
  Rect rect;  // the brick's footprint on the camera's screen
  bool slices = false;
  std::vector<PixelRay> rays;  // row-major over rect
};

// What a RayCaster builds once and every frame reuses (a render session keeps the RayCaster):
// per brick, the macro cells' value ranges and the SIMD marcher's voxel layout (RowPairs); per
// transfer function, the classification table and the macro cells' visibility
// (set_transfer_function rebuilds only these); per camera, the rays (ray_table, which the caller
// may keep while the camera stays). Nothing else outlives a render.
class RayCaster {
 public:
  // `data` must hold required_region(owned, ...) and outlive the RayCaster. `owned` is in global
  // voxel coordinates.
  RayCaster(const volume::Volume& data, const Box3d& owned, const scene::TransferFunction& tf,
            const scene::RenderSettings& settings);

  // Renders `owned` of `data` with the transfer function, settings and classification table of
  // `like` (built once for the many bricks of one rank: blocks rendered in place); shares its
  // SIMD voxel layout when `data` is its data.
  RayCaster(const volume::Volume& data, const Box3d& owned, const RayCaster& like);

  // Renders with `tf` from now on; keeps what depends on the voxels only.
  void set_transfer_function(const scene::TransferFunction& tf);

  // `progress`, when given, is called now and then from the calling thread while the tiles are
  // rendered (DSRB's colocated scheduler serves other ranks from it).
  // With `slices`, samples the view-aligned planes instead (see Slices); the image's rect is
  // then the slab's footprint (slab_screen_rect). `hidden`, when given (width × height bytes,
  // row-major), marks pixels left transparent unrendered: ones that nearer material already
  // hides (depth of field's early termination across slabs).
  // `table`, when given, must be ray_table(camera, slices.has_value()): a depth-of-field frame
  // renders the same rays once per slab, and setting each ray up costs as much as a slab's
  // few samples.
  PartialImage render(const scene::Camera& camera, const std::function<void()>& progress = {},
                      const std::optional<Slices>& slices = {}, const uint8_t* hidden = nullptr,
                      const RayTable* table = nullptr) const;
  RayTable ray_table(const scene::Camera& camera, bool slices) const;

  // The samples with non-zero opacity of pixel (px, py)'s ray (continuous pixel coordinates)
  // inside the owned box, in order, without early termination: what "focus on the feature
  // under this pixel" reads. Bricks' lists merge by t into the whole ray's.
  std::vector<OpacitySample> opacity_samples(const scene::Camera& camera, double px, double py) const;

  // Δs in world units: the sample spacing along rays and between slices.
  double step_world() const { return step_world_; }

 private:
  const volume::Volume& data_;
  Box3d owned_;
  scene::TransferFunction tf_;
  scene::RenderSettings settings_;
  double step_world_;
  std::shared_ptr<const MacroCellGrid> cells_;  // value ranges of the brick's macro cells (built once)
  // What every render of this brick classifies with, built once (a depth-of-field frame renders
  // a brick once per slab).
  std::shared_ptr<const ClassificationTable> table_;
  std::vector<int> visibility_;  // per macro cell; empty: no skipping
  std::shared_ptr<const RowPairs> row_pairs_;  // the SIMD marcher's voxel layout (built once), or null
  std::vector<float> specular_;

  void check_data() const;
  void classify_cells();  // visibility_ from cells_ and table_
};

}  // namespace scrim::render
