// What a context keeps for compositing from frame to frame — its MPI communicators, scrim's
// compositor, the render buffer and the image it returns — and the compositing of one tile:
// every rank's part of the tile, to the tile's display rank.
//
// The environment variable SCRIM_ICET_COMPOSITOR chooses the algorithm: auto (the default),
// radix-k, tod-tree, dsrb, or any ordered compositor of `scrim --list-compositors`.
//   blend, RGBA float:  that scrim compositor, on the float pixels as they are;
//   blend, RGBA ubyte:  radix-k and auto run radix-k on the bytes themselves with IceT's 8-bit
//                       arithmetic (radix_composite: IceT's image to the bit up to 8 ranks, 4 bytes
//                       a pixel on the wire); the others run the scrim compositor on float32 (exact,
//                       rounded once: pixels.hpp) — TOD-Tree and DSRB have no 8-bit form;
//   z-buffer:           radix_composite with the closest-depth rule, whatever the name.
#pragma once

#include <mpi.h>

#include <algorithm>
#include <memory>
#include <string>

#include "image.hpp"
#include "projection.hpp"
#include "radix_composite.hpp"
#include "scrim/base/rect.hpp"
#include "scrim/comm/communicator.hpp"
#include "scrim/composite/compositor.hpp"
#include "state.hpp"

namespace scrim::icet {

// This rank's part of one tile: the pixels of `image` inside `screen` (a viewport of the image),
// which land at `target` in the tile (a viewport of the tile, the same size). No image, or an
// empty target: this rank has nothing in the tile.
struct TilePart {
  const ImageBuffer* image = nullptr;
  Viewport screen{}, target{};
  bool empty() const { return image == nullptr || target[2] <= 0 || target[3] <= 0; }
};

// The bounding rect, in tile coordinates, of the part's target pixels for which `drawn(row, x)`
// holds, `row` being what `row_at(y)` gives for row y of the target.
template <typename RowAt, typename Drawn>
Rect drawn_rect(const TilePart& p, RowAt row_at, Drawn drawn) {
  int x0 = p.target[2], x1 = 0, y0 = p.target[3], y1 = 0;
  const int w = p.target[2];
  for (int y = 0; y < p.target[3]; ++y) {
    const auto row = row_at(y);
    int first = 0;
    while (first < w && !drawn(row, first)) ++first;
    if (first == w) continue;
    int last = w - 1;
    while (!drawn(row, last)) --last;
    x0 = std::min(x0, first);
    x1 = std::max(x1, last + 1);
    y0 = std::min(y0, y);
    y1 = y + 1;
  }
  if (x1 <= x0) return {};
  return {p.target[0] + x0, p.target[1] + y0, p.target[0] + x1, p.target[1] + y1};
}

// The environment variable that names the compositor, and the one used without it.
inline constexpr const char* kCompositorVariable = "SCRIM_ICET_COMPOSITOR";
inline constexpr const char* kDefaultCompositor = "auto";

class Compositing {
 public:
  // Collective over `comm` (duplicates it): reads SCRIM_ICET_COMPOSITOR and checks that every
  // rank names the same compositor. A bad name is remembered and reported by every frame.
  Compositing(MPI_Comm comm, const State& s);
  ~Compositing();
  Compositing(const Compositing&) = delete;
  Compositing& operator=(const Compositing&) = delete;

  const std::string& compositor_name() const { return name_; }
  // Empty when the compositor can run; else why not (the same on every rank).
  const std::string& problem() const { return problem_; }

  // The buffer the draw callback renders into (physical render size, current formats).
  ImageBuffer& render_buffer() { return render_buffer_; }

  // Called on every rank before it renders `tile`, with the part of the tile its geometry may
  // cover: a compositor that composites while others still render (DSRB; auto once it chose
  // DSRB) starts here. Collective.
  void before_render(const State& s, int tile, const Viewport& expected);

  // Collective: composites `tile` from every rank's part. Returns the tile's image on its
  // display rank (in the state's formats), null elsewhere. Adds to the state's timers.
  const ImageBuffer* composite(State& s, int tile, const TilePart& mine, double render_seconds, double render_end);

 private:
  bool blends_bytes(const State& s) const;
  const ImageBuffer* blend(State& s, int tile, const TilePart& mine, double render_seconds, double render_end);
  const ImageBuffer* blend_bytes(State& s, int tile, const TilePart& mine);
  const ImageBuffer* depth(State& s, int tile, const TilePart& mine);
  composite::Compositor& compositor();

  comm::Communicator blend_comm_;  // scrim's compositors
  MPI_Comm radix_comm_ = MPI_COMM_NULL;  // radix_composite
  std::string name_, problem_;
  std::unique_ptr<composite::Compositor> compositor_;
  std::unique_ptr<composite::Context> started_;  // the context a compositor started with before rendering
  composite::Stats stats_;                        // what start() and compose() of one tile report into
  int started_tile_ = -1;
  ImageBuffer render_buffer_, result_;
  BufferPool pool_;  // radix_composite's buffers, from frame to frame
};

}  // namespace scrim::icet
