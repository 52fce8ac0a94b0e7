// The lossless codecs under --compress: every piece decodes to the bytes it was made from, and
// the byte shuffle lets the codecs find what smooth float images share.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include "compression.hpp"
#include "scrim/base/error.hpp"

namespace scrim::composite {
namespace {

std::vector<std::byte> round_trip(Compression codec, const std::vector<std::byte>& in, std::size_t* compressed_bytes) {
  std::vector<std::byte> packed(compress_bound(codec, in.size()));
  const std::size_t n = compress(codec, in, packed);
  if (compressed_bytes) *compressed_bytes = n;
  std::vector<std::byte> out(in.size());
  decompress(codec, std::span<const std::byte>(packed.data(), n), out);
  return out;
}

std::vector<std::byte> bytes_of(const std::vector<float>& v) {
  std::vector<std::byte> b(v.size() * sizeof(float));
  std::memcpy(b.data(), v.data(), b.size());
  return b;
}

// A premultiplied RGBA row set like a volume's partial image: smooth colour, opacity rising
// and falling, with transparent stretches.
std::vector<float> smooth_pixels(int width, int height) {
  std::vector<float> v;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const float a = std::max(0.0f, std::sin(0.013f * static_cast<float>(x)) * std::cos(0.021f * static_cast<float>(y)));
      v.insert(v.end(), {0.8f * a, 0.5f * a * a, 0.3f * a, a});
    }
  return v;
}

TEST(Compression, EveryPieceDecodesToItsOwnBytes) {
  std::mt19937 rng(7);
  for (Compression codec : {Compression::lz4, Compression::zstd}) {
    if (!compression_available(codec)) GTEST_SKIP() << "built without lz4 or zstd";
    // Lengths that are and are not whole words (a tail the shuffle leaves in place), empty,
    // random (incompressible) and smooth data.
    for (std::size_t length : {std::size_t{0}, std::size_t{1}, std::size_t{3}, std::size_t{4}, std::size_t{5},
                               std::size_t{4099}, std::size_t{65536}}) {
      std::vector<std::byte> random(length);
      for (auto& b : random) b = static_cast<std::byte>(rng());
      EXPECT_EQ(round_trip(codec, random, nullptr), random) << "random, " << length << " bytes";
      std::vector<std::byte> smooth = bytes_of(smooth_pixels(static_cast<int>(length / 16) + 1, 1));
      smooth.resize(length);
      EXPECT_EQ(round_trip(codec, smooth, nullptr), smooth) << "smooth, " << length << " bytes";
    }
  }
}

TEST(Compression, SmoothFloatImagesShrinkToLessThanHalf) {
  // Without the shuffle lz4 keeps more than half of this image (0.53: the low mantissa bytes
  // differ from pixel to pixel, and lz4 matches whole byte sequences); with it, the sign,
  // exponent and high mantissa planes are long runs.
  const std::vector<std::byte> image = bytes_of(smooth_pixels(512, 64));
  for (Compression codec : {Compression::lz4, Compression::zstd}) {
    if (!compression_available(codec)) GTEST_SKIP() << "built without lz4 or zstd";
    std::size_t n = 0;
    EXPECT_EQ(round_trip(codec, image, &n), image);
    EXPECT_LT(n, image.size() / 2) << "codec " << static_cast<int>(codec) << ": " << n << " of " << image.size() << " bytes";
  }
}

TEST(Compression, APieceThatDoesNotDecodeToItsSizeIsRefused) {
  const std::vector<std::byte> image = bytes_of(smooth_pixels(256, 8));
  for (Compression codec : {Compression::lz4, Compression::zstd}) {
    if (!compression_available(codec)) GTEST_SKIP() << "built without lz4 or zstd";
    std::vector<std::byte> packed(compress_bound(codec, image.size()));
    const std::size_t n = compress(codec, image, packed);
    std::vector<std::byte> out(image.size() + 16);  // not the size it was made from
    EXPECT_THROW(decompress(codec, std::span<const std::byte>(packed.data(), n), out), InternalError);
  }
}

}  // namespace
}  // namespace scrim::composite
