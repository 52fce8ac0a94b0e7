// The few SIMD operations the marcher needs, for two widths: Avx2 (8 float lanes) and Avx512
// (16 lanes). march_packet.hpp and simd_sampler.hpp are written once against these traits;
// masks are vectors on AVX2 and mask registers on AVX-512, hidden behind select/mask_and/bits.
#pragma once

// GCC 12's AVX-512 intrinsics start many results from _mm512_undefined_*(), which it reports as
// (maybe-)uninitialized once they are inlined into our code (GCC bug 105593; fixed in GCC 13).
// The warnings point into the header, so they are silenced for the header's own code only.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif
#include <immintrin.h>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

#include <cstdint>
#include <cstring>

// The lane reads are inlined by force: GCC otherwise calls them, passing vectors through memory.
#define SCRIM_SIMD_INLINE [[gnu::always_inline]] inline

namespace scrim::render::simd {

#if defined(__AVX2__) && defined(__FMA__)
#define SCRIM_HAVE_AVX2 1
struct Avx2 {
  static constexpr int W = 8;
  using F = __m256;
  using I = __m256i;
  using M = __m256;  // all-ones lanes are true

  static F set1(float v) { return _mm256_set1_ps(v); }
  static I set1i(int v) { return _mm256_set1_epi32(v); }
  static F zero() { return _mm256_setzero_ps(); }
  static F add(F a, F b) { return _mm256_add_ps(a, b); }
  static F sub(F a, F b) { return _mm256_sub_ps(a, b); }
  static F mul(F a, F b) { return _mm256_mul_ps(a, b); }
  static F div(F a, F b) { return _mm256_div_ps(a, b); }
  static F fmadd(F a, F b, F c) { return _mm256_fmadd_ps(a, b, c); }
  static F min(F a, F b) { return _mm256_min_ps(a, b); }
  static F max(F a, F b) { return _mm256_max_ps(a, b); }
  static F floor(F a) { return _mm256_floor_ps(a); }
  static F ceil(F a) { return _mm256_ceil_ps(a); }
  static F sqrt(F a) { return _mm256_sqrt_ps(a); }
  static F abs(F a) { return _mm256_andnot_ps(_mm256_set1_ps(-0.0f), a); }
  static I to_int(F a) { return _mm256_cvttps_epi32(a); }
  static F to_float(I a) { return _mm256_cvtepi32_ps(a); }
  static F bits_as_float(I a) { return _mm256_castsi256_ps(a); }
  static I float_bits(F a) { return _mm256_castps_si256(a); }
  static I addi(I a, I b) { return _mm256_add_epi32(a, b); }
  static I subi(I a, I b) { return _mm256_sub_epi32(a, b); }
  static I mulli(I a, I b) { return _mm256_mullo_epi32(a, b); }
  static I mini(I a, I b) { return _mm256_min_epi32(a, b); }
  static I andi(I a, I b) { return _mm256_and_si256(a, b); }
  template <int n> static I shl(I a) { return _mm256_slli_epi32(a, n); }
  template <int n> static I shr(I a) { return _mm256_srli_epi32(a, n); }
  template <int n> static I sar(I a) { return _mm256_srai_epi32(a, n); }

