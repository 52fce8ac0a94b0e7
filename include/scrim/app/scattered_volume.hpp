// ScatteredVolume: a volume spread over the ranks in pieces that the caller chose — a
// simulation's own decomposition, handed over in memory (the Python module's in-situ path,
// scrim.render(..., comm=...)). Pieces may be any boxes of the global grid, overlapping or not,
// one per rank (possibly empty).
//
// scrim still renders its own k-d bricks (the visibility order and every compositor rely on
// them): before loading, redistribute() moves to each rank the voxels of the region its brick
// needs (brick, ghost layer and gradient margin) from whichever pieces hold them. A rank whose
// own piece covers its region receives nothing. The result is the same image as rendering the
// whole volume on one process.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "scrim/comm/communicator.hpp"
#include "scrim/volume/volume_source.hpp"

namespace scrim::app {

class ScatteredVolume : public volume::VolumeSource {
 public:
  // `data`: the voxels of `piece` (global index box), x fastest; not owned — it must outlive the
  // render. `grid` is the whole volume's (the same on every rank).
  ScatteredVolume(const volume::Grid& grid, volume::ScalarType type, const Box3i& piece, const void* data,
                  std::string name);

  const volume::VolumeInfo& info() const override { return info_; }
  // `box` must lie inside this rank's piece, or be the region redistribute() gathered.
  volume::Volume read_region(const Box3i& box) const override;

  // Collective: every rank names the region it will read (empty for a rank without a brick).
  // Checks that the ranks agree on the grid and type and that the pieces cover every region
  // (collective errors), then sends and receives the overlaps.
  void redistribute(const comm::Communicator& world, const Box3i& needed);

 private:
  volume::VolumeInfo info_;
  Box3i piece_;
  const std::byte* data_;
  mutable std::optional<volume::Volume> gathered_;
};

}  // namespace scrim::app
