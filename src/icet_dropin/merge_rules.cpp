#include "merge_rules.hpp"

#include <cstring>

namespace scrim::icet {

namespace {

void clear_bytes(std::byte* px, int64_t n, std::size_t bytes) { std::memset(px, 0, static_cast<std::size_t>(n) * bytes); }

// IceT's 8-bit blend of one pixel, its four bytes in one 32-bit word (r in the low byte, α in
// the high one): every byte of back times 255 − α_front, divided by 255 and truncated, plus the
// front byte, wrapping at 256 as IceT's cast to a byte does. Two bytes are worked on at once in
// 16-bit lanes, where ⌊v / 255⌋ = (v + 1 + ⌊v / 256⌋) / 256 holds for every v ≤ 255²; loops of
// it vectorise.
inline uint32_t over_word(uint32_t front, uint32_t back) {
  const uint32_t behind = 255u - (front >> 24);
  uint32_t rb = (back & 0x00FF00FFu) * behind;
  uint32_t ga = ((back >> 8) & 0x00FF00FFu) * behind;
  rb = ((rb + 0x00010001u + ((rb >> 8) & 0x00FF00FFu)) >> 8) & 0x00FF00FFu;
  ga = ((ga + 0x00010001u + ((ga >> 8) & 0x00FF00FFu)) >> 8) & 0x00FF00FFu;
  const uint32_t scaled = rb | (ga << 8);
  return ((scaled & 0x7F7F7F7Fu) + (front & 0x7F7F7F7Fu)) ^ ((scaled ^ front) & 0x80808080u);
}

void over(std::byte* front, const std::byte* back, int64_t n, std::size_t) {
  for (int64_t i = 0; i < n; ++i) {
    uint32_t f, b;
    std::memcpy(&f, front + 4 * i, 4);
    std::memcpy(&b, back + 4 * i, 4);
    f = over_word(f, b);
    std::memcpy(front + 4 * i, &f, 4);
  }
}

void under(const std::byte* front, std::byte* back, int64_t n, std::size_t) {
  for (int64_t i = 0; i < n; ++i) {
    uint32_t f, b;
    std::memcpy(&f, front + 4 * i, 4);
    std::memcpy(&b, back + 4 * i, 4);
    b = over_word(f, b);
    std::memcpy(back + 4 * i, &b, 4);
  }
}

void clear_depth(std::byte* px, int64_t n, std::size_t bytes) {
  std::memset(px, 0, static_cast<std::size_t>(n) * bytes);
  const float one = 1.0f;
  for (int64_t i = 0; i < n; ++i) std::memcpy(px + static_cast<std::size_t>(i) * bytes + (bytes - 4), &one, 4);
}

template <std::size_t kBytes>
void closest(std::byte* front, const std::byte* back, int64_t n, std::size_t runtime_bytes) {
  const std::size_t bytes = kBytes ? kBytes : runtime_bytes;
  for (int64_t i = 0; i < n; ++i) {
    std::byte* f = front + static_cast<std::size_t>(i) * bytes;
    const std::byte* b = back + static_cast<std::size_t>(i) * bytes;
    float df, db;
    std::memcpy(&df, f + bytes - 4, 4);
    std::memcpy(&db, b + bytes - 4, 4);
    if (db < 1.0f && db <= df) std::memcpy(f, b, bytes);
  }
}

template <std::size_t kBytes>
void closest_into_back(const std::byte* front, std::byte* back, int64_t n, std::size_t runtime_bytes) {
  const std::size_t bytes = kBytes ? kBytes : runtime_bytes;
  for (int64_t i = 0; i < n; ++i) {
    const std::byte* f = front + static_cast<std::size_t>(i) * bytes;
    std::byte* b = back + static_cast<std::size_t>(i) * bytes;
    float df, db;
    std::memcpy(&df, f + bytes - 4, 4);
    std::memcpy(&db, b + bytes - 4, 4);
    if (!(db < 1.0f && db <= df)) std::memcpy(b, f, bytes);
  }
}

template <std::size_t kBytes>
MergeRule closest_rule(std::size_t bytes) {
  return {bytes, &clear_depth, &closest<kBytes>, &closest_into_back<kBytes>};
}

}  // namespace

uint32_t over_ubyte_pixel(uint32_t front, uint32_t back) { return over_word(front, back); }

MergeRule over_ubyte() { return {4, &clear_bytes, &over, &under}; }

MergeRule closest_depth(std::size_t color_bytes) {
  switch (color_bytes) {
    case 0: return closest_rule<4>(4);
    case 4: return closest_rule<8>(8);
    case 16: return closest_rule<20>(20);
    default: return closest_rule<0>(color_bytes + 4);
  }
}

}  // namespace scrim::icet
