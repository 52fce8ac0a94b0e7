// The ghost exchange of render_blocks: every block gets, around its own voxels, the voxels its
// samples read (render::required_region of its sample box) from whichever blocks hold them. A
// neighbour on another rank sends its overlap with that region, one message per pair of blocks;
// one on the same rank copies it. Nothing else moves.
#pragma once

#include <cstdint>
#include <vector>

#include "scrim/app/block_render.hpp"
#include "scrim/comm/communicator.hpp"
#include "scrim/volume/volume.hpp"

namespace scrim::app {

// A block as every rank sees it.
struct GlobalBlock {
  Box3i box;
  int rank = 0;
  int local = 0;  // its index among its rank's blocks
};

// The box of sample positions a block owns (global voxel coordinates): its voxel box, less the
// last voxel layer of the grid, which no sample interval begins on. The boxes of blocks that tile
// the grid tile the whole volume's sample box [0, dims − 1).
Box3d sample_box(const Box3i& voxels, const volume::Grid& grid);

struct GhostTraffic {
  int64_t bytes_sent = 0, bytes_received = 0, bytes_copied = 0;
};

// Collective. `all`: every rank's blocks (the same list on every rank); `mine`: this rank's, in
// the order of their `local` index. Returns, for each of this rank's blocks, a Volume over its
// required region.
std::vector<volume::Volume> exchange_ghosts(const comm::Communicator& world, const volume::Grid& grid,
                                            volume::ScalarType type, const std::vector<GlobalBlock>& all,
                                            const std::vector<LocalBlock>& mine, bool shade, GhostTraffic& traffic);

}  // namespace scrim::app
