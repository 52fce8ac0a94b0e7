// The sample lattice of one ray, in global voxel coordinates, and the context shared by the
// marchers (render-internal).
#pragma once

#include <cmath>
#include <cstdint>

#include "scrim/render/classification.hpp"
#include "scrim/render/macro_cells.hpp"
#include "scrim/scene/scene.hpp"

namespace scrim::render {

// Sample k of a ray sits at g0 + k·dg. One fused multiply-add per axis, the same wherever it
// is evaluated (scalar or SIMD, whole volume or brick), so every brick agrees on every sample.
struct Lattice {
  float g0[3], dg[3];
  void at(int64_t k, float g[3]) const {
    float kf = static_cast<float>(k);
    for (int a = 0; a < 3; ++a) g[a] = std::fma(kf, dg[a], g0[a]);
  }
};

struct MarchContext {
  float lo[3], hi[3];          // the owned box
  const ClassificationTable* table;
  const int* visibility;       // per macro cell (MacroCellGrid::classify); null: no skipping
  float cell_first[3];         // global cell index of the grid's first cell
  float cell_stride_y, cell_stride_z;
  float min_transmittance;     // early ray termination when transmittance ≤ this (−1: off)
  bool restep;                 // opacity re-corrected per pixel (perspective slices): optical entries
  bool shade;
  float ambient, diffuse, specular;
  const float* specular_table;  // x^power for x = i / (kSpecularEntries − 1)
  float inv_two_spacing[3];
  float grid_max[3];  // dims − 1: gradient samples are clamped to the whole grid
};

constexpr int kSpecularEntries = 1024;

// Whether the sample at g (inside the owned box) lies in a visible macro cell. The linear cell
// index is computed in float, as the SIMD marcher does (exact: the grid has < 2²⁴ cells).
inline bool sample_visible(const MarchContext& c, const float g[3]) {
  constexpr float inv = 1.0f / MacroCellGrid::kCell;
  float x = std::floor(g[0] * inv) - c.cell_first[0], y = std::floor(g[1] * inv) - c.cell_first[1],
        z = std::floor(g[2] * inv) - c.cell_first[2];
  float linear = std::fma(z, c.cell_stride_z, std::fma(y, c.cell_stride_y, x));
  return c.visibility[static_cast<int64_t>(linear)] != 0;
}

// Front-to-back accumulation state of one ray: premultiplied colour and transmittance
// T = Π (1 − α); the pixel's alpha is 1 − T.
struct RayState {
  float r = 0, g = 0, b = 0, t = 1;
};

}  // namespace scrim::render