  // Reads lane by lane instead of vpgather: on Zen 3 a vpgatherdd costs about twice eight
  // scalar loads and inserts, and the two vpgatherdq of a 16-byte table entry four times
  // eight 128-bit loads and a transpose (BENCHMARKS.md, issue 34). The offsets of a batch are
  // spilled once and serve every read at a fixed distance from them.
  struct Offsets {
    alignas(32) int32_t v[8];
  };
  SCRIM_SIMD_INLINE static Offsets offsets(I idx) {
    Offsets o;
    _mm256_store_si256(reinterpret_cast<__m256i*>(o.v), idx);
    // Read back from memory (one load each), not extracted from the register: GCC turns the
    // reads into vpextrd + movslq pairs, which cost two operations a lane on Zen 3.
    asm("" : "+m"(o));
    return o;
  }
  // The `size`-byte element (2 or 4) at base + scale·offset of each lane, zero-extended.
  template <int size, int scale>
  SCRIM_SIMD_INLINE static I load(const void* base, const Offsets& o) {
    static_assert(size == 2 || size == 4);
    const auto* b = static_cast<const unsigned char*>(base);
    auto at = [&](int k) -> int {
      const unsigned char* p = b + int64_t{o.v[k]} * scale;
      if constexpr (size == 2) {
        uint16_t v;
        std::memcpy(&v, p, 2);
        return v;
      } else {
        int v;
        std::memcpy(&v, p, 4);
        return v;
      }
    };
    __m128i lo = _mm_cvtsi32_si128(at(0)), hi = _mm_cvtsi32_si128(at(4));
    lo = _mm_insert_epi32(lo, at(1), 1);
    hi = _mm_insert_epi32(hi, at(5), 1);
    lo = _mm_insert_epi32(lo, at(2), 2);
    hi = _mm_insert_epi32(hi, at(6), 2);
    lo = _mm_insert_epi32(lo, at(3), 3);
    hi = _mm_insert_epi32(hi, at(7), 3);
    return _mm256_inserti128_si256(_mm256_castsi128_si256(lo), hi, 1);
  }
  // The 32-bit elements at offsets o and o + 1 (scale 4): `first` and `second`, as raw bits.
  SCRIM_SIMD_INLINE static void load_pairs(const void* base, const Offsets& o, I& first, I& second) {
    const auto* b = static_cast<const unsigned char*>(base);
    auto at = [&](int k) {
      long long v;
      std::memcpy(&v, b + int64_t{o.v[k]} * 4, 8);
      return v;
    };
    __m128i q0 = _mm_insert_epi64(_mm_cvtsi64_si128(at(0)), at(1), 1);
    __m128i q1 = _mm_insert_epi64(_mm_cvtsi64_si128(at(2)), at(3), 1);
    __m128i q2 = _mm_insert_epi64(_mm_cvtsi64_si128(at(4)), at(5), 1);
    __m128i q3 = _mm_insert_epi64(_mm_cvtsi64_si128(at(6)), at(7), 1);
    __m256 p0 = _mm256_castsi256_ps(_mm256_inserti128_si256(_mm256_castsi128_si256(q0), q1, 1));
    __m256 p1 = _mm256_castsi256_ps(_mm256_inserti128_si256(_mm256_castsi128_si256(q2), q3, 1));
    __m256 a = _mm256_shuffle_ps(p0, p1, _MM_SHUFFLE(2, 0, 2, 0));
    __m256 c = _mm256_shuffle_ps(p0, p1, _MM_SHUFFLE(3, 1, 3, 1));
    first = _mm256_permute4x64_epi64(_mm256_castps_si256(a), _MM_SHUFFLE(3, 1, 2, 0));
    second = _mm256_permute4x64_epi64(_mm256_castps_si256(c), _MM_SHUFFLE(3, 1, 2, 0));
  }
  // The four 32-bit words at base + scale·offset of each lane, as raw bits: the first word of
  // every lane in x, the second in y, and so on (eight 16-byte reads and a transpose).
  template <int scale>
  SCRIM_SIMD_INLINE static void load_quads(const void* base, const Offsets& o, F& x, F& y, F& z, F& w) {
    const auto* bytes = static_cast<const unsigned char*>(base);
    auto at = [&](int k) { return _mm_loadu_ps(reinterpret_cast<const float*>(bytes + int64_t{o.v[k]} * scale)); };
    const __m256 ae = _mm256_insertf128_ps(_mm256_castps128_ps256(at(0)), at(4), 1);
    const __m256 bf = _mm256_insertf128_ps(_mm256_castps128_ps256(at(1)), at(5), 1);
    const __m256 cg = _mm256_insertf128_ps(_mm256_castps128_ps256(at(2)), at(6), 1);
    const __m256 dh = _mm256_insertf128_ps(_mm256_castps128_ps256(at(3)), at(7), 1);
    const __m256 t0 = _mm256_unpacklo_ps(ae, bf), t1 = _mm256_unpackhi_ps(ae, bf);  // x0 x1 y0 y1, z0 z1 w0 w1
    const __m256 t2 = _mm256_unpacklo_ps(cg, dh), t3 = _mm256_unpackhi_ps(cg, dh);
    x = _mm256_castpd_ps(_mm256_unpacklo_pd(_mm256_castps_pd(t0), _mm256_castps_pd(t2)));
    y = _mm256_castpd_ps(_mm256_unpackhi_pd(_mm256_castps_pd(t0), _mm256_castps_pd(t2)));
    z = _mm256_castpd_ps(_mm256_unpacklo_pd(_mm256_castps_pd(t1), _mm256_castps_pd(t3)));
    w = _mm256_castpd_ps(_mm256_unpackhi_pd(_mm256_castps_pd(t1), _mm256_castps_pd(t3)));
  }

