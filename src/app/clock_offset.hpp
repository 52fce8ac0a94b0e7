// One time base for the ranks' timestamps: MPI_Wtime on different ranks (nodes) runs on clocks
// that need not agree, and a barrier's end reaches the ranks at different moments, so times
// measured from a per-rank start cannot be compared across ranks (ch. 6's "from the slowest
// render's end to the final image" came out negative).
#pragma once

#include "scrim/comm/communicator.hpp"

namespace scrim::app {

// What to add to this rank's world.wtime() to read `root`'s clock, by Cristian's method: the
// fastest of a few round trips from `root`, whose midpoint is taken as the moment this rank
// read its clock, and the most that can be off: half that round trip. 0 and 0 on `root` and
// without MPI. Collective.
struct ClockOffset {
  double offset = 0, uncertainty = 0;
};
ClockOffset clock_offset(const comm::Communicator& world, int root);

}  // namespace scrim::app
