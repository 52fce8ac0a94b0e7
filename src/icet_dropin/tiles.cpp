// icetResetTiles, icetAddTile, icetPhysicalRenderSize and the bounding vertices, as IceT keeps
// them: the global viewport is the union of the tiles, each tile has its own display rank, and
// the physical render size grows to the largest tile.
#include "tiles.hpp"

#include <algorithm>
#include <cstring>
#include <vector>

#include "context.hpp"
#include "diagnostics.hpp"
#include "scrim/base/error.hpp"

namespace scrim::icet {

void reset_tiles(State& s) {
  s.set_int(ICET_NUM_TILES, 0);
  s.set_ints(ICET_TILE_VIEWPORTS, {});
  s.set_int(ICET_TILE_DISPLAYED, -1);
  s.set_ints(ICET_DISPLAY_NODES, {});
  const IceTInt none[4] = {0, 0, 0, 0};
  s.set_ints(ICET_GLOBAL_VIEWPORT, none);
  s.set_int(ICET_TILE_MAX_WIDTH, 0);
  s.set_int(ICET_TILE_MAX_HEIGHT, 0);
  s.set_int(ICET_PHYSICAL_RENDER_WIDTH, 0);
  s.set_int(ICET_PHYSICAL_RENDER_HEIGHT, 0);
}

namespace {

void physical_render_size(State& s, IceTInt width, IceTInt height) {
  if (width < s.integer(ICET_TILE_MAX_WIDTH) || height < s.integer(ICET_TILE_MAX_HEIGHT))
    raise_warning(ICET_INVALID_VALUE, "Physical render dimensions not large enough to render all tiles.");
  s.set_int(ICET_PHYSICAL_RENDER_WIDTH, width);
  s.set_int(ICET_PHYSICAL_RENDER_HEIGHT, height);
}

void set_vertices(State& s, const std::vector<IceTDouble>& xyz) {
  s.set_doubles(ICET_GEOMETRY_BOUNDS, xyz);
  s.set_int(ICET_NUM_BOUNDING_VERTS, static_cast<IceTInt>(xyz.size() / 3));
}

template <typename T>
IceTDouble coordinate(const void* base, std::size_t offset) {
  T v;
  std::memcpy(&v, static_cast<const std::byte*>(base) + offset, sizeof(T));
  return static_cast<IceTDouble>(v);
}

}  // namespace

}  // namespace scrim::icet

using namespace scrim::icet;

void icetResetTiles(void) {
  guarded([] { reset_tiles(state()); });
}

int icetAddTile(IceTInt x, IceTInt y, IceTSizeType width, IceTSizeType height, int display_rank) {
  return guarded(-1, [&] {
    State& s = state();
    if (width < 1 || height < 1) throw IceTFailure(ICET_INVALID_VALUE, "Attempted to create a tile with no pixels.");
    const IceTInt tiles = s.integer(ICET_NUM_TILES);
    std::vector<IceTInt> displays = s.integers(ICET_DISPLAY_NODES);
    if (display_rank < 0 || display_rank >= s.integer(ICET_NUM_PROCESSES))
      throw IceTFailure(ICET_INVALID_VALUE, scrim::cat("icetDisplayNodes: Invalid rank for tile ", tiles, "."));
    for (std::size_t i = 0; i < displays.size(); ++i)
      if (displays[i] == display_rank)
        throw IceTFailure(ICET_INVALID_VALUE, scrim::cat("icetDisplayNodes: Rank ", display_rank, " used for tiles ", i,
                                                         " and ", tiles, "."));
    displays.push_back(display_rank);
    s.set_ints(ICET_DISPLAY_NODES, displays);
    if (display_rank == s.integer(ICET_RANK)) s.set_int(ICET_TILE_DISPLAYED, tiles);

    std::vector<IceTInt> viewports = s.integers(ICET_TILE_VIEWPORTS);
    IceTInt x0 = x, y0 = y, x1 = x + width, y1 = y + height;
    for (std::size_t i = 0; i + 3 < viewports.size(); i += 4) {
      x0 = std::min(x0, viewports[i]);
      y0 = std::min(y0, viewports[i + 1]);
      x1 = std::max(x1, viewports[i] + viewports[i + 2]);
      y1 = std::max(y1, viewports[i + 1] + viewports[i + 3]);
    }
    viewports.insert(viewports.end(), {x, y, width, height});
    s.set_int(ICET_NUM_TILES, tiles + 1);
    s.set_ints(ICET_TILE_VIEWPORTS, viewports);
    const IceTInt global[4] = {x0, y0, x1 - x0, y1 - y0};
    s.set_ints(ICET_GLOBAL_VIEWPORT, global);
    const IceTInt max_width = std::max(s.integer(ICET_TILE_MAX_WIDTH), width);
    const IceTInt max_height = std::max(s.integer(ICET_TILE_MAX_HEIGHT), height);
    s.set_int(ICET_TILE_MAX_WIDTH, max_width);
    s.set_int(ICET_TILE_MAX_HEIGHT, max_height);
    physical_render_size(s, max_width, max_height);
    return static_cast<int>(tiles);
  });
}

