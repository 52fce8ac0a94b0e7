// Synthetic volumes, generated voxel by voxel from their global index so that a rank can make
// just its brick: the volume argument synthetic:NAME[:N | :XxYxZ].
//   box            a solid cube (value 1) filling the middle 70 % of the grid, 0 around it
//   sphere         a ball touching the faces, value 1 − r/R (bright centre, 0 at the rim)
//   marschner-lobb the classic analytic test signal (Marschner & Lobb 1994), values in [0, 1]
//   combustion     a procedural combustion chamber like the dissertation's (ch. 4, 6): fuel
//                  tubes at the bottom, a turbulent plume that rises, widens and spreads under
//                  the ceiling, empty lower corners — rendering work is uneven on purpose.
// All are float32 with spacing 1 and origin 0. combustion's y axis is up and its default grid
// keeps the 416×663×416 proportions of the original.
#pragma once

#include <string>
#include <vector>

#include "scrim/base/vec.hpp"

namespace scrim::volume {

enum class SyntheticKind { Box, Sphere, MarschnerLobb, Combustion };

// The value at normalised position u ∈ [0, 1]³ (index / (dims − 1)).
float synthetic_value(SyntheticKind kind, const Vec3d& u);

// Names accepted after "synthetic:".
std::vector<std::string> synthetic_names();

}  // namespace scrim::volume
