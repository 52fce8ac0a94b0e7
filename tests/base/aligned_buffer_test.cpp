// Large buffers come from a cache of freed blocks: a freed block serves the next request of about
// its size — also a slightly larger one (its size class), as a depth-of-field frame's growing slab
// images make — and never one less than half its size; every block is 64-byte aligned.
#include <gtest/gtest.h>

#include <cstdint>

#include "scrim/base/aligned_buffer.hpp"

namespace scrim {
namespace {

const float* data_of(std::size_t floats) { return AlignedBuffer<float>(floats).data(); }  // freed on return

TEST(AlignedBuffer, AFreedLargeBlockServesTheNextRequestOfAboutItsSize) {
  detail::drop_cached_blocks();
  constexpr std::size_t mb = (std::size_t{1} << 20) / sizeof(float);
  const float* first = data_of(9 * mb + mb / 2);  // 9.5 MiB: its class is 10 MiB
  EXPECT_EQ(data_of(9 * mb + mb / 2), first) << "the same size: the cached block";
  EXPECT_EQ(data_of(9 * mb + 3 * mb / 4), first) << "larger, in the same size class";
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(first) % 64, 0u);
  {
    AlignedBuffer<float> held(9 * mb + mb / 2);  // the cached block, held
    EXPECT_EQ(held.data(), first);
    EXPECT_NE(data_of(9 * mb + mb / 2), first);
  }
  detail::drop_cached_blocks();
  const float* big = data_of(40 * mb);
  EXPECT_NE(data_of(4 * mb), big) << "a block is not spent on a request under half its size";
  detail::drop_cached_blocks();
}

}  // namespace
}  // namespace scrim
