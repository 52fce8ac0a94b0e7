// RowPairs (render-internal): a brick of 8-, 16- or 32-bit voxels with rows y and y + 1 interleaved — element
// (x, y, z) holds v(x, y, z) in its low half and v(x, y + 1, z) in its high half — so that one
// read of two elements at (x, y, z) brings four of a cell's eight voxels: (x, y), (x, y + 1),
// (x + 1, y), (x + 1, y + 1). The SIMD marcher then reads a sample's voxels with two reads a
// lane (planes z and z + 1) instead of four (16 bytes each for float32 voxels). Element (x, y, z) sits where voxel (x, y, z) sits,
// so the sampler computes one index for either layout; the values are the brick's own, so the
// interpolated floats are the same. Twice the brick's bytes: built below kBudgetBytes, and only
// while four times that is available.
#pragma once

#include <cstddef>
#include <cstdint>

#include "scrim/base/aligned_buffer.hpp"
#include "scrim/volume/volume.hpp"

namespace scrim::render {

class RowPairs {
 public:
  static constexpr uint64_t kBudgetBytes = uint64_t{1} << 30;

  // Whether `brick` has 8-, 16- or 32-bit voxels and its pairs fit the budget and the free memory.
  static bool fits(const volume::Volume& brick);
  RowPairs(const volume::Volume& brick, int threads);

  const unsigned char* bytes() const { return reinterpret_cast<const unsigned char*>(pairs_.data()); }

 private:
  AlignedBuffer<std::byte> pairs_;
};

}  // namespace scrim::render
