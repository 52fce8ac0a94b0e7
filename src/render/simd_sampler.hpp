// Trilinear interpolation of W samples at once (8 lanes with AVX2, 16 with AVX-512), written
// once over the traits of simd.hpp: the same operations, in the same order, as ScalarSampler,
// so that every lane's value equals the scalar one exactly. With RowPairs a plane's four voxels
// of a cell come in one read a lane (32 bits for 8-bit voxels, 64 for 16-bit, 128 for 32-bit);
// without, 8- and 16-bit voxels come two per 32-bit read (a cell's x-neighbours are adjacent in
// memory), 32-bit ones as 64-bit pairs.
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
  const unsigned char* bytes;      // the brick's voxels
  const unsigned char* row_pairs;  // the same as RowPairs, or null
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

  // The voxels at element offsets o + shift and o + shift + 1, as floats.
  SCRIM_SIMD_INLINE void pair(const typename S::Offsets& o, int shift, F& first, F& second) const {
    const unsigned char* base = bytes + int64_t{shift} * static_cast<int64_t>(sizeof(T));
    if constexpr (sizeof(T) == 1) {
      I v = S::template load<2, 1>(base, o);
      if constexpr (std::is_signed_v<T>) {
        first = S::to_float(S::template sar<24>(S::template shl<24>(v)));
        second = S::to_float(S::template sar<24>(S::template shl<16>(v)));
      } else {
        first = S::to_float(S::andi(v, S::set1i(0xff)));
        second = S::to_float(S::template shr<8>(v));
      }
    } else if constexpr (sizeof(T) == 2) {
      I v = S::template load<4, 2>(base, o);
      if constexpr (std::is_signed_v<T>) {
        first = S::to_float(S::template sar<16>(S::template shl<16>(v)));
        second = S::to_float(S::template sar<16>(v));
      } else {
        first = S::to_float(S::andi(v, S::set1i(0xffff)));
        second = S::to_float(S::template shr<16>(v));
      }
    } else {
      I lo, hi;
      S::load_pairs(base, o, lo, hi);
      first = from_int(lo);
      second = from_int(hi);
    }
  }

  // From RowPairs: the voxels (x, y), (x, y + 1), (x + 1, y), (x + 1, y + 1) of the plane at
  // element offset o + shift, as floats, from one read a lane.
  SCRIM_SIMD_INLINE void quad(const typename S::Offsets& o, int shift, F& v00, F& v01, F& v10, F& v11) const {
    if constexpr (sizeof(T) == 1) {
      const I v = S::template load<4, 2>(row_pairs + 2 * int64_t{shift}, o);
      if constexpr (std::is_signed_v<T>) {
        v00 = S::to_float(S::template sar<24>(S::template shl<24>(v)));
        v01 = S::to_float(S::template sar<24>(S::template shl<16>(v)));
        v10 = S::to_float(S::template sar<24>(S::template shl<8>(v)));
        v11 = S::to_float(S::template sar<24>(v));
      } else {
        const I byte = S::set1i(0xff);
        v00 = S::to_float(S::andi(v, byte));
        v01 = S::to_float(S::andi(S::template shr<8>(v), byte));
        v10 = S::to_float(S::andi(S::template shr<16>(v), byte));
        v11 = S::to_float(S::template shr<24>(v));
      }
    } else if constexpr (sizeof(T) == 2) {
      I first, second;
      S::load_pairs(row_pairs + 4 * int64_t{shift}, o, first, second);
      if constexpr (std::is_signed_v<T>) {
        v00 = S::to_float(S::template sar<16>(S::template shl<16>(first)));
        v01 = S::to_float(S::template sar<16>(first));
        v10 = S::to_float(S::template sar<16>(S::template shl<16>(second)));
        v11 = S::to_float(S::template sar<16>(second));
      } else {
        const I half = S::set1i(0xffff);
        v00 = S::to_float(S::andi(first, half));
        v01 = S::to_float(S::template shr<16>(first));
        v10 = S::to_float(S::andi(second, half));
        v11 = S::to_float(S::template shr<16>(second));
      }
    } else {
      F a, b, c, d;  // raw bits, one 16-byte read a lane
      S::template load_quads<8>(row_pairs + 8 * int64_t{shift}, o, a, b, c, d);
      v00 = from_int(S::float_bits(a));
      v01 = from_int(S::float_bits(b));
      v10 = from_int(S::float_bits(c));
      v11 = from_int(S::float_bits(d));
    }
  }

  // Positions inside the owned box: g ≥ 0, so truncation is floor, and floor(g) + 1 lies in
  // the brick (the box is half-open and ends at most at dims − 1).
  SCRIM_SIMD_INLINE F operator()(F gx, F gy, F gz) const {
    return interpolate(gx, gy, gz, S::to_int(gx), S::to_int(gy), S::to_int(gz));
  }
  // Positions anywhere in [0, dims − 1] (gradient samples, clamped to the grid): at the last
  // plane the cell index is held at dims − 2, so nothing past the data is read.
  SCRIM_SIMD_INLINE F clamped(F gx, F gy, F gz) const {
    return interpolate(gx, gy, gz, S::mini(S::to_int(gx), last_x), S::mini(S::to_int(gy), last_y),
                       S::mini(S::to_int(gz), last_z));
  }
  SCRIM_SIMD_INLINE F interpolate(F gx, F gy, F gz, I ix, I iy, I iz) const {
    F fx = S::sub(gx, S::to_float(ix)), fy = S::sub(gy, S::to_float(iy)), fz = S::sub(gz, S::to_float(iz));
    I idx = S::addi(S::addi(S::mulli(S::subi(iz, lo_z), S::set1i(nxy)), S::mulli(S::subi(iy, lo_y), S::set1i(nx))),
                    S::subi(ix, lo_x));
    F a0, a1, b0, b1, c0, c1, d0, d1;
    const typename S::Offsets o = S::offsets(idx);
    if (row_pairs) {
      F v00, v01, v10, v11, w00, w01, w10, w11;  // planes z and z + 1
      quad(o, 0, v00, v01, v10, v11);
      quad(o, nxy, w00, w01, w10, w11);
      F e00 = lerp(v00, v10, fx), e10 = lerp(v01, v11, fx), e01 = lerp(w00, w10, fx), e11 = lerp(w01, w11, fx);
      return lerp(lerp(e00, e10, fy), lerp(e01, e11, fy), fz);
    }
    pair(o, 0, a0, a1);
    pair(o, nx, b0, b1);
    pair(o, nxy, c0, c1);
    pair(o, nxy + nx, d0, d1);
    F e00 = lerp(a0, a1, fx), e10 = lerp(b0, b1, fx), e01 = lerp(c0, c1, fx), e11 = lerp(d0, d1, fx);
    return lerp(lerp(e00, e10, fy), lerp(e01, e11, fy), fz);
  }
  static F lerp(F a, F b, F t) { return S::fmadd(t, S::sub(b, a), a); }
};

}  // namespace scrim::render

#endif
