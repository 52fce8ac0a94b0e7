#include "compression.hpp"

#include <vector>

#include "scrim/base/error.hpp"

#ifdef SCRIM_HAVE_LZ4
#include <lz4.h>
#endif
#ifdef SCRIM_HAVE_ZSTD
#include <zstd.h>
#endif

namespace scrim::composite {

namespace {

[[noreturn]] void unavailable(Compression codec) {
  throw Error(cat("this scrim was built without ", codec == Compression::lz4 ? "lz4" : "zstd",
                  "; install liblz4-dev and libzstd-dev (scripts/setup does) and rebuild, or use --compress none"));
}

// zstd's fastest regular level: the pieces are compressed every frame, on the critical path.
constexpr int kZstdLevel = 1;

}  // namespace

bool compression_available(Compression codec) {
  switch (codec) {
    case Compression::none: return true;
#ifdef SCRIM_HAVE_LZ4
    case Compression::lz4: return true;
#endif
#ifdef SCRIM_HAVE_ZSTD
    case Compression::zstd: return true;
#endif
    default: return false;
  }
}

std::size_t compress_bound(Compression codec, std::size_t bytes) {
  switch (codec) {
    case Compression::none: return bytes;
#ifdef SCRIM_HAVE_LZ4
    case Compression::lz4:
      if (bytes > LZ4_MAX_INPUT_SIZE) throw Error(cat("a piece of ", bytes, " bytes is larger than lz4 takes; use --compress zstd"));
      return static_cast<std::size_t>(LZ4_compressBound(static_cast<int>(bytes)));
#endif
#ifdef SCRIM_HAVE_ZSTD
    case Compression::zstd: return ZSTD_compressBound(bytes);
#endif
    default: unavailable(codec);
  }
}

namespace {

// The codecs see the words' bytes shuffled into four planes — byte 0 of every word, then byte 1,
// and so on (the shuffle filter of Blosc and HDF5). Neighbouring pixels share their sign,
// exponent and high mantissa bytes, which then lie side by side in runs the codecs find, while
// the near-random low mantissa bytes keep to a plane of their own. A tail of fewer than four
// bytes stays where it is.
void shuffle(std::span<const std::byte> in, std::byte* out) {
  const std::size_t words = in.size() / 4;
  for (std::size_t i = 0; i < words; ++i)
    for (std::size_t b = 0; b < 4; ++b) out[b * words + i] = in[4 * i + b];
  for (std::size_t i = 4 * words; i < in.size(); ++i) out[i] = in[i];
}

void unshuffle(const std::byte* in, std::span<std::byte> out) {
  const std::size_t words = out.size() / 4;
  for (std::size_t i = 0; i < words; ++i)
    for (std::size_t b = 0; b < 4; ++b) out[4 * i + b] = in[b * words + i];
  for (std::size_t i = 4 * words; i < out.size(); ++i) out[i] = in[i];
}

// One scratch buffer a thread, kept from piece to piece: pieces are compressed every frame.
std::span<std::byte> scratch(std::size_t bytes) {
  thread_local std::vector<std::byte> buffer;
  if (buffer.size() < bytes) buffer.resize(bytes);
  return {buffer.data(), bytes};
}

std::size_t codec_compress(Compression codec, std::span<const std::byte> in, std::span<std::byte> out) {
  switch (codec) {
    case Compression::none: SCRIM_CHECK(false);
#ifdef SCRIM_HAVE_LZ4
    case Compression::lz4: {
      const int n = LZ4_compress_default(reinterpret_cast<const char*>(in.data()), reinterpret_cast<char*>(out.data()),
                                         static_cast<int>(in.size()), static_cast<int>(out.size()));
      SCRIM_CHECK(n > 0);
      return static_cast<std::size_t>(n);
    }
#endif
#ifdef SCRIM_HAVE_ZSTD
    case Compression::zstd: {
      const std::size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), kZstdLevel);
      if (ZSTD_isError(n)) throw InternalError(cat("zstd: ", ZSTD_getErrorName(n)));
      return n;
    }
#endif
    default: unavailable(codec);
  }
}

void codec_decompress(Compression codec, std::span<const std::byte> in, std::span<std::byte> out) {
  switch (codec) {
    case Compression::none: SCRIM_CHECK(false);
#ifdef SCRIM_HAVE_LZ4
    case Compression::lz4: {
      const int n = LZ4_decompress_safe(reinterpret_cast<const char*>(in.data()), reinterpret_cast<char*>(out.data()),
                                        static_cast<int>(in.size()), static_cast<int>(out.size()));
      if (n != static_cast<int>(out.size())) throw InternalError(cat("lz4: a piece decompressed to ", n, " bytes, not ", out.size()));
      return;
    }
#endif
#ifdef SCRIM_HAVE_ZSTD
    case Compression::zstd: {
      const std::size_t n = ZSTD_decompress(out.data(), out.size(), in.data(), in.size());
      if (ZSTD_isError(n) || n != out.size())
        throw InternalError(cat("zstd: a piece decompressed to ", ZSTD_isError(n) ? ZSTD_getErrorName(n) : std::to_string(n),
                                " bytes, not ", out.size()));
      return;
    }
#endif
    default: unavailable(codec);
  }
}

}  // namespace

std::size_t compress(Compression codec, std::span<const std::byte> in, std::span<std::byte> out) {
  const std::span<std::byte> planes = scratch(in.size());
  shuffle(in, planes.data());
  return codec_compress(codec, planes, out);
}

void decompress(Compression codec, std::span<const std::byte> in, std::span<std::byte> out) {
  const std::span<std::byte> planes = scratch(out.size());
  codec_decompress(codec, in, planes);
  unshuffle(planes.data(), out);
}

}  // namespace scrim::composite
