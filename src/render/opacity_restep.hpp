// Opacity re-corrected for a longer step (view-aligned slices off the view axis, where pixel
// (x, y)'s planes lie Δs / cos θ apart on its ray): α' = 1 − (1 − α)^e = 1 − 2^(−e·τ), with the
// optical depth per step τ = −log₂(1 − α) kept in the classification table (optical_floats), so
// that a sample costs one exp2 and no log2. The exp2 is a polynomial written twice with the same
// operations in the same order — once in scalar code, once over the SIMD traits — so that the
// scalar and SIMD marchers give identical results (relative error of 2^x below 1e-7 against the
// exact value; 2^0 is exactly 1, so a transparent entry stays exactly transparent).
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

#include "scrim/image/image.hpp"

namespace scrim::render {

// 2^f on [0, 1) = 1 + f·(c1 + f·(c2 + …)): a least-squares fit of the relative error, 2e-9.
inline constexpr float kExp2Poly[6] = {0.693147042293807f,   0.24022932513525516f,  0.05548522019494756f,
                                       0.009675532564759323f, 0.0012467376858840418f, 0.00021613806835503457f};

// 2^x for x ≤ 0 (x below −126 gives 2^−126).
inline float exp2_nonpositive(float x) {
  x = std::max(x, -126.0f);
  const float whole = std::floor(x), f = x - whole;
  float p = kExp2Poly[5];
  for (int i = 4; i >= 0; --i) p = std::fma(p, f, kExp2Poly[i]);
  p = std::fma(p, f, 1.0f);
  return std::bit_cast<float>(std::bit_cast<int32_t>(p) + (static_cast<int32_t>(whole) << 23));
}

// Table entry (r, g, b straight colour, τ) → premultiplied colour and opacity for exponent e.
inline image::Rgba restep_optical(const image::Rgba& optical, float exponent) {
  const float a = 1 - exp2_nonpositive(-exponent * optical.a);
  return {optical.r * a, optical.g * a, optical.b * a, a};
}

#ifdef SCRIM_HAVE_AVX2
// The same, W lanes at once: (r, g, b, τ) in, premultiplied (r, g, b, α) out.
template <typename S>
[[gnu::always_inline]] inline void restep_optical(typename S::F& r, typename S::F& g, typename S::F& b, typename S::F& a,
                                                  typename S::F exponent) {
  using F = typename S::F;
  F x = S::max(S::mul(S::sub(S::zero(), exponent), a), S::set1(-126.0f));
  const F whole = S::floor(x), f = S::sub(x, whole);
  F p = S::set1(kExp2Poly[5]);
  for (int i = 4; i >= 0; --i) p = S::fmadd(p, f, S::set1(kExp2Poly[i]));
  p = S::fmadd(p, f, S::set1(1.0f));
  const F e2 = S::bits_as_float(S::addi(S::float_bits(p), S::template shl<23>(S::to_int(whole))));
  a = S::sub(S::set1(1.0f), e2);
  r = S::mul(r, a);
  g = S::mul(g, a);
  b = S::mul(b, a);
}
#endif

}  // namespace scrim::render
