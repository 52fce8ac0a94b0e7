// Tiles, the physical render size and the geometry's bounds: what the application tells IceT
// about its display and its data before drawing a frame.
#pragma once

#include "state.hpp"

namespace scrim::icet {

// icetResetTiles on `s`: no tiles, an empty global viewport, no displayed tile.
void reset_tiles(State& s);

}  // namespace scrim::icet
