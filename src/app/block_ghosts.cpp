#include "block_ghosts.hpp"

#include <mpi.h>

#include <algorithm>

#include "scrim/base/simulation.hpp"
#include "scrim/render/ray_caster.hpp"
#include "voxel_copy.hpp"

namespace scrim::app {

namespace {

constexpr int kGhostTag = 7401;

}  // namespace

Box3d sample_box(const Box3i& voxels, const volume::Grid& grid) {
  Box3d b;
  for (int a = 0; a < 3; ++a) {
    b.lo[a] = static_cast<double>(voxels.lo[a]);
    b.hi[a] = static_cast<double>(std::min(voxels.hi[a], grid.dims[a] - 1));
  }
  return b;
}

std::vector<volume::Volume> exchange_ghosts(const comm::Communicator& world, const volume::Grid& grid,
                                            volume::ScalarType type, const std::vector<GlobalBlock>& all,
                                            const std::vector<LocalBlock>& mine, bool shade, GhostTraffic& traffic) {
  const int me = world.rank();
  const std::size_t vb = volume::scalar_size(type);
  // A block on the grid's last voxel layer owns no sample and needs nothing.
  auto region_of = [&](const GlobalBlock& b) {
    const Box3d samples = sample_box(b.box, grid);
    return samples.empty() ? Box3i{} : render::required_region(samples, grid, shade);
  };
  auto data_of = [&](const GlobalBlock& b) {
    return static_cast<const std::byte*>(mine[static_cast<std::size_t>(b.local)].data);
  };
  std::vector<volume::Volume> out;
  std::vector<MPI_Request> requests;
  auto post = [&](std::byte* buffer, std::size_t bytes, int peer, bool send) {
    post_bytes(requests, buffer, bytes, peer, send, kGhostTag, world.raw());
  };

  // Messages between two ranks match in the order both post them: pairs (receiving block,
  // sending block), each in the global list's order.
  struct Incoming {
    std::size_t volume;
    Box3i box;
    std::vector<std::byte> bytes;
  };
  std::vector<Incoming> incoming;
  std::vector<std::vector<std::byte>> outgoing;
  std::vector<const GlobalBlock*> own;  // this rank's blocks: the pairs to visit are n × own, not n²
  for (const GlobalBlock& b : all)
    if (b.rank == me) own.push_back(&b);
  for (const GlobalBlock& b : all) {
    const Box3i region = region_of(b);
    if (b.rank == me) {
      out.emplace_back(grid, type, region);
      std::byte* dst = reinterpret_cast<std::byte*>(out.back().bytes().data());
      for (const GlobalBlock& c : all) {
        const Box3i o = intersect(c.box, region);
        if (o.empty()) continue;
        if (c.rank == me) {
          copy_box(data_of(c), c.box, dst, region, o, vb);
          if (&c != &b) traffic.bytes_copied += voxel_count(o) * static_cast<int64_t>(vb);
        } else {
          incoming.push_back({out.size() - 1, o, std::vector<std::byte>(static_cast<std::size_t>(voxel_count(o)) * vb)});
          traffic.bytes_received += static_cast<int64_t>(incoming.back().bytes.size());
        }
      }
    } else {
      for (const GlobalBlock* mine_block : own) {
        const GlobalBlock& c = *mine_block;
        const Box3i o = intersect(c.box, region);
        if (o.empty()) continue;
        outgoing.emplace_back(static_cast<std::size_t>(voxel_count(o)) * vb);
        copy_box(data_of(c), c.box, outgoing.back().data(), o, o, vb);
        traffic.bytes_sent += static_cast<int64_t>(outgoing.back().size());
      }
    }
  }
  if (world.is_local()) return out;
  // Posted after all staging, in the pair order above, per peer.
  std::size_t next_out = 0;
  for (const GlobalBlock& b : all) {
    if (b.rank == me) continue;
    const Box3i region = region_of(b);
    for (const GlobalBlock* c : own)
      if (!intersect(c->box, region).empty()) {
        post(outgoing[next_out].data(), outgoing[next_out].size(), b.rank, true);
        ++next_out;
      }
  }
  std::size_t next_in = 0;
  for (const GlobalBlock& b : all) {
    if (b.rank != me) continue;
    const Box3i region = region_of(b);
    for (const GlobalBlock& c : all)
      if (c.rank != me && !intersect(c.box, region).empty()) {
        post(incoming[next_in].bytes.data(), incoming[next_in].bytes.size(), c.rank, false);
        ++next_in;
      }
  }
  sim::flush();
  MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
  for (const Incoming& in : incoming) {
    volume::Volume& v = out[in.volume];
    copy_box(in.bytes.data(), in.box, reinterpret_cast<std::byte*>(v.bytes().data()), v.region(), in.box, vb);
  }
  return out;
}

}  // namespace scrim::app
