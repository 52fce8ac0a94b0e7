// The SIMD marcher: W consecutive lattice samples of one ray per step (8 with AVX2, 16 with
// AVX-512), written once over the traits of simd.hpp.
//
// Per batch: positions by one fma per axis (the same fma as Lattice::at); a visibility test
// against the macro cells of every lane (a batch wholly in invisible cells is not sampled);
// trilinear interpolation from gathers (8- and 16-bit voxels come two per 32-bit gather: a
// cell's x-neighbours are adjacent in memory); the transfer function by one gathered table
// entry; and front-to-back accumulation through the prefix product of (1 − α) across the
// batch, which replaces the sample-by-sample recurrence with log₂ W multiply steps. Early ray
// termination still stops exactly after the first sample that brings the transmittance to the
// threshold.
#pragma once

#include "simd.hpp"

#if defined(SCRIM_HAVE_AVX2)
#define SCRIM_HAVE_SIMD_MARCHER 1

#include <algorithm>
#include <cstdint>
#include <type_traits>

#include "lattice.hpp"
#include "scrim/render/ray_caster.hpp"

namespace scrim::render {

template <typename T, typename S>
struct SimdSampler {
  static_assert(sizeof(T) <= 4, "float64 volumes use the scalar marcher");
  using F = typename S::F;
  using I = typename S::I;
  const unsigned char* bytes;  // the brick's voxels
  int nx, nxy;                 // strides in voxels (the brick has < 2³¹ voxels)
  I lo_x, lo_y, lo_z;          // global index of the brick's first voxel
  I last_x, last_y, last_z;    // dims − 2: the last interpolation cell of the whole grid

  static F from_int(I v) {
    if constexpr (std::is_same_v<T, float>) {
      return S::bits_as_float(v);
    } else if constexpr (std::is_same_v<T, uint32_t>) {
      return S::from_uint(v);
    } else {
      return S::to_float(v);
    }
  }

  // The voxels at element offsets idx and idx + 1, as floats.
  void pair(I idx, F& first, F& second) const {
    if constexpr (sizeof(T) == 1) {
      I v = S::template gather<1>(bytes, idx);
      if constexpr (std::is_signed_v<T>) {
        first = S::to_float(S::template sar<24>(S::template shl<24>(v)));
        second = S::to_float(S::template sar<24>(S::template shl<16>(v)));
      } else {
        first = S::to_float(S::andi(v, S::set1i(0xff)));
        second = S::to_float(S::andi(S::template shr<8>(v), S::set1i(0xff)));
      }
    } else if constexpr (sizeof(T) == 2) {
      I v = S::template gather<2>(bytes, idx);
      if constexpr (std::is_signed_v<T>) {
        first = S::to_float(S::template sar<16>(S::template shl<16>(v)));
        second = S::to_float(S::template sar<16>(v));
      } else {
        first = S::to_float(S::andi(v, S::set1i(0xffff)));
        second = S::to_float(S::template shr<16>(v));
      }
    } else {
      I lo, hi;
      S::gather_pairs(bytes, idx, lo, hi);
      first = from_int(lo);
      second = from_int(hi);
    }
  }