void icetPhysicalRenderSize(IceTInt width, IceTInt height) {
  guarded([&] { physical_render_size(state(), width, height); });
}

void icetBoundingBoxd(IceTDouble x_min, IceTDouble x_max, IceTDouble y_min, IceTDouble y_max, IceTDouble z_min,
                      IceTDouble z_max) {
  guarded([&] {
    std::vector<IceTDouble> corners;
    for (IceTDouble cx : {x_min, x_max})
      for (IceTDouble cy : {y_min, y_max})
        for (IceTDouble cz : {z_min, z_max}) corners.insert(corners.end(), {cx, cy, cz});
    set_vertices(state(), corners);
  });
}

void icetBoundingBoxf(IceTFloat x_min, IceTFloat x_max, IceTFloat y_min, IceTFloat y_max, IceTFloat z_min,
                      IceTFloat z_max) {
  icetBoundingBoxd(x_min, x_max, y_min, y_max, z_min, z_max);
}

// `size` coordinates a vertex (1 to 4; missing ones are 0, a fourth divides the others), `stride`
// bytes from one vertex to the next (0: packed).
void icetBoundingVertices(IceTInt size, IceTEnum type, IceTSizeType stride, IceTSizeType count, const IceTVoid* pointer) {
  guarded([&] {
    State& s = state();
    if (count < 1) {
      set_vertices(s, {});
      return;
    }
    std::size_t width = 0;
    switch (type) {
      case ICET_SHORT: width = sizeof(IceTShort); break;
      case ICET_INT: width = sizeof(IceTInt); break;
      case ICET_FLOAT: width = sizeof(IceTFloat); break;
      case ICET_DOUBLE: width = sizeof(IceTDouble); break;
      default: throw IceTFailure(ICET_INVALID_ENUM, "Bad type to icetBoundingVertices.");
    }
    if (size < 1 || size > 4) throw IceTFailure(ICET_INVALID_VALUE, "icetBoundingVertices needs 1 to 4 coordinates a vertex.");
    const std::size_t step = stride >= 1 ? static_cast<std::size_t>(stride) : width * static_cast<std::size_t>(size);
    auto read = [&](std::size_t offset) {
      switch (type) {
        case ICET_SHORT: return coordinate<IceTShort>(pointer, offset);
        case ICET_INT: return coordinate<IceTInt>(pointer, offset);
        case ICET_FLOAT: return coordinate<IceTFloat>(pointer, offset);
        default: return coordinate<IceTDouble>(pointer, offset);
      }
    };
    std::vector<IceTDouble> xyz(3 * static_cast<std::size_t>(count), 0.0);
    for (IceTSizeType i = 0; i < count; ++i) {
      const std::size_t base = static_cast<std::size_t>(i) * step;
      const IceTDouble w = size >= 4 ? read(base + 3 * width) : 1.0;
      for (int j = 0; j < std::min(size, 3); ++j) xyz[3 * static_cast<std::size_t>(i) + j] = read(base + j * width) / w;
    }
    set_vertices(s, xyz);
  });
}
