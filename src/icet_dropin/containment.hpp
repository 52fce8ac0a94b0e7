// Which tiles this rank's geometry reaches this frame, and the part of the display it renders:
// IceT's contained viewport (the projected bounds, clipped by icetCompositeImage's valid pixels)
// and, in a data replication group, the share of it this rank draws. Stored in the state as
// ICET_CONTAINED_VIEWPORT, ICET_NEAR_DEPTH, ICET_FAR_DEPTH and the ICET_CONTAINED_TILES_* values.
#pragma once

#include "state.hpp"

namespace scrim::icet {

void project_bounds(State& s);

}  // namespace scrim::icet