  // Positions inside the owned box: g ≥ 0, so truncation is floor, and floor(g) + 1 lies in
  // the brick (the box is half-open and ends at most at dims − 1).
  F operator()(F gx, F gy, F gz) const {
    return interpolate(gx, gy, gz, S::to_int(gx), S::to_int(gy), S::to_int(gz));
  }
  // Positions anywhere in [0, dims − 1] (gradient samples, clamped to the grid): at the last
  // plane the cell index is held at dims − 2, so nothing past the data is read.
  F clamped(F gx, F gy, F gz) const {
    return interpolate(gx, gy, gz, S::mini(S::to_int(gx), last_x), S::mini(S::to_int(gy), last_y),
                       S::mini(S::to_int(gz), last_z));
  }
  F interpolate(F gx, F gy, F gz, I ix, I iy, I iz) const {
    F fx = S::sub(gx, S::to_float(ix)), fy = S::sub(gy, S::to_float(iy)), fz = S::sub(gz, S::to_float(iz));
    I idx = S::addi(S::addi(S::mulli(S::subi(iz, lo_z), S::set1i(nxy)), S::mulli(S::subi(iy, lo_y), S::set1i(nx))),
                    S::subi(ix, lo_x));
    F a0, a1, b0, b1, c0, c1, d0, d1;
    pair(idx, a0, a1);
    pair(S::addi(idx, S::set1i(nx)), b0, b1);
    pair(S::addi(idx, S::set1i(nxy)), c0, c1);
    pair(S::addi(idx, S::set1i(nxy + nx)), d0, d1);
    F e00 = lerp(a0, a1, fx), e10 = lerp(b0, b1, fx), e01 = lerp(c0, c1, fx), e11 = lerp(d0, d1, fx);
    return lerp(lerp(e00, e10, fy), lerp(e01, e11, fy), fz);
  }
  static F lerp(F a, F b, F t) { return S::fmadd(t, S::sub(b, a), a); }
};

// Ray colour accumulated as vectors (summed once per ray by finish()).
template <typename S>
struct SimdRay {
  typename S::F r = S::zero(), g = S::zero(), b = S::zero();
  typename S::F t = S::set1(1.0f);  // transmittance before the next batch, in every lane
  void finish(RayState& out) const {
    out.r = S::sum(r);
    out.g = S::sum(g);
    out.b = S::sum(b);
    out.t = S::lane(t, 0);
  }
};

// Marches samples k .. end (all inside the owned box). Returns true when the ray terminated.
template <typename T, typename S>
bool march_simd(const MarchContext& c, const SimdSampler<T, S>& sample, const Lattice& L, const float light[3],
                int64_t k, int64_t end, SimdRay<S>& ray, RenderStats& stats) {
  using F = typename S::F;
  using I = typename S::I;
  using M = typename S::M;
  constexpr int W = S::W;
  const F lanes = S::iota();
  const F g0x = S::set1(L.g0[0]), g0y = S::set1(L.g0[1]), g0z = S::set1(L.g0[2]);
  const F dgx = S::set1(L.dg[0]), dgy = S::set1(L.dg[1]), dgz = S::set1(L.dg[2]);
  const F scale = S::set1(c.table->scale()), offset = S::set1(c.table->offset());
  const F last_entry = S::set1(ClassificationTable::kEntries - 1);
  const F zero = S::zero(), one = S::set1(1.0f);
  const F min_t = S::set1(c.min_transmittance);
  const float* table = c.table->entry_floats();
  const F inv_cell = S::set1(1.0f / MacroCellGrid::kCell);
  const F cell_x = S::set1(c.cell_first[0]), cell_y = S::set1(c.cell_first[1]), cell_z = S::set1(c.cell_first[2]);
  const F cell_sy = S::set1(c.cell_stride_y), cell_sz = S::set1(c.cell_stride_z);
  const int* visibility = c.visibility;
  for (; k <= end; k += W) {
    const int64_t n = std::min<int64_t>(W, end - k + 1);
    // Lanes past the run repeat its first sample (in-bounds reads) and are made transparent.
    const M valid = S::lt(lanes, S::set1(static_cast<float>(n)));
    // k + lane is exact in float for |k| < 2²⁴, so this is the same fma as Lattice::at.
    const F kf = S::add(S::set1(static_cast<float>(k)), S::keep(lanes, valid));
    const F gx = S::fmadd(kf, dgx, g0x), gy = S::fmadd(kf, dgy, g0y), gz = S::fmadd(kf, dgz, g0z);
    if (visibility) {
      // Empty-space skipping, per sample: a batch whose samples all lie in macro cells that
      // the transfer function leaves invisible adds nothing, so it is not sampled at all.
      F x = S::sub(S::floor(S::mul(gx, inv_cell)), cell_x);
      F y = S::sub(S::floor(S::mul(gy, inv_cell)), cell_y);
      F z = S::sub(S::floor(S::mul(gz, inv_cell)), cell_z);
      I cell = S::to_int(S::fmadd(z, cell_sz, S::fmadd(y, cell_sy, x)));
      if (!S::bits(S::mask_and(S::nonzero(S::template gather<4>(visibility, cell)), valid))) {
        stats.samples_skipped += n;
        continue;
      }
    }
    stats.samples += n;
    const F s = sample(gx, gy, gz);
    const F u = S::min(S::max(S::fmadd(s, scale, offset), zero), last_entry);
    // Entries are r, g, b, a floats: (b, a) and (r, g) come as two 64-bit pair gathers.
    const I entry = S::template shl<2>(S::to_int(u));
    I bits_b, bits_a;
    S::gather_pairs(table, S::addi(entry, S::set1i(2)), bits_b, bits_a);
    const F a = S::keep(S::bits_as_float(bits_a), valid);
    if (!S::bits(S::gt(a, zero))) continue;
    I bits_r, bits_g;
    S::gather_pairs(table, entry, bits_r, bits_g);
    F cr = S::bits_as_float(bits_r), cg = S::bits_as_float(bits_g), cb = S::bits_as_float(bits_b);
    if (c.shade) {
      auto clamp = [&](F v, float hi) { return S::min(S::max(v, zero), S::set1(hi)); };
      F nx = S::sub(sample.clamped(clamp(S::add(gx, one), c.grid_max[0]), gy, gz),
                    sample.clamped(clamp(S::sub(gx, one), c.grid_max[0]), gy, gz));
      F ny = S::sub(sample.clamped(gx, clamp(S::add(gy, one), c.grid_max[1]), gz),
                    sample.clamped(gx, clamp(S::sub(gy, one), c.grid_max[1]), gz));
      F nz = S::sub(sample.clamped(gx, gy, clamp(S::add(gz, one), c.grid_max[2])),
                    sample.clamped(gx, gy, clamp(S::sub(gz, one), c.grid_max[2])));
      nx = S::mul(nx, S::set1(c.inv_two_spacing[0]));
      ny = S::mul(ny, S::set1(c.inv_two_spacing[1]));
      nz = S::mul(nz, S::set1(c.inv_two_spacing[2]));
      F len2 = S::fmadd(nx, nx, S::fmadd(ny, ny, S::mul(nz, nz)));
      F dot = S::fmadd(nx, S::set1(light[0]), S::fmadd(ny, S::set1(light[1]), S::mul(nz, S::set1(light[2]))));
      M has_normal = S::gt(len2, zero);
      // |n·l| / |n|, two-sided; 0 where there is no gradient (ambient light only).
      F ndl = S::min(S::keep(S::div(S::abs(dot), S::sqrt(len2)), has_normal), one);
      F lit = S::fmadd(S::set1(c.diffuse), ndl, S::set1(c.ambient));
      I si = S::to_int(S::fmadd(ndl, S::set1(kSpecularEntries - 1), S::set1(0.5f)));
      F spec = S::keep(S::mul(S::set1(c.specular), S::gatherf(c.specular_table, si)), has_normal);
      F as = S::mul(a, spec);
      cr = S::fmadd(cr, lit, as);
      cg = S::fmadd(cg, lit, as);
      cb = S::fmadd(cb, lit, as);
    }
    cr = S::keep(cr, valid);
    cg = S::keep(cg, valid);
    cb = S::keep(cb, valid);
    // Transmittance after each sample of the batch, and before it (the samples' weights).
    const F kept = S::prefix_product(S::sub(one, a));
    const F after = S::mul(ray.t, kept);
    F before = S::mul(ray.t, S::template shift_in_ones<1>(kept));
    if (const unsigned stop = S::bits(S::le(after, min_t))) {
      // Keep the samples up to the first that crossed the threshold.
      const int first = __builtin_ctz(stop);
      before = S::keep(before, S::le(lanes, S::set1(static_cast<float>(first))));
      ray.r = S::fmadd(before, cr, ray.r);
      ray.g = S::fmadd(before, cg, ray.g);
      ray.b = S::fmadd(before, cb, ray.b);
      ray.t = S::set1(S::lane(after, first));
      return true;
    }
    ray.r = S::fmadd(before, cr, ray.r);
    ray.g = S::fmadd(before, cg, ray.g);
    ray.b = S::fmadd(before, cb, ray.b);
    ray.t = S::broadcast_last(after);
  }
  return false;
}

}  // namespace scrim::render

#endif
