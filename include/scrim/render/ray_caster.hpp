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

struct RenderStats {
  int64_t rays = 0;             // pixels whose ray meets the brick
  int64_t samples = 0;          // samples classified
  int64_t samples_skipped = 0;  // lattice samples skipped as empty space
  int64_t rays_terminated = 0;  // rays stopped early by ERT
  double seconds = 0;
};

// A brick's rendering: its pixels (inside the rect its box projects to), its depth (nearest
// distance of the box along the view axis — informative; visibility order comes from the
// k-d tree) and what it cost.
struct PartialImage {
  image::Image image;
  double depth = 0;
  RenderStats stats;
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

class RayCaster {
 public:
  // `data` must hold required_region(owned, ...). `owned` is in global voxel coordinates.
  RayCaster(const volume::Volume& data, const Box3d& owned, const scene::TransferFunction& tf,
            const scene::RenderSettings& settings);

  // `progress`, when given, is called now and then from the calling thread while the tiles are
  // rendered (DSRB's colocated scheduler serves other ranks from it).
  PartialImage render(const scene::Camera& camera, const std::function<void()>& progress = {}) const;

 private:
  const volume::Volume& data_;
  Box3d owned_;
  scene::TransferFunction tf_;
  scene::RenderSettings settings_;
  double step_world_;
  std::shared_ptr<const MacroCellGrid> cells_;  // value ranges of the brick's macro cells (built once)
};

}  // namespace scrim::render
