// The drop-in's pixel arithmetic is IceT's: the 8-bit blend equals IceT's integer formula for
// every byte, the depth rule keeps the closest drawn pixel and gives ties to the one behind, and
// the float path's one rounding (⌊255·x + 1/512⌋) reproduces IceT's bytes where two layers meet
// and stays within one unit where three do.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "merge_rules.hpp"
#include "pixels.hpp"

namespace scrim::icet {
namespace {

// IceT 2.2's ICET_BLEND_UBYTE for one channel, written out here as IceT writes it.
unsigned icet_blend(unsigned front, unsigned back, unsigned front_alpha) {
  return static_cast<unsigned char>((back * (255 - front_alpha)) / 255 + front);
}

uint32_t pixel(unsigned r, unsigned g, unsigned b, unsigned a) { return r | (g << 8) | (b << 16) | (a << 24); }

TEST(OverUbyte, EqualsIceTsIntegerBlendForEveryByte) {
  long mismatches = 0;
  for (unsigned a = 0; a < 256; ++a)
    for (unsigned f = 0; f < 256; ++f)
      for (unsigned b = 0; b < 256; ++b) {
        // Each channel its own case: r, g, b carry (f, b), alpha carries (a, b).
        const uint32_t out = over_ubyte_pixel(pixel(f, f, f, a), pixel(b, b, b, b));
        mismatches += (out & 0xFF) != icet_blend(f, b, a);
        mismatches += ((out >> 16) & 0xFF) != icet_blend(f, b, a);
        mismatches += (out >> 24) != icet_blend(a, b, a);
      }
  EXPECT_EQ(mismatches, 0);
}

TEST(OverUbyte, RuleBlendsRunsInPlaceBothWays) {
  const MergeRule rule = over_ubyte();
  std::mt19937 rng(7);
  std::vector<uint32_t> front(1000), back(1000);
  for (auto& p : front) p = rng();
  for (auto& p : back) p = rng();
  std::vector<uint32_t> into_front = front, into_back = back;
  rule.into_front(reinterpret_cast<std::byte*>(into_front.data()), reinterpret_cast<const std::byte*>(back.data()), 1000, 4);
  rule.into_back(reinterpret_cast<const std::byte*>(front.data()), reinterpret_cast<std::byte*>(into_back.data()), 1000, 4);
  for (std::size_t i = 0; i < front.size(); ++i) {
    ASSERT_EQ(into_front[i], over_ubyte_pixel(front[i], back[i])) << i;
    ASSERT_EQ(into_back[i], over_ubyte_pixel(front[i], back[i])) << i;
  }
}

struct DepthPixel {
  uint32_t color;
  float depth;
};

TEST(ClosestDepth, KeepsTheClosestDrawnPixelAndGivesTiesToTheOneBehind) {
  const MergeRule rule = closest_depth(4);
  ASSERT_EQ(rule.pixel_bytes, sizeof(DepthPixel));
  const DepthPixel front[] = {{1, 0.5f}, {1, 0.5f}, {1, 0.5f}, {1, 1.0f}, {1, 0.5f}, {1, 1.0f}};
  const DepthPixel back[] = {{2, 0.25f}, {2, 0.75f}, {2, 0.5f}, {2, 0.75f}, {2, 1.0f}, {2, 1.0f}};
  const uint32_t expected[] = {2, 1, 2, 2, 1, 1};  // closer; farther; tie; nothing in front; nothing behind; neither
  DepthPixel a[6], b[6];
  std::memcpy(a, front, sizeof(a));
  std::memcpy(b, back, sizeof(b));
  rule.into_front(reinterpret_cast<std::byte*>(a), reinterpret_cast<const std::byte*>(back), 6, sizeof(DepthPixel));
  rule.into_back(reinterpret_cast<const std::byte*>(front), reinterpret_cast<std::byte*>(b), 6, sizeof(DepthPixel));
  for (int i = 0; i < 6; ++i) {
    if (i == 5) continue;  // neither drawn: either one, it stays undrawn
    EXPECT_EQ(a[i].color, expected[i]) << i;
    EXPECT_EQ(b[i].color, expected[i]) << i;
  }
  EXPECT_GE(a[5].depth, 1.0f);
  EXPECT_GE(b[5].depth, 1.0f);
}

// The float path: bytes as v/255, over in float, then to_byte once.
float composite(const unsigned* c, const unsigned* a, int layers) {
  float acc = 0, alpha = 0;
  for (int i = layers - 1; i >= 0; --i) {  // back to front: acc = front + (1 − α_front)·acc
    acc = static_cast<float>(c[i]) / 255.0f + (1.0f - static_cast<float>(a[i]) / 255.0f) * acc;
    alpha = static_cast<float>(a[i]) / 255.0f + (1.0f - static_cast<float>(a[i]) / 255.0f) * alpha;
  }
  (void)alpha;
  return acc;
}

TEST(FloatPath, OneRoundingReproducesIceTWhereTwoLayersMeet) {
  long mismatches = 0;
  for (unsigned af = 0; af < 256; ++af)
    for (unsigned cf = 0; cf <= af; ++cf)
      for (unsigned cb = 0; cb < 256; ++cb) {
        const unsigned c[2] = {cf, cb}, a[2] = {af, 255};
        mismatches += to_byte(composite(c, a, 2)) != icet_blend(cf, cb, af);
      }
  EXPECT_EQ(mismatches, 0);
}

TEST(FloatPath, StaysWithinOneUnitOfIceTWhereThreeLayersMeet) {
  std::mt19937 rng(11);
  int worst = 0;
  for (int trial = 0; trial < 2000000; ++trial) {
    unsigned a[3], c[3];
    for (int i = 0; i < 3; ++i) {
      a[i] = rng() % 256;
      c[i] = rng() % (a[i] + 1);
    }
    // IceT blends a group of three as (0 over 1) over 2, in its integers, alpha too.
    const unsigned c01 = icet_blend(c[0], c[1], a[0]), a01 = icet_blend(a[0], a[1], a[0]);
    const unsigned icet = icet_blend(c01, c[2], a01);
    worst = std::max(worst, std::abs(static_cast<int>(to_byte(composite(c, a, 3))) - static_cast<int>(icet)));
  }
  EXPECT_LE(worst, 1);
}

}  // namespace
}  // namespace scrim::icet
