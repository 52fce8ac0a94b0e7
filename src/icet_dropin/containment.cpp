#include "containment.hpp"

#include <algorithm>
#include <vector>

#include "projection.hpp"

namespace scrim::icet {

namespace {

struct Contained {
  Viewport viewport{};
  std::vector<IceTInt> tiles;        // the tiles it reaches
  std::vector<IceTBoolean> mask;     // per tile
};

std::vector<Viewport> tile_viewports(const State& s) {
  const std::vector<IceTInt> v = s.integers(ICET_TILE_VIEWPORTS);
  std::vector<Viewport> out;
  for (std::size_t i = 0; i + 3 < v.size(); i += 4) out.push_back({v[i], v[i + 1], v[i + 2], v[i + 3]});
  return out;
}

// The tiles `viewport` overlaps, when the depth range is on screen at all.
void find_tiles(const std::vector<Viewport>& tiles, const Viewport& vp, double znear, double zfar, Contained& c) {
  c.tiles.clear();
  c.mask.assign(tiles.size(), ICET_FALSE);
  for (std::size_t i = 0; i < tiles.size(); ++i) {
    const Viewport& t = tiles[i];
    if (znear <= 1.0 && zfar >= -1.0 && vp[0] < t[0] + t[2] && vp[0] + vp[2] > t[0] && vp[1] < t[1] + t[3] &&
        vp[1] + vp[3] > t[1]) {
      c.tiles.push_back(static_cast<IceTInt>(i));
      c.mask[i] = ICET_TRUE;
    }
  }
}

int position_in(const std::vector<IceTInt>& group, IceTInt rank) {
  const auto it = std::find(group.begin(), group.end(), rank);
  return it == group.end() ? -1 : static_cast<int>(it - group.begin());
}

// Ranks holding the same data share the drawing: with at least as many ranks as tiles reached,
// a rank that displays one of those tiles draws it, and the others are dealt the remaining tiles
// in turn, splitting each tile's width between the ranks dealt it; with fewer, the contained
// viewport is split along its longer side by the group's factors, one piece per rank.
void share_with_replicas(const State& s, const std::vector<Viewport>& tiles, Contained& c) {
  std::vector<IceTInt> group = s.integers(ICET_DATA_REPLICATION_GROUP);
  int size = static_cast<int>(s.integer(ICET_DATA_REPLICATION_GROUP_SIZE));
  if (size <= 1) return;
  const IceTInt rank = s.integer(ICET_RANK);
  const std::vector<IceTInt> displays = s.integers(ICET_DISPLAY_NODES);
  group.resize(static_cast<std::size_t>(size));

  if (size >= static_cast<int>(c.tiles.size())) {
    int drawn = -1, sharing = 0, share = -1;
    int contained = static_cast<int>(c.tiles.size());
    for (int i = 0; i < contained; ++i) {
      const IceTInt tile = c.tiles[static_cast<std::size_t>(i)];
      const int at = position_in(std::vector<IceTInt>(group.begin(), group.begin() + size), displays[static_cast<std::size_t>(tile)]);
      if (at < 0) continue;
      if (group[static_cast<std::size_t>(at)] == rank) {
        drawn = tile;
        sharing = 1;
        share = 0;
      }
      // The tile and its display leave the deal.
      --contained;
      c.tiles[static_cast<std::size_t>(i)] = c.tiles[static_cast<std::size_t>(contained)];
      --size;
      group[static_cast<std::size_t>(at)] = group[static_cast<std::size_t>(size)];
      break;  // as IceT: one displayed tile is taken out of the deal
    }
    if (contained > 0) {
      int round = 0;
      for (int g = 0, t = 0; g < size; ++g, ++t) {
        if (t >= contained) {
          t = 0;
          ++round;
        }
        const IceTInt tile = c.tiles[static_cast<std::size_t>(t)];
        if (group[static_cast<std::size_t>(g)] == rank) {
          drawn = tile;
          share = round;
          sharing = round + 1;
        } else if (drawn == tile) {
          ++sharing;
        }
      }
    }
    if (drawn >= 0) {
      const Viewport& t = tiles[static_cast<std::size_t>(drawn)];
      const int width = t[2] / sharing;
      c.viewport = {t[0] + share * width, t[1], share == sharing - 1 ? t[2] - share * width : width, t[3]};
      c.tiles = {drawn};
    } else {
      c.viewport = {-10000, -10000, 0, 0};
      c.tiles.clear();
    }
    c.mask.assign(tiles.size(), ICET_FALSE);
    if (drawn >= 0) c.mask[static_cast<std::size_t>(drawn)] = ICET_TRUE;
    return;
  }

  int first = 0;  // the subgroup this rank belongs to: group[first, first + size)
  for (int factor = 2; factor <= size;) {
    while (size % factor != 0) ++factor;
    const int axis = c.viewport[2] < c.viewport[3] ? 1 : 0;
    const int length = c.viewport[static_cast<std::size_t>(2 + axis)] / factor;
    const int at = position_in(std::vector<IceTInt>(group.begin() + first, group.begin() + first + size), rank);
    size /= factor;
    const int piece = at / size;
    first += piece * size;
    if (piece == factor - 1)
      c.viewport[static_cast<std::size_t>(2 + axis)] -= piece * length;
    else
      c.viewport[static_cast<std::size_t>(2 + axis)] = length;
    c.viewport[static_cast<std::size_t>(axis)] += piece * length;
  }
  find_tiles(tiles, c.viewport, 0.0, 0.0, c);
}

}  // namespace

void project_bounds(State& s) {
  const std::vector<Viewport> tiles = tile_viewports(s);
  Containment reach;
  if (s.integer(ICET_NUM_BOUNDING_VERTS) < 1) {
    // No bounds given: the geometry may cover the whole display.
    const std::vector<IceTInt> g = s.integers(ICET_GLOBAL_VIEWPORT);
    reach.viewport = {g[0], g[1], g[2], g[3]};
    reach.znear = -1.0;
    reach.zfar = 1.0;
  } else {
    reach = contained_viewport(s);
  }
  if (s.boolean(ICET_PRE_RENDERED) && s.value(ICET_RENDERED_VIEWPORT).entries == 4) {
    const std::vector<IceTInt> r = s.integers(ICET_RENDERED_VIEWPORT);
    reach.viewport = intersect({r[0], r[1], r[2], r[3]}, reach.viewport);
  }
  Contained c;
  c.viewport = reach.viewport;
  find_tiles(tiles, c.viewport, reach.znear, reach.zfar, c);
  share_with_replicas(s, tiles, c);
  s.set_ints(ICET_CONTAINED_VIEWPORT, c.viewport);
  s.set_double(ICET_NEAR_DEPTH, reach.znear);
  s.set_double(ICET_FAR_DEPTH, reach.zfar);
  s.set_int(ICET_NUM_CONTAINED_TILES, static_cast<IceTInt>(c.tiles.size()));
  s.set_ints(ICET_CONTAINED_TILES_LIST, c.tiles);
  s.set_booleans(ICET_CONTAINED_TILES_MASK, c.mask);
}

}  // namespace scrim::icet
