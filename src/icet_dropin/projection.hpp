// IceT's projections, in its column-major 4×4 doubles (element (row, col) at [4·col + row]):
// where the geometry's bounds land on the global viewport, and the projection each tile and each
// floating viewport is drawn with, computed in the same order of operations as IceT so that
// the callback gets the same matrices to the last bit.
#pragma once

#include <IceT.h>

#include <array>

#include "state.hpp"

namespace scrim::icet {

using Matrix = std::array<IceTDouble, 16>;
// IceT's viewports: x, y (from the bottom left), width, height.
using Viewport = std::array<IceTInt, 4>;

Matrix multiply(const Matrix& a, const Matrix& b);
Matrix identity();
Matrix ortho(double left, double right, double bottom, double top, double znear, double zfar);

// The projection that maps the global viewport's normalised coordinates onto the viewport
// (x, y, width, height) of the global display (icetGetViewportProject).
Matrix viewport_projection(const Viewport& global, IceTInt x, IceTInt y, IceTInt width, IceTInt height);

// The smallest whole-pixel viewport of the global viewport holding the projected bounding
// vertices, and their depth range in normalised device coordinates (vertices behind the near
// plane are replaced by where their edges to the others cross it).
struct Containment {
  Viewport viewport{};
  double znear = 1.0, zfar = -1.0;
};
Containment contained_viewport(const State& s);

// The projection tile `tile` is drawn with: the tile's part of the global projection, placed in
// the lower left of the physical render window when that is larger than the tile.
Matrix tile_projection(const State& s, int tile);

// The overlap of two viewports; an empty one is {-1000000, -1000000, 0, 0}, as in IceT.
Viewport intersect(const Viewport& a, const Viewport& b);

}  // namespace scrim::icet