  // Entry `entry` of a table of float quadruples, split into its four components.
  SCRIM_SIMD_INLINE static void load_quads(const float* table, I entry, F& x, F& y, F& z, F& w) {
    load_quads<1>(table, offsets(_mm256_slli_epi32(entry, 4)), x, y, z, w);  // byte offsets: one shift for all lanes
  }

  static M le(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_LE_OQ); }
  static M gt(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_GT_OQ); }
  static M nonzero(I a) {  // bitwise: any bit set, whatever the sign
    return _mm256_castsi256_ps(_mm256_xor_si256(_mm256_cmpeq_epi32(a, _mm256_setzero_si256()), _mm256_set1_epi32(-1)));
  }
  // uint32 → float with one rounding, as static_cast does: the exact high half times 2¹⁶ plus
  // the exact low half, rounded once by the fma.
  static F from_uint(I a) {
    F hi = _mm256_cvtepi32_ps(_mm256_srli_epi32(a, 16));
    F lo = _mm256_cvtepi32_ps(_mm256_and_si256(a, _mm256_set1_epi32(0xffff)));
    return _mm256_fmadd_ps(hi, _mm256_set1_ps(65536.0f), lo);
  }
  static M mask_and(M a, M b) { return _mm256_and_ps(a, b); }
  static M mask_andnot(M a, M b) { return _mm256_andnot_ps(b, a); }  // a and not b
  static M mask_or(M a, M b) { return _mm256_or_ps(a, b); }
  static M eq(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_EQ_OQ); }
  static M ge(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_GE_OQ); }
  static F keep(F a, M m) { return _mm256_and_ps(a, m); }  // a where m, else 0
  static F select(M m, F a, F b) { return _mm256_blendv_ps(b, a, m); }  // a where m, else b
  static F load(const float* p) { return _mm256_loadu_ps(p); }
  static void store(float* p, F v) { _mm256_storeu_ps(p, v); }
  static unsigned bits(M m) { return static_cast<unsigned>(_mm256_movemask_ps(m)); }

};
#endif

#if defined(__AVX512F__) && defined(__AVX512VL__)
#define SCRIM_HAVE_AVX512 1
struct Avx512 {
  static constexpr int W = 16;
  using F = __m512;
  using I = __m512i;
  using M = __mmask16;

