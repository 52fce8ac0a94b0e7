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
  const MacroCellGrid* cells;  // null: no empty-space skipping
  float min_transmittance;     // early ray termination when transmittance ≤ this (−1: off)
  bool shade;
  float ambient, diffuse, specular;
  const float* specular_table;  // x^power for x = i / (kSpecularEntries − 1)
  float inv_two_spacing[3];
  float grid_max[3];  // dims − 1: gradient samples are clamped to the whole grid
};

constexpr int kSpecularEntries = 1024;

// Front-to-back accumulation state of one ray: premultiplied colour and transmittance
// T = Π (1 − α); the pixel's alpha is 1 − T.
struct RayState {
  float r = 0, g = 0, b = 0, t = 1;
};

}  // namespace scrim::render
