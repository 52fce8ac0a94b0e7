// render_blocks: in situ rendering of a field where it lies. Each rank hands over any number of
// axis-aligned blocks of one global grid (the blocks of all ranks tile the grid without overlap,
// in any arrangement; a rank may have none) and scrim renders each block on the rank that holds
// it. No voxel moves except each block's ghost layer: the one voxel (two with --shade) beyond its
// faces that trilinear sampling (and central-difference gradients) on the global lattice read,
// sent once per call by the rank whose block holds it (a block on the same rank copies it).
//
// The blocks are ordered for the camera by a partition over their faces (partition::BoxOrder,
// which splits a block's box where no plane separates the blocks), rendered piece by piece, and
// composited by any compositor through composite::compose_fragments (--fragments auto, passes or
// direct-send says how pieces that are not contiguous in the order go; auto by default). The image equals the
// single-process render of the whole field (to float rounding; exactly so without early ray
// termination, --ert-threshold 1). `scrim.render(blocks=[...], comm=...)` in Python calls this.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "scrim/app/embedded_render.hpp"
#include "scrim/base/box.hpp"
#include "scrim/comm/communicator.hpp"
#include "scrim/composite/compositor.hpp"
#include "scrim/image/image.hpp"
#include "scrim/volume/volume.hpp"

namespace scrim::app {

// One block of the field on this rank: its global voxel index box [lo, hi) and its voxels, x
// fastest, not owned (they must outlive the call).
struct LocalBlock {
  Box3i box;
  const void* data = nullptr;
};

struct BlockField {
  // The whole grid and the voxel type, the same on every rank that has blocks; a rank with none
  // may leave dims at 0 (it takes the grid of the first rank that has blocks).
  volume::Grid grid;
  volume::ScalarType type = volume::ScalarType::Float32;
  std::vector<LocalBlock> blocks;
  std::string name = "blocks";
};

// What one call did on this rank.
struct BlockRenderReport {
  int64_t ghost_bytes_sent = 0, ghost_bytes_received = 0;  // the only voxels that crossed ranks
  int64_t ghost_bytes_copied = 0;  // ghost voxels taken from this rank's own neighbouring blocks
  int pieces = 0;   // pieces of blocks rendered on this rank (a block may be split into several)
  int passes = 0;   // passes the order needs (1 where every rank's pieces are contiguous in the order)
  bool direct_send = false;  // they went in one round of direct send over the pieces, not pass by pass
  double ghost_s = 0, render_s = 0, composite_s = 0;
  composite::Stats composite;  // summed over the passes
};

// Collective over `world`. `options.args` are `scrim render` options (camera, transfer function,
// rendering, compositing); options that name a volume, depth of field, the slice or GL renderer,
// --device gpu or output files are refused. The final image (premultiplied RGBA, alpha kept) on
// rank 0, an empty image elsewhere. Bad input throws the same Error on every rank.
image::Image render_blocks(const EmbeddedOptions& options, const BlockField& field, const comm::Communicator& world,
                           BlockRenderReport* report = nullptr);

}  // namespace scrim::app
