// Random tilings of a grid by axis-aligned blocks, for the block-order and block-render tests:
// a random lattice of cells (uneven cut positions) whose cells are merged greedily into random
// boxes. The result is often not a k-d tiling (no plane separates some of its blocks), which
// is what the partition must handle; `pinwheel` is one that never is.
#pragma once

#include <algorithm>
#include <random>
#include <vector>

#include "scrim/base/box.hpp"

namespace scrim::testing {

inline std::vector<Box3i> random_tiling(const Vec3i& dims, int cells_per_axis, std::mt19937& rng) {
  std::vector<int64_t> cuts[3];
  for (int a = 0; a < 3; ++a) {
    std::vector<int64_t> inner;
    for (int64_t c = 1; c < dims[a]; ++c) inner.push_back(c);
    std::shuffle(inner.begin(), inner.end(), rng);
    const int n = std::min<int>(cells_per_axis - 1, static_cast<int>(inner.size()));
    cuts[a] = {0, dims[a]};
    cuts[a].insert(cuts[a].end(), inner.begin(), inner.begin() + n);
    std::sort(cuts[a].begin(), cuts[a].end());
  }
  const int nx = static_cast<int>(cuts[0].size()) - 1, ny = static_cast<int>(cuts[1].size()) - 1,
            nz = static_cast<int>(cuts[2].size()) - 1;
  std::vector<int> taken(static_cast<std::size_t>(nx * ny * nz), 0);
  auto at = [&](int i, int j, int k) -> int& { return taken[static_cast<std::size_t>((k * ny + j) * nx + i)]; };
  std::vector<int> cells(taken.size());
  for (std::size_t c = 0; c < cells.size(); ++c) cells[c] = static_cast<int>(c);
  std::shuffle(cells.begin(), cells.end(), rng);
  std::vector<Box3i> boxes;
  for (int c : cells) {
    const int i = c % nx, j = (c / nx) % ny, k = c / (nx * ny);
    if (at(i, j, k)) continue;
    int hi[3] = {i + 1, j + 1, k + 1};
    const int limit[3] = {nx, ny, nz};
    for (int a : {0, 1, 2}) {  // grow along each axis while the slab it adds is free
      const int want = std::uniform_int_distribution<int>(0, 2)(rng);
      for (int g = 0; g < want && hi[a] < limit[a]; ++g) {
        int lo[3] = {i, j, k}, h2[3] = {hi[0], hi[1], hi[2]};
        lo[a] = hi[a];
        h2[a] = hi[a] + 1;
        bool free = true;
        for (int z = lo[2]; z < h2[2]; ++z)
          for (int y = lo[1]; y < h2[1]; ++y)
            for (int x = lo[0]; x < h2[0]; ++x) free = free && !at(x, y, z);
        if (!free) break;
        ++hi[a];
      }
    }
    for (int z = k; z < hi[2]; ++z)
      for (int y = j; y < hi[1]; ++y)
        for (int x = i; x < hi[0]; ++x) at(x, y, z) = 1;
    boxes.push_back({{cuts[0][static_cast<std::size_t>(i)], cuts[1][static_cast<std::size_t>(j)], cuts[2][static_cast<std::size_t>(k)]},
                     {cuts[0][static_cast<std::size_t>(hi[0])], cuts[1][static_cast<std::size_t>(hi[1])], cuts[2][static_cast<std::size_t>(hi[2])]}});
  }
  return boxes;
}

// Five blocks in x and y (a pinwheel round a centre block), each through the whole z range of
// `dims`, with x and y cut at thirds: no axis-aligned plane separates them without cutting one.
inline std::vector<Box3i> pinwheel(const Vec3i& dims) {
  const int64_t a = dims.x / 3, b = 2 * dims.x / 3, c = dims.y / 3, d = 2 * dims.y / 3, X = dims.x, Y = dims.y, Z = dims.z;
  return {{{0, 0, 0}, {b, c, Z}}, {{b, 0, 0}, {X, d, Z}}, {{a, d, 0}, {X, Y, Z}}, {{0, c, 0}, {a, Y, Z}},
          {{a, c, 0}, {b, d, Z}}};
}

}  // namespace scrim::testing
