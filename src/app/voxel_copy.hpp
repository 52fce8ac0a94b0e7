// Voxels between buffers and ranks: copying a box of voxels between buffers that hold other
// boxes of one grid (x fastest), and posting a buffer of them to or from another rank.
#pragma once

#include <mpi.h>

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <vector>

#include "scrim/base/box.hpp"

namespace scrim::app {

// Copies the voxels of `box` from a buffer holding `from` into one holding `to`.
inline void copy_box(const std::byte* src, const Box3i& from, std::byte* dst, const Box3i& to, const Box3i& box,
                     std::size_t voxel_bytes) {
  if (box.empty()) return;
  const Vec3i fs = from.size(), ts = to.size();
  const std::size_t row = static_cast<std::size_t>(box.hi.x - box.lo.x) * voxel_bytes;
  for (int64_t z = box.lo.z; z < box.hi.z; ++z)
    for (int64_t y = box.lo.y; y < box.hi.y; ++y) {
      const int64_t s = ((z - from.lo.z) * fs.y + (y - from.lo.y)) * fs.x + (box.lo.x - from.lo.x);
      const int64_t d = ((z - to.lo.z) * ts.y + (y - to.lo.y)) * ts.x + (box.lo.x - to.lo.x);
      std::memcpy(dst + static_cast<std::size_t>(d) * voxel_bytes, src + static_cast<std::size_t>(s) * voxel_bytes,
                  row);
    }
}

// Posts a non-blocking send (or receive) of `bytes` bytes to (from) `peer`, in pieces of at most
// 1 GiB (MPI counts are ints) tagged tag, tag + 1, ...; the requests go to `requests`.
inline void post_bytes(std::vector<MPI_Request>& requests, std::byte* buffer, std::size_t bytes, int peer, bool send,
                       int tag, MPI_Comm comm) {
  constexpr std::size_t kChunk = std::size_t{1} << 30;
  for (std::size_t off = 0, chunk = 0; off < bytes; off += kChunk, ++chunk) {
    const int n = static_cast<int>(std::min(kChunk, bytes - off));
    MPI_Request req;
    if (send)
      MPI_Isend(buffer + off, n, MPI_BYTE, peer, tag + static_cast<int>(chunk), comm, &req);
    else
      MPI_Irecv(buffer + off, n, MPI_BYTE, peer, tag + static_cast<int>(chunk), comm, &req);
    requests.push_back(req);
  }
}

}  // namespace scrim::app
