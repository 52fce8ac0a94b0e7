// The portable marcher: one lattice sample at a time (used where the SIMD one is not built,
// and for float64 volumes and bricks too large for 32-bit gather offsets).
#pragma once

#include <algorithm>
#include <cmath>

#include "lattice.hpp"
#include "opacity_restep.hpp"
#include "scrim/render/ray_caster.hpp"

namespace scrim::render {

// Trilinear interpolation in a brick at global voxel coordinates inside the owned box (so
// 0 ≤ g and floor(g) + 1 is in the brick: no clamping on this path).
template <typename T>
struct ScalarSampler {
  const T* voxels;
  int64_t nx, nxy;  // brick strides
  int64_t lo[3];    // global index of the brick's first voxel
  int64_t last[3];  // dims − 2: the last interpolation cell of the whole grid

  float operator()(float gx, float gy, float gz) const {
    return interpolate(gx, gy, gz, static_cast<int64_t>(gx), static_cast<int64_t>(gy), static_cast<int64_t>(gz));
  }
  // Positions anywhere in [0, dims − 1] (gradient samples): the cell index is held at dims − 2.
  float clamped(float gx, float gy, float gz) const {
    return interpolate(gx, gy, gz, std::min(static_cast<int64_t>(gx), last[0]), std::min(static_cast<int64_t>(gy), last[1]),
                       std::min(static_cast<int64_t>(gz), last[2]));
  }
  float interpolate(float gx, float gy, float gz, int64_t ix, int64_t iy, int64_t iz) const {
    float fx = gx - static_cast<float>(ix), fy = gy - static_cast<float>(iy), fz = gz - static_cast<float>(iz);
    const T* p = voxels + (iz - lo[2]) * nxy + (iy - lo[1]) * nx + (ix - lo[0]);
    float c00 = lerp(p[0], p[1], fx), c10 = lerp(p[nx], p[nx + 1], fx);
    float c01 = lerp(p[nxy], p[nxy + 1], fx), c11 = lerp(p[nxy + nx], p[nxy + nx + 1], fx);
    return lerp(lerp(c00, c10, fy), lerp(c01, c11, fy), fz);
  }
  static float lerp(float a, float b, float t) { return std::fma(t, b - a, a); }
};

// Marches samples k .. end (all inside the owned box). Returns true when the ray terminated.
// With c.restep, the samples are `exponent`·Δs apart (view-aligned slices off the axis).
template <typename Sampler>
bool march_scalar(const MarchContext& c, const Sampler& sample, const Lattice& L, const float light[3],
                  int64_t k, int64_t end, RayState& ray, RenderStats& stats, float exponent = 1) {
  for (; k <= end; ++k) {
    float g[3];
    L.at(k, g);
    if (c.visibility && !sample_visible(c, g)) {
      ++stats.samples_skipped;  // its cell holds nothing the transfer function shows
      continue;
    }
    ++stats.samples;
    const float value = sample(g[0], g[1], g[2]);
    image::Rgba s = c.restep ? restep_optical(c.table->optical(value), exponent) : c.table->classify(value);
    if (!(s.a > 0)) continue;
    if (c.shade) {
      auto clampf = [](float v, float hi) { return std::clamp(v, 0.0f, hi); };
      float gx = sample.clamped(clampf(g[0] + 1, c.grid_max[0]), g[1], g[2]) -
                 sample.clamped(clampf(g[0] - 1, c.grid_max[0]), g[1], g[2]);
      float gy = sample.clamped(g[0], clampf(g[1] + 1, c.grid_max[1]), g[2]) -
                 sample.clamped(g[0], clampf(g[1] - 1, c.grid_max[1]), g[2]);
      float gz = sample.clamped(g[0], g[1], clampf(g[2] + 1, c.grid_max[2])) -
                 sample.clamped(g[0], g[1], clampf(g[2] - 1, c.grid_max[2]));
      gx *= c.inv_two_spacing[0];
      gy *= c.inv_two_spacing[1];
      gz *= c.inv_two_spacing[2];
      // The same fused operations, in the same order, as the SIMD marcher.
      float len2 = std::fma(gx, gx, std::fma(gy, gy, gz * gz));
      float lit = c.ambient, spec = 0;
      if (len2 > 0) {
        // Two-sided headlight: the light and the viewer both sit at the eye.
        float dot = std::fma(gx, light[0], std::fma(gy, light[1], gz * light[2]));
        float ndl = std::min(std::fabs(dot) / std::sqrt(len2), 1.0f);
        lit = std::fma(c.diffuse, ndl, c.ambient);
        spec = c.specular * c.specular_table[static_cast<int>(std::fma(ndl, float(kSpecularEntries - 1), 0.5f))];
      }
      const float as = s.a * spec;
      s = {std::fma(s.r, lit, as), std::fma(s.g, lit, as), std::fma(s.b, lit, as), s.a};
    }
    ray.r = std::fma(ray.t, s.r, ray.r);
    ray.g = std::fma(ray.t, s.g, ray.g);
    ray.b = std::fma(ray.t, s.b, ray.b);
    ray.t *= 1 - s.a;
    if (ray.t <= c.min_transmittance) return true;
  }
  return false;
}

}  // namespace scrim::render
