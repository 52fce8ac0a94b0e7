// icetDrawFrame and icetCompositeImage: one frame as IceT draws it, with the compositing handed
// to scrim (compositing.hpp).
//
//   check that no frame is being drawn, reset the timers
//   take the matrices (identity when none) and the background (zeroed for blending)
//   project the bounds: the contained viewport, the tiles it reaches, the replicas' shares
//   for every tile, in order (IceT's sequential strategy; every strategy gives that image):
//     draw it — the callback gets IceT's projection for the tile (or for the floating viewport
//       when the geometry spans tiles), the background, the readback viewport and the physical
//       render buffer — or take it from icetCompositeImage's buffers
//     composite it to its display rank
//   COMPOSITE = total − RENDER − BUFFER_READ, as IceT reports it; BUFFER_WRITE = 0
#include <algorithm>
#include <vector>

#include "compositing.hpp"
#include "containment.hpp"
#include "context.hpp"
#include "diagnostics.hpp"
#include "projection.hpp"
#include "scrim/base/error.hpp"
#include "timing.hpp"

namespace scrim::icet {

namespace {

// What one frame keeps while its tiles are drawn.
struct FrameScratch {
  bool floating_rendered = false;  // the floating viewport's render serves every tile of the frame
  double render_seconds = 0, render_end = -1;
};

Viewport tile_viewport(const State& s, int tile) {
  const std::vector<IceTInt> v = s.integers(ICET_TILE_VIEWPORTS);
  const auto i = static_cast<std::size_t>(4 * tile);
  return {v[i], v[i + 1], v[i + 2], v[i + 3]};
}

Viewport contained(const State& s) {
  const std::vector<IceTInt> v = s.integers(ICET_CONTAINED_VIEWPORT);
  return {v[0], v[1], v[2], v[3]};
}

void use_matrices(State& s, const IceTDouble* projection, const IceTDouble* modelview) {
  const Matrix id = identity();
  if (projection && modelview) {
    s.set_doubles(ICET_PROJECTION_MATRIX, {projection, 16});
    s.set_doubles(ICET_MODELVIEW_MATRIX, {modelview, 16});
    return;
  }
  if (projection) {
    raise_warning(ICET_INVALID_VALUE, "Drawing with a projection matrix but no modelview matrix. Confused on what to do.");
    s.set_doubles(ICET_PROJECTION_MATRIX, {projection, 16});
  } else {
    s.set_doubles(ICET_PROJECTION_MATRIX, id);
  }
  if (modelview) {
    raise_warning(ICET_INVALID_VALUE, "Drawing with a modelview matrix but no projection matrix. Confused on what to do.");
    s.set_doubles(ICET_MODELVIEW_MATRIX, {modelview, 16});
  } else {
    s.set_doubles(ICET_MODELVIEW_MATRIX, id);
  }
  if (s.integer(ICET_NUM_BOUNDING_VERTS) != 0) {
    raise_warning(ICET_INVALID_VALUE,
                  "Geometry bounds were given (with icetBoundingBox or icetBoundingVertices) but projection matrices "
                  "not given to icetCompositeImage. Clearing out the bounding information.");
    s.set_doubles(ICET_GEOMETRY_BOUNDS, {});
    s.set_int(ICET_NUM_BOUNDING_VERTS, 0);
  }
}

// Blending composites over transparent black and puts the true background under the result at
// the end only when ICET_CORRECT_COLORED_BACKGROUND asks for it; z-buffer mode fills the
// pixels nobody drew with the background.
void use_background(State& s, const IceTFloat* background) {
  const IceTFloat black[4] = {0, 0, 0, 0};
  const IceTFloat* bg = background ? background : black;
  IceTUInt word = 0;
  auto* bytes = reinterpret_cast<IceTUByte*>(&word);
  for (int c = 0; c < 4; ++c) bytes[c] = static_cast<IceTUByte>(255 * bg[c]);
  s.set_floats(ICET_TRUE_BACKGROUND_COLOR, {bg, 4});
  s.set_int(ICET_TRUE_BACKGROUND_COLOR_WORD, static_cast<IceTInt>(word));
  if (static_cast<IceTEnum>(s.integer(ICET_COMPOSITE_MODE)) == ICET_COMPOSITE_MODE_BLEND) {
    s.set_floats(ICET_BACKGROUND_COLOR, black);
    s.set_int(ICET_BACKGROUND_COLOR_WORD, 0);
    s.set_boolean(ICET_NEED_BACKGROUND_CORRECTION, word != 0 && s.enabled(ICET_CORRECT_COLORED_BACKGROUND));
  } else {
    s.set_floats(ICET_BACKGROUND_COLOR, {bg, 4});
    s.set_int(ICET_BACKGROUND_COLOR_WORD, static_cast<IceTInt>(word));
    s.set_boolean(ICET_NEED_BACKGROUND_CORRECTION, false);
  }
}

// Other strategies than sequential gather which tiles every rank reaches (IceT's strategies
// plan their messages from it); applications may read ICET_ALL_CONTAINED_TILES_MASKS.
void gather_tile_reach(IceTContextStruct& c) {
  State& s = c.state;
  if (static_cast<IceTEnum>(s.integer(ICET_STRATEGY)) == ICET_STRATEGY_SEQUENTIAL) return;
  const IceTInt procs = s.integer(ICET_NUM_PROCESSES), tiles = s.integer(ICET_NUM_TILES);
  const std::vector<IceTBoolean> mine = s.booleans(ICET_CONTAINED_TILES_MASK);
  std::vector<IceTBoolean> all(static_cast<std::size_t>(procs * tiles));
  c.communicator->Allgather(c.communicator, mine.data(), tiles, ICET_BYTE, all.data());
  s.set_booleans(ICET_ALL_CONTAINED_TILES_MASKS, all);
  std::vector<IceTInt> counts(static_cast<std::size_t>(tiles), 0);
  IceTInt total = 0;
  for (IceTInt t = 0; t < tiles; ++t)
    for (IceTInt p = 0; p < procs; ++p)
      if (all[static_cast<std::size_t>(p * tiles + t)]) {
        ++counts[static_cast<std::size_t>(t)];
        ++total;
      }
  s.set_ints(ICET_TILE_CONTRIB_COUNTS, counts);
  s.set_int(ICET_TOTAL_IMAGE_COUNT, total);
}

// Where this rank's geometry lands in `tile`, in the tile's pixels (empty when it does not).
Viewport expected_target(const State& s, int tile) {
  const std::vector<IceTBoolean> mask = s.booleans(ICET_CONTAINED_TILES_MASK);
  if (!mask[static_cast<std::size_t>(tile)]) return {0, 0, 0, 0};
  const Viewport t = tile_viewport(s, tile);
  Viewport v = intersect(contained(s), t);
  if (v[2] <= 0) return {0, 0, 0, 0};
  return {v[0] - t[0], v[1] - t[1], v[2], v[3]};
}

void call_draw(State& s, FrameScratch& f, const Matrix& projection, const Viewport& readback, ImageBuffer& buffer) {
  void* fn = s.pointer(ICET_DRAW_FUNCTION);
  const Matrix modelview = [&] {
    Matrix m{};
    const std::vector<IceTDouble> v = s.reals(ICET_MODELVIEW_MATRIX);
    std::copy_n(v.begin(), 16, m.begin());
    return m;
  }();
  const std::vector<IceTFloat> background = s.floats(ICET_BACKGROUND_COLOR);
  const double start = wall_seconds();
  {
    TimedScope render(s, ICET_RENDER_TIME);
    reinterpret_cast<IceTDrawCallbackType>(fn)(projection.data(), modelview.data(), background.data(), readback.data(),
                                               buffer.handle());
  }
  f.render_seconds += wall_seconds() - start;
  f.render_end = wall_seconds();
}

// Along `axis` (0: x, 1: y): the part of the contained viewport `cv` inside the tile `tv`, in the
// tile's pixels — where the tile's own projection draws it (IceT's case 2).
void clip_to_tile(const Viewport& cv, const Viewport& tv, int axis, Viewport& v) {
  const auto at = static_cast<std::size_t>(axis), len = at + 2;
  if (cv[at] <= tv[at]) {
    v[at] = 0;
    v[len] = std::min(tv[len], cv[at] + cv[len] - tv[at]);
  } else {
    v[at] = cv[at] - tv[at];
    v[len] = std::min(cv[len], tv[at] + tv[len] - cv[at]);
  }
}

// Along `axis`: where the tile `tv` lies in a floating viewport rendered at `cv`'s corner
// (`screen`, in the render buffer) and where that lands in the tile (`target`) — IceT's case 3.
void float_in_tile(const Viewport& cv, const Viewport& tv, int axis, Viewport& screen, Viewport& target) {
  const auto at = static_cast<std::size_t>(axis), len = at + 2;
  if (cv[at] < tv[at]) {
    screen[at] = tv[at] - cv[at];
    screen[len] = std::min(cv[len] - screen[at], tv[len]);
    target[at] = 0;
    target[len] = screen[len];
  } else {
    target[at] = cv[at] - tv[at];
    target[len] = std::min(tv[len] - target[at], cv[len]);
    screen[at] = 0;
    screen[len] = target[len];
  }
}

// The render buffer at the physical render size in the current formats.
ImageBuffer& physical_buffer(IceTContextStruct& c) {
  const State& s = c.state;
  ImageBuffer& b = c.compositing->render_buffer();
  b.reshape(static_cast<IceTEnum>(s.integer(ICET_COLOR_FORMAT)), static_cast<IceTEnum>(s.integer(ICET_DEPTH_FORMAT)),
            s.integer(ICET_PHYSICAL_RENDER_WIDTH), s.integer(ICET_PHYSICAL_RENDER_HEIGHT));
  return b;
}

// Draws this rank's part of `tile` (IceT's four cases: nothing to draw; geometry inside the
// tile; the tile's projection with the geometry clipped to it; one floating viewport that holds
// all of the geometry, rendered once for every tile).
TilePart render_tile(IceTContextStruct& c, FrameScratch& f, int tile) {
  State& s = c.state;
  const Viewport cv = contained(s);
  const Viewport tv = tile_viewport(s, tile);
  const std::vector<IceTBoolean> mask = s.booleans(ICET_CONTAINED_TILES_MASK);
  const IceTInt pw = s.integer(ICET_PHYSICAL_RENDER_WIDTH), ph = s.integer(ICET_PHYSICAL_RENDER_HEIGHT);
  TilePart part;
  Viewport readback{};
  Matrix projection{};

  if (!mask[static_cast<std::size_t>(tile)] || cv[0] + cv[2] < tv[0] || cv[1] + cv[3] < tv[1] || cv[0] > tv[0] + tv[2] ||
      cv[1] > tv[1] + tv[3]) {
    if (s.enabled(ICET_RENDER_EMPTY_IMAGES))  // the callback runs (it may take part in collectives); its image is not used
      call_draw(s, f, tile_projection(s, tile), readback, physical_buffer(c));
    return part;
  }
  if (cv[0] >= tv[0] && cv[1] >= tv[1] && cv[0] + cv[2] <= tv[0] + tv[2] && cv[1] + cv[3] <= tv[1] + tv[3]) {
    projection = tile_projection(s, tile);
    s.set_ints(ICET_RENDERED_VIEWPORT, tv);
    part.screen = part.target = readback = {cv[0] - tv[0], cv[1] - tv[1], cv[2], cv[3]};
  } else if (!s.enabled(ICET_FLOATING_VIEWPORT) || cv[2] > pw || cv[3] > ph) {
    projection = tile_projection(s, tile);
    s.set_ints(ICET_RENDERED_VIEWPORT, tv);
    Viewport v{};
    for (int axis = 0; axis < 2; ++axis) clip_to_tile(cv, tv, axis, v);
    part.screen = part.target = readback = v;
  } else {
    const Viewport rendered{cv[0], cv[1], pw, ph};
    readback = {0, 0, cv[2], cv[3]};
    for (int axis = 0; axis < 2; ++axis) float_in_tile(cv, tv, axis, part.screen, part.target);
    part.image = &c.compositing->render_buffer();
    if (f.floating_rendered) return part;
    f.floating_rendered = true;
    s.set_ints(ICET_RENDERED_VIEWPORT, rendered);
    const std::vector<IceTInt> g = s.integers(ICET_GLOBAL_VIEWPORT);
    const std::vector<IceTDouble> p = s.reals(ICET_PROJECTION_MATRIX);
    Matrix global{};
    std::copy_n(p.begin(), 16, global.begin());
    projection = multiply(viewport_projection({g[0], g[1], g[2], g[3]}, rendered[0], rendered[1], rendered[2], rendered[3]),
                          global);
  }
  ImageBuffer& buffer = physical_buffer(c);
  call_draw(s, f, projection, readback, buffer);
  part.image = &buffer;
  return part;
}

// icetCompositeImage's part of `tile`: the application's image, where the tile meets the
// contained viewport.
TilePart prerendered_tile(IceTContextStruct& c, int tile) {
  const State& s = c.state;
  const Viewport tv = tile_viewport(s, tile);
  TilePart part;
  part.image = &c.compositing->render_buffer();
  part.screen = intersect(tv, contained(s));
  part.target = {part.screen[0] - tv[0], part.screen[1] - tv[1], part.screen[2], part.screen[3]};
  return part;
}

IceTImage draw(const IceTDouble* projection, const IceTDouble* modelview, const IceTFloat* background) {
  IceTContextStruct& c = context();
  State& s = c.state;
  if (s.boolean(ICET_IS_DRAWING_FRAME)) throw IceTFailure(ICET_INVALID_OPERATION, "Recursive frame draw detected.");
  reset_timing(s);
  const double start = wall_seconds();
  use_matrices(s, projection, modelview);
  use_background(s, background);
  s.set_int(ICET_FRAME_COUNT, s.integer(ICET_FRAME_COUNT) + 1);
  project_bounds(s);
  gather_tile_reach(c);

  const IceTInt displayed = s.integer(ICET_TILE_DISPLAYED);
  if (displayed >= 0) {
    const Viewport t = tile_viewport(s, displayed);
    s.set_int(ICET_VALID_PIXELS_TILE, displayed);
    s.set_int(ICET_VALID_PIXELS_OFFSET, 0);
    s.set_int(ICET_VALID_PIXELS_NUM, t[2] * t[3]);
  } else {
    s.set_int(ICET_VALID_PIXELS_TILE, -1);
    s.set_int(ICET_VALID_PIXELS_OFFSET, 0);
    s.set_int(ICET_VALID_PIXELS_NUM, 0);
  }

  const bool prerendered = s.boolean(ICET_PRE_RENDERED);
  if (!prerendered && s.pointer(ICET_DRAW_FUNCTION) == nullptr)
    throw IceTFailure(ICET_INVALID_OPERATION, "Drawing function not set.  Call icetDrawCallback.");
  switch (static_cast<IceTEnum>(s.integer(ICET_STRATEGY))) {
    case ICET_STRATEGY_DIRECT:
    case ICET_STRATEGY_SEQUENTIAL:
    case ICET_STRATEGY_SPLIT:
    case ICET_STRATEGY_REDUCE:
    case ICET_STRATEGY_VTREE: break;
    default: throw IceTFailure(ICET_INVALID_ENUM, "No strategy set. Use icetStrategy to set the strategy.");
  }
  if (!c.compositing->problem().empty()) throw IceTFailure(ICET_INVALID_VALUE, c.compositing->problem());
  if (!prerendered && (s.integer(ICET_PHYSICAL_RENDER_WIDTH) < s.integer(ICET_TILE_MAX_WIDTH) ||
                       s.integer(ICET_PHYSICAL_RENDER_HEIGHT) < s.integer(ICET_TILE_MAX_HEIGHT)))
    throw IceTFailure(ICET_INVALID_VALUE,
                      cat("scrim: error: the physical render size ", s.integer(ICET_PHYSICAL_RENDER_WIDTH), "x",
                          s.integer(ICET_PHYSICAL_RENDER_HEIGHT), " is smaller than the largest tile (",
                          s.integer(ICET_TILE_MAX_WIDTH), "x", s.integer(ICET_TILE_MAX_HEIGHT),
                          "); call icetPhysicalRenderSize with at least that"));

  s.set_boolean(ICET_IS_DRAWING_FRAME, true);
  const ImageBuffer* result = nullptr;
  FrameScratch f;
  try {
    const IceTInt tiles = s.integer(ICET_NUM_TILES);
    for (IceTInt t = 0; t < tiles; ++t) {
      c.compositing->before_render(s, t, expected_target(s, t));
      const TilePart part = prerendered ? prerendered_tile(c, t) : render_tile(c, f, t);
      const ImageBuffer* image = c.compositing->composite(s, t, part, f.render_seconds, f.render_end);
      if (t == displayed) result = image;
    }
  } catch (...) {
    s.set_boolean(ICET_IS_DRAWING_FRAME, false);
    throw;
  }
  s.set_boolean(ICET_IS_DRAWING_FRAME, false);

  const double total = wall_seconds() - start;
  s.set_double(ICET_TOTAL_DRAW_TIME, total);
  s.set_double(ICET_COMPOSITE_TIME, total - s.real(ICET_RENDER_TIME) - s.real(ICET_BUFFER_READ_TIME));
  s.set_double(ICET_BUFFER_WRITE_TIME, 0.0);
  return result ? result->handle() : IceTImage{nullptr};
}

}  // namespace

}  // namespace scrim::icet

