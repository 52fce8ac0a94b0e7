// The SIMD marcher (AVX2 + FMA): eight consecutive lattice samples of one ray per step.
//
// Per batch: positions by one fma per axis, trilinear interpolation from gathers (8- and 16-bit
// voxels come two per 32-bit gather: the cell's x-neighbours are adjacent in memory), the
// transfer function by one gathered table entry, and front-to-back accumulation through the
// prefix product of (1 − α) across the batch, which replaces the sample-by-sample recurrence
// with three multiply steps. Early ray termination still stops exactly after the first sample
// that brings the transmittance to the threshold.
#pragma once

#if defined(__AVX2__) && defined(__FMA__)
#define SCRIM_HAVE_AVX2_MARCHER 1

#include <immintrin.h>

#include <cstdint>
#include <type_traits>

#include "lattice.hpp"
#include "scrim/render/ray_caster.hpp"

namespace scrim::render {

template <typename T>
struct SimdSampler {
  static_assert(sizeof(T) <= 4, "float64 volumes use the scalar marcher");
  const unsigned char* bytes;  // the brick's voxels
  int nx, nxy;                 // strides in voxels (the brick has < 2³¹ voxels)
  __m256i lo_x, lo_y, lo_z;    // global index of the brick's first voxel

  // The voxel pairs (v[i], v[i+1]) at element offsets idx, as floats.
  void pair(__m256i idx, __m256& first, __m256& second) const {
    if constexpr (sizeof(T) == 1) {
      __m256i v = _mm256_i32gather_epi32(reinterpret_cast<const int*>(bytes), idx, 1);
      if constexpr (std::is_signed_v<T>) {
        first = _mm256_cvtepi32_ps(_mm256_srai_epi32(_mm256_slli_epi32(v, 24), 24));
        second = _mm256_cvtepi32_ps(_mm256_srai_epi32(_mm256_slli_epi32(v, 16), 24));
      } else {
        const __m256i byte = _mm256_set1_epi32(0xff);
        first = _mm256_cvtepi32_ps(_mm256_and_si256(v, byte));
        second = _mm256_cvtepi32_ps(_mm256_and_si256(_mm256_srli_epi32(v, 8), byte));
      }
    } else if constexpr (sizeof(T) == 2) {
      __m256i v = _mm256_i32gather_epi32(reinterpret_cast<const int*>(bytes), idx, 2);
      if constexpr (std::is_signed_v<T>) {
        first = _mm256_cvtepi32_ps(_mm256_srai_epi32(_mm256_slli_epi32(v, 16), 16));
        second = _mm256_cvtepi32_ps(_mm256_srai_epi32(v, 16));
      } else {
        first = _mm256_cvtepi32_ps(_mm256_and_si256(v, _mm256_set1_epi32(0xffff)));
        second = _mm256_cvtepi32_ps(_mm256_srli_epi32(v, 16));
      }
    } else {
      first = load32(idx);
      second = load32(_mm256_add_epi32(idx, _mm256_set1_epi32(1)));
    }
  }
  __m256 load32(__m256i idx) const {
    if constexpr (std::is_same_v<T, float>) {
      return _mm256_i32gather_ps(reinterpret_cast<const float*>(bytes), idx, 4);
    } else {
      __m256i v = _mm256_i32gather_epi32(reinterpret_cast<const int*>(bytes), idx, 4);
      if constexpr (std::is_signed_v<T>) return _mm256_cvtepi32_ps(v);
      // uint32: the top bit does not fit a signed conversion; add 2³¹ back where it was set.
      __m256 low = _mm256_cvtepi32_ps(_mm256_and_si256(v, _mm256_set1_epi32(0x7fffffff)));
      __m256 top = _mm256_and_ps(_mm256_castsi256_ps(_mm256_srai_epi32(v, 31)), _mm256_set1_ps(2147483648.0f));
      return _mm256_add_ps(low, top);
    }
  }

