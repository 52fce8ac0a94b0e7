// IEEE 754 binary16 ("half") conversion for the f16 wire format (--pixel-format f16): pixels
// travel as halves and are blended as float32. Round to nearest even; values in [0, 1], which is
// what premultiplied pixels hold, lose at most 2^-12 relative (half an ulp of an 11-bit
// significand), absolute at most 2^-12 for values ≤ 1 (and 2^-25 below 2^-14, where halves are
// subnormal). Written out rather than with F16C or _Float16 so it is the same on every target.
#pragma once

#include <bit>
#include <cstdint>

namespace scrim::image {

enum class PixelFormat { f32, f16 };

constexpr uint16_t float_to_half(float value) {
  const uint32_t f = std::bit_cast<uint32_t>(value);
  const uint32_t sign = (f >> 16) & 0x8000u;
  const uint32_t abs = f & 0x7fffffffu;
  if (abs >= 0x7f800000u) return static_cast<uint16_t>(sign | 0x7c00u | (abs > 0x7f800000u ? 0x200u : 0u));  // inf, NaN
  if (abs >= 0x477ff000u) return static_cast<uint16_t>(sign | 0x7c00u);  // rounds past 65504: inf
  if (abs < 0x38800000u) {  // below 2^-14: a subnormal half (or zero)
    if (abs < 0x33000000u) return static_cast<uint16_t>(sign);  // under half the least subnormal: zero
    const uint32_t mantissa = (abs & 0x7fffffu) | 0x800000u;
    const int shift = 126 - static_cast<int>(abs >> 23);  // 14 + 113 − exponent − 1
    const uint32_t kept = mantissa >> shift, rest = mantissa & ((1u << shift) - 1), half = 1u << (shift - 1);
    return static_cast<uint16_t>(sign | (kept + (rest > half || (rest == half && (kept & 1u)))));
  }
  // Normal: rebias the exponent (127 → 15) and round the mantissa's 13 lowest bits to nearest even.
  const uint32_t rebased = abs - 0x38000000u;
  const uint32_t rounded = rebased + 0xfffu + ((rebased >> 13) & 1u);
  return static_cast<uint16_t>(sign | (rounded >> 13));
}

constexpr float half_to_float(uint16_t h) {
  const uint32_t sign = static_cast<uint32_t>(h & 0x8000u) << 16;
  const uint32_t exponent = (h >> 10) & 0x1fu, mantissa = h & 0x3ffu;
  if (exponent == 0x1f) return std::bit_cast<float>(sign | 0x7f800000u | (mantissa << 13));  // inf, NaN
  if (exponent != 0) return std::bit_cast<float>(sign | ((exponent + 112) << 23) | (mantissa << 13));
  if (mantissa == 0) return std::bit_cast<float>(sign);
  // Subnormal: m · 2^-24, exactly representable as a float.
  const float magnitude = static_cast<float>(mantissa) * (1.0f / 16777216.0f);
  return sign ? -magnitude : magnitude;
}

// `n` floats (n even) as halves, two to a 32-bit word, into n / 2 words of `out`.
inline void pack_halves(const float* in, int64_t n, float* out) {
  for (int64_t i = 0; i < n / 2; ++i)
    out[i] = std::bit_cast<float>(uint32_t{float_to_half(in[2 * i])} | (uint32_t{float_to_half(in[2 * i + 1])} << 16));
}
// The inverse: n / 2 words of two halves into n floats.
inline void unpack_halves(const float* in, int64_t n, float* out) {
  for (int64_t i = 0; i < n / 2; ++i) {
    const uint32_t both = std::bit_cast<uint32_t>(in[i]);
    out[2 * i] = half_to_float(static_cast<uint16_t>(both & 0xffffu));
    out[2 * i + 1] = half_to_float(static_cast<uint16_t>(both >> 16));
  }
}

}  // namespace scrim::image