using namespace scrim::icet;

IceTImage icetDrawFrame(const IceTDouble* projection_matrix, const IceTDouble* modelview_matrix,
                        const IceTFloat* background_color) {
  return guarded(IceTImage{nullptr}, [&] {
    state().set_boolean(ICET_PRE_RENDERED, false);
    return draw(projection_matrix, modelview_matrix, background_color);
  });
}

IceTImage icetCompositeImage(const IceTVoid* color_buffer, const IceTVoid* depth_buffer,
                             const IceTInt* valid_pixels_viewport, const IceTDouble* projection_matrix,
                             const IceTDouble* modelview_matrix, const IceTFloat* background_color) {
  return guarded(IceTImage{nullptr}, [&] {
    IceTContextStruct& c = context();
    State& s = c.state;
    const std::vector<IceTInt> g = s.integers(ICET_GLOBAL_VIEWPORT);
    s.set_boolean(ICET_PRE_RENDERED, true);
    c.compositing->render_buffer().view(static_cast<IceTEnum>(s.integer(ICET_COLOR_FORMAT)),
                                        static_cast<IceTEnum>(s.integer(ICET_DEPTH_FORMAT)), g[2], g[3], color_buffer,
                                        depth_buffer);
    if (valid_pixels_viewport)
      s.set_ints(ICET_RENDERED_VIEWPORT, {valid_pixels_viewport, 4});
    else
      s.set_ints(ICET_RENDERED_VIEWPORT, {});
    return draw(projection_matrix, modelview_matrix, background_color);
  });
}
