#include "row_pairs.hpp"

#include <omp.h>

#include <cstring>

#include "scrim/base/memory.hpp"

namespace scrim::render {

bool RowPairs::fits(const volume::Volume& brick) {
  const std::size_t size = volume::scalar_size(brick.type());
  const uint64_t bytes = 2 * static_cast<uint64_t>(brick.byte_count());
  // A speed-up only: where memory is short, the marcher reads the voxels directly instead.
  return (size == 1 || size == 2 || size == 4) && brick.voxel_count() > 0 && bytes <= kBudgetBytes && 4 * bytes <= available_memory_bytes();
}

RowPairs::RowPairs(const volume::Volume& brick, int threads) : pairs_(2 * brick.byte_count() + 64) {
  const Vec3i n = brick.extent();
  if (threads <= 0) threads = omp_get_max_threads();
  // The tail past the last element: a two-element read at the last voxel stays defined.
  std::memset(pairs_.data() + 2 * brick.byte_count(), 0, 64);
  volume::dispatch(brick.type(), [&](auto t) {
    using T = decltype(t);
    if constexpr (sizeof(T) <= 4) {
      const T* v = brick.data<T>();
      T* out = reinterpret_cast<T*>(pairs_.data());
      const int64_t nx = n.x, nxy = n.x * n.y;
#pragma omp parallel for schedule(static) num_threads(threads)
      for (int64_t k = 0; k < n.z; ++k)
        for (int64_t j = 0; j < n.y; ++j) {
          const T* row = v + k * nxy + j * nx;
          const T* next = j + 1 < n.y ? row + nx : row;  // the last row's partner is never read
          T* pair = out + 2 * (k * nxy + j * nx);
          for (int64_t i = 0; i < nx; ++i) {
            pair[2 * i] = row[i];
            pair[2 * i + 1] = next[i];
          }
        }
    }
  });
}

}  // namespace scrim::render