  // Positions inside the owned box: g ≥ 0, so truncation is floor.
  __m256 operator()(__m256 gx, __m256 gy, __m256 gz) const {
    __m256i ix = _mm256_cvttps_epi32(gx), iy = _mm256_cvttps_epi32(gy), iz = _mm256_cvttps_epi32(gz);
    __m256 fx = _mm256_sub_ps(gx, _mm256_cvtepi32_ps(ix));
    __m256 fy = _mm256_sub_ps(gy, _mm256_cvtepi32_ps(iy));
    __m256 fz = _mm256_sub_ps(gz, _mm256_cvtepi32_ps(iz));
    __m256i idx = _mm256_add_epi32(
        _mm256_add_epi32(_mm256_mullo_epi32(_mm256_sub_epi32(iz, lo_z), _mm256_set1_epi32(nxy)),
                         _mm256_mullo_epi32(_mm256_sub_epi32(iy, lo_y), _mm256_set1_epi32(nx))),
        _mm256_sub_epi32(ix, lo_x));
    __m256 a0, a1, b0, b1, c0, c1, d0, d1;
    pair(idx, a0, a1);
    pair(_mm256_add_epi32(idx, _mm256_set1_epi32(nx)), b0, b1);
    pair(_mm256_add_epi32(idx, _mm256_set1_epi32(nxy)), c0, c1);
    pair(_mm256_add_epi32(idx, _mm256_set1_epi32(nxy + nx)), d0, d1);
    __m256 e00 = lerp(a0, a1, fx), e10 = lerp(b0, b1, fx), e01 = lerp(c0, c1, fx), e11 = lerp(d0, d1, fx);
    return lerp(lerp(e00, e10, fy), lerp(e01, e11, fy), fz);
  }
  static __m256 lerp(__m256 a, __m256 b, __m256 t) { return _mm256_fmadd_ps(t, _mm256_sub_ps(b, a), a); }
};

namespace simd {

inline float lane(__m256 v, int i) {
  alignas(32) float f[8];
  _mm256_store_ps(f, v);
  return f[i];
}

inline float sum(__m256 v) {
  __m128 s = _mm_add_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
  s = _mm_add_ps(s, _mm_movehl_ps(s, s));
  s = _mm_add_ss(s, _mm_movehdup_ps(s));
  return _mm_cvtss_f32(s);
}

// Lanes moved up by `shift`, the vacated low lanes filled with 1.
template <int shift>
inline __m256 shift_in_ones(__m256 v) {
  const __m256i idx = _mm256_setr_epi32(0 - shift < 0 ? 0 : 0 - shift, 1 - shift < 0 ? 0 : 1 - shift,
                                        2 - shift < 0 ? 0 : 2 - shift, 3 - shift < 0 ? 0 : 3 - shift,
                                        4 - shift, 5 - shift, 6 - shift, 7 - shift);
  __m256 moved = _mm256_permutevar8x32_ps(v, idx);
  constexpr int mask = (1 << shift) - 1;
  return _mm256_blend_ps(moved, _mm256_set1_ps(1.0f), mask);
}

// Inclusive prefix product across the 8 lanes.
inline __m256 prefix_product(__m256 v) {
  v = _mm256_mul_ps(v, shift_in_ones<1>(v));
  v = _mm256_mul_ps(v, shift_in_ones<2>(v));
  return _mm256_mul_ps(v, shift_in_ones<4>(v));
}

}  // namespace simd

// Accumulates ray colour as vectors (summed once per ray by finish()).
struct SimdRay {
  __m256 r = _mm256_setzero_ps(), g = _mm256_setzero_ps(), b = _mm256_setzero_ps();
  __m256 t = _mm256_set1_ps(1.0f);  // transmittance before the next batch, in every lane
  void finish(RayState& out) const {
    out.r = simd::sum(r);
    out.g = simd::sum(g);
    out.b = simd::sum(b);
    out.t = simd::lane(t, 0);
  }
};

// Marches samples k .. end (all inside the owned box). Returns true when the ray terminated.
template <typename T>
bool march_avx2(const MarchContext& c, const SimdSampler<T>& sample, const Lattice& L, const float light[3],
                int64_t k, int64_t end, SimdRay& ray, RenderStats& stats) {
  const __m256 lanes = _mm256_setr_ps(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256 g0x = _mm256_set1_ps(L.g0[0]), g0y = _mm256_set1_ps(L.g0[1]), g0z = _mm256_set1_ps(L.g0[2]);
  const __m256 dgx = _mm256_set1_ps(L.dg[0]), dgy = _mm256_set1_ps(L.dg[1]), dgz = _mm256_set1_ps(L.dg[2]);
  const __m256 scale = _mm256_set1_ps(c.table->scale()), offset = _mm256_set1_ps(c.table->offset());
  const __m256 last_entry = _mm256_set1_ps(ClassificationTable::kEntries - 1);
  const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f);
  const __m256 min_t = _mm256_set1_ps(c.min_transmittance);
  const float* table = c.table->entry_floats();
  const __m256 inv_cell = _mm256_set1_ps(1.0f / MacroCellGrid::kCell);
  const __m256 cell_x = _mm256_set1_ps(c.cell_first[0]), cell_y = _mm256_set1_ps(c.cell_first[1]),
               cell_z = _mm256_set1_ps(c.cell_first[2]);
  const __m256 cell_sy = _mm256_set1_ps(c.cell_stride_y), cell_sz = _mm256_set1_ps(c.cell_stride_z);
  const int* visibility = c.cells ? c.cells->visibility() : nullptr;
  for (; k <= end; k += 8) {
    const int64_t n = std::min<int64_t>(8, end - k + 1);
    // Lanes past the run repeat its first sample (in-bounds reads) and are made transparent.
    const __m256 valid = _mm256_cmp_ps(lanes, _mm256_set1_ps(static_cast<float>(n)), _CMP_LT_OQ);
    __m256 kf = _mm256_add_ps(_mm256_set1_ps(static_cast<float>(k)), _mm256_and_ps(lanes, valid));
    // k + lane is exact in float for |k| < 2²⁴, so this is the same fma as Lattice::at.
    __m256 gx = _mm256_fmadd_ps(kf, dgx, g0x), gy = _mm256_fmadd_ps(kf, dgy, g0y), gz = _mm256_fmadd_ps(kf, dgz, g0z);
    if (visibility) {
      // Empty-space skipping, per sample: a batch whose samples all lie in macro cells the
      // transfer function leaves invisible adds nothing, so it is not sampled at all.
      __m256 x = _mm256_sub_ps(_mm256_floor_ps(_mm256_mul_ps(gx, inv_cell)), cell_x);
      __m256 y = _mm256_sub_ps(_mm256_floor_ps(_mm256_mul_ps(gy, inv_cell)), cell_y);
      __m256 z = _mm256_sub_ps(_mm256_floor_ps(_mm256_mul_ps(gz, inv_cell)), cell_z);
      __m256i cell = _mm256_cvttps_epi32(_mm256_fmadd_ps(z, cell_sz, _mm256_fmadd_ps(y, cell_sy, x)));
      if (_mm256_testz_si256(_mm256_i32gather_epi32(visibility, cell, 4), _mm256_castps_si256(valid))) {
        stats.samples_skipped += n;
        continue;
      }
    }
    stats.samples += n;
    __m256 s = sample(gx, gy, gz);
    __m256 u = _mm256_min_ps(_mm256_max_ps(_mm256_fmadd_ps(s, scale, offset), zero), last_entry);
    __m256i entry = _mm256_slli_epi32(_mm256_cvttps_epi32(u), 2);
    __m256 a = _mm256_and_ps(_mm256_i32gather_ps(table + 3, entry, 4), valid);
    const int visible = _mm256_movemask_ps(_mm256_cmp_ps(a, zero, _CMP_GT_OQ));
    if (!visible) continue;
    __m256 cr = _mm256_i32gather_ps(table + 0, entry, 4);
    __m256 cg = _mm256_i32gather_ps(table + 1, entry, 4);
    __m256 cb = _mm256_i32gather_ps(table + 2, entry, 4);
    if (c.shade) {
      auto clamp = [&](__m256 v, float hi) { return _mm256_min_ps(_mm256_max_ps(v, zero), _mm256_set1_ps(hi)); };
      __m256 gxp = sample(clamp(_mm256_add_ps(gx, one), c.grid_max[0]), gy, gz);
      __m256 gxm = sample(clamp(_mm256_sub_ps(gx, one), c.grid_max[0]), gy, gz);
      __m256 gyp = sample(gx, clamp(_mm256_add_ps(gy, one), c.grid_max[1]), gz);
      __m256 gym = sample(gx, clamp(_mm256_sub_ps(gy, one), c.grid_max[1]), gz);
      __m256 gzp = sample(gx, gy, clamp(_mm256_add_ps(gz, one), c.grid_max[2]));
      __m256 gzm = sample(gx, gy, clamp(_mm256_sub_ps(gz, one), c.grid_max[2]));
      __m256 nx = _mm256_mul_ps(_mm256_sub_ps(gxp, gxm), _mm256_set1_ps(c.inv_two_spacing[0]));
      __m256 ny = _mm256_mul_ps(_mm256_sub_ps(gyp, gym), _mm256_set1_ps(c.inv_two_spacing[1]));
      __m256 nz = _mm256_mul_ps(_mm256_sub_ps(gzp, gzm), _mm256_set1_ps(c.inv_two_spacing[2]));
      __m256 len2 = _mm256_fmadd_ps(nx, nx, _mm256_fmadd_ps(ny, ny, _mm256_mul_ps(nz, nz)));
      __m256 dot = _mm256_fmadd_ps(nx, _mm256_set1_ps(light[0]),
                                   _mm256_fmadd_ps(ny, _mm256_set1_ps(light[1]), _mm256_mul_ps(nz, _mm256_set1_ps(light[2]))));
      __m256 has_normal = _mm256_cmp_ps(len2, zero, _CMP_GT_OQ);
      // |n·l| / |n|, two-sided; 0 where there is no gradient (ambient light only).
      __m256 ndl = _mm256_and_ps(_mm256_div_ps(_mm256_andnot_ps(_mm256_set1_ps(-0.0f), dot), _mm256_sqrt_ps(len2)),
                                 has_normal);
      ndl = _mm256_min_ps(ndl, one);
      __m256 lit = _mm256_fmadd_ps(_mm256_set1_ps(c.diffuse), ndl, _mm256_set1_ps(c.ambient));
      __m256i si = _mm256_cvttps_epi32(_mm256_fmadd_ps(ndl, _mm256_set1_ps(kSpecularEntries - 1), _mm256_set1_ps(0.5f)));
      __m256 spec = _mm256_and_ps(_mm256_mul_ps(_mm256_set1_ps(c.specular), _mm256_i32gather_ps(c.specular_table, si, 4)),
                                  has_normal);
      __m256 as = _mm256_mul_ps(a, spec);
      cr = _mm256_fmadd_ps(cr, lit, as);
      cg = _mm256_fmadd_ps(cg, lit, as);
      cb = _mm256_fmadd_ps(cb, lit, as);
    }
    cr = _mm256_and_ps(cr, valid);
    cg = _mm256_and_ps(cg, valid);
    cb = _mm256_and_ps(cb, valid);
    // Transmittance after each sample of the batch, and before it (the samples' weights).
    const __m256 kept = simd::prefix_product(_mm256_sub_ps(one, a));
    __m256 after = _mm256_mul_ps(ray.t, kept);
    __m256 before = _mm256_mul_ps(ray.t, simd::shift_in_ones<1>(kept));
    const int stop = _mm256_movemask_ps(_mm256_cmp_ps(after, min_t, _CMP_LE_OQ));
    if (stop) {
      // Keep the samples up to the first that crossed the threshold.
      const int first = __builtin_ctz(static_cast<unsigned>(stop));
      __m256 keep = _mm256_cmp_ps(lanes, _mm256_set1_ps(static_cast<float>(first)), _CMP_LE_OQ);
      before = _mm256_and_ps(before, keep);
      ray.r = _mm256_fmadd_ps(before, cr, ray.r);
      ray.g = _mm256_fmadd_ps(before, cg, ray.g);
      ray.b = _mm256_fmadd_ps(before, cb, ray.b);
      ray.t = _mm256_set1_ps(simd::lane(after, first));
      return true;
    }
    ray.r = _mm256_fmadd_ps(before, cr, ray.r);
    ray.g = _mm256_fmadd_ps(before, cg, ray.g);
    ray.b = _mm256_fmadd_ps(before, cb, ray.b);
    ray.t = _mm256_permutevar8x32_ps(after, _mm256_set1_epi32(7));
  }
  return false;
}

}  // namespace scrim::render

#endif
