// Lossless compression of the pieces that travel (--compress lz4|zstd): a thin layer over liblz4
// and libzstd, on byte spans (composite-internal).
#pragma once

#include <cstddef>
#include <span>

#include "scrim/composite/compositor.hpp"

namespace scrim::composite {

// The most bytes compress() may write for `bytes` input bytes.
std::size_t compress_bound(Compression codec, std::size_t bytes);
// Compresses `in` into `out` (at least compress_bound bytes); returns the bytes written. The
// codec sees the bytes shuffled into four planes (byte 0 of every 4-byte word, then byte 1, ...).
std::size_t compress(Compression codec, std::span<const std::byte> in, std::span<std::byte> out);
// Decompresses into exactly `out.size()` bytes; throws InternalError when the data do not give that.
void decompress(Compression codec, std::span<const std::byte> in, std::span<std::byte> out);

}  // namespace scrim::composite