  static F set1(float v) { return _mm512_set1_ps(v); }
  static I set1i(int v) { return _mm512_set1_epi32(v); }
  static F zero() { return _mm512_setzero_ps(); }
  static F add(F a, F b) { return _mm512_add_ps(a, b); }
  static F sub(F a, F b) { return _mm512_sub_ps(a, b); }
  static F mul(F a, F b) { return _mm512_mul_ps(a, b); }
  static F div(F a, F b) { return _mm512_div_ps(a, b); }
  static F fmadd(F a, F b, F c) { return _mm512_fmadd_ps(a, b, c); }
  static F min(F a, F b) { return _mm512_min_ps(a, b); }
  static F max(F a, F b) { return _mm512_max_ps(a, b); }
  static F floor(F a) { return _mm512_floor_ps(a); }
  static F ceil(F a) { return _mm512_roundscale_ps(a, _MM_FROUND_TO_POS_INF | _MM_FROUND_NO_EXC); }
  static F sqrt(F a) { return _mm512_sqrt_ps(a); }
  static F abs(F a) { return _mm512_abs_ps(a); }
  static I to_int(F a) { return _mm512_cvttps_epi32(a); }
  static F to_float(I a) { return _mm512_cvtepi32_ps(a); }
  static F bits_as_float(I a) { return _mm512_castsi512_ps(a); }
  static I float_bits(F a) { return _mm512_castps_si512(a); }
  static I addi(I a, I b) { return _mm512_add_epi32(a, b); }
  static I subi(I a, I b) { return _mm512_sub_epi32(a, b); }
  static I mulli(I a, I b) { return _mm512_mullo_epi32(a, b); }
  static I mini(I a, I b) { return _mm512_min_epi32(a, b); }
  static I andi(I a, I b) { return _mm512_and_si512(a, b); }
  template <int n> static I shl(I a) { return _mm512_slli_epi32(a, n); }
  template <int n> static I shr(I a) { return _mm512_srli_epi32(a, n); }
  template <int n> static I sar(I a) { return _mm512_srai_epi32(a, n); }
  static void gather_pairs(const void* base, I idx, I& first, I& second) {
    I p0 = _mm512_i32gather_epi64(_mm512_castsi512_si256(idx), base, 4);        // a0 b0 ... a7 b7
    I p1 = _mm512_i32gather_epi64(_mm512_extracti64x4_epi64(idx, 1), base, 4);  // a8 b8 ... a15 b15
    const I even = _mm512_setr_epi32(0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30);
    first = _mm512_permutex2var_epi32(p0, even, p1);
    second = _mm512_permutex2var_epi32(p0, _mm512_add_epi32(even, _mm512_set1_epi32(1)), p1);
  }

  // The lane-read interface of Avx2, over gathers (fast on the Intel cores that have AVX-512).
  struct Offsets {
    I v;
  };
  SCRIM_SIMD_INLINE static Offsets offsets(I idx) { return {idx}; }
  template <int size, int scale>
  SCRIM_SIMD_INLINE static I load(const void* base, const Offsets& o) {
    static_assert(size == 2 || size == 4);
    const I v = _mm512_i32gather_epi32(o.v, base, scale);
    return size == 2 ? _mm512_and_si512(v, _mm512_set1_epi32(0xffff)) : v;
  }
  SCRIM_SIMD_INLINE static void load_pairs(const void* base, const Offsets& o, I& first, I& second) {
    gather_pairs(base, o.v, first, second);
  }
  // As Avx2's: the four 32-bit words at base + scale·offset of each lane (scale 8 or 16).
  template <int scale>
  SCRIM_SIMD_INLINE static void load_quads(const void* base, const Offsets& o, F& x, F& y, F& z, F& w) {
    static_assert(scale == 8 || scale == 16);
    const I e = _mm512_slli_epi32(o.v, scale == 8 ? 1 : 2);  // in 32-bit words
    I bx, by, bz, bw;
    gather_pairs(base, e, bx, by);
    gather_pairs(base, _mm512_add_epi32(e, _mm512_set1_epi32(2)), bz, bw);
    x = _mm512_castsi512_ps(bx);
    y = _mm512_castsi512_ps(by);
    z = _mm512_castsi512_ps(bz);
    w = _mm512_castsi512_ps(bw);
  }
  SCRIM_SIMD_INLINE static void load_quads(const float* table, I entry, F& x, F& y, F& z, F& w) {
    load_quads<16>(table, offsets(entry), x, y, z, w);
  }

  static M le(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_LE_OQ); }
  static M gt(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_GT_OQ); }
  static M nonzero(I a) { return _mm512_test_epi32_mask(a, a); }
  static F from_uint(I a) { return _mm512_cvtepu32_ps(a); }
  static M mask_and(M a, M b) { return static_cast<M>(a & b); }
  static M mask_andnot(M a, M b) { return static_cast<M>(a & ~b); }
  static M mask_or(M a, M b) { return static_cast<M>(a | b); }
  static M eq(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_EQ_OQ); }
  static M ge(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_GE_OQ); }
  static F keep(F a, M m) { return _mm512_maskz_mov_ps(m, a); }
  static F select(M m, F a, F b) { return _mm512_mask_blend_ps(m, b, a); }
  static F load(const float* p) { return _mm512_loadu_ps(p); }
  static void store(float* p, F v) { _mm512_storeu_ps(p, v); }
  static unsigned bits(M m) { return static_cast<unsigned>(m); }

};
#endif

}  // namespace scrim::render::simd
