// The partial images composite-bench composites (composite-internal to app): generated, computed
// from a synthetic volume's bricks, rendered, or read back from an earlier --dump; every rank
// makes its own, the same way on every run for a seed.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "scrim/comm/communicator.hpp"
#include "scrim/composite/compositor.hpp"
#include "scrim/base/box.hpp"
#include "scrim/image/image.hpp"
#include "scrim/volume/volume.hpp"

namespace scrim::app {

struct BenchInputs {
  image::Image mine;
  std::vector<int> order;
  double render_s = -1;  // this rank's render time (render:VOLUME), −1 for generated images
  double work = -1;      // this brick's visible voxels / the most of any brick (model:), −1 otherwise
  std::vector<int32_t> row_active;  // its pixels with alpha > 0 in each row of mine.rect()
};

// Premultiplied pixels with alpha up to 0.6 inside `rect`, the same on every run for a seed
// (timing-only simulation: uninitialised shared pixels).
image::Image random_image(int w, int h, const Rect& rect, unsigned seed);

// What model: sources show of a brick: the smallest value of `brick`, and the part of `owned`
// (voxel coordinates) whose voxels in `brick` lie above `lo` (what the default opacity ramp
// shows), grown by their interpolation reach and cut to `owned`; empty when none does. `count`
// gets their number.
double smallest_value(const volume::Volume& brick);
Box3d visible_part(const volume::Volume& brick, const Box3d& owned, double lo, int64_t& count);

// The screen size of a dump:DIR source, from its layout.json.
std::pair<int, int> dumped_size(const std::string& source);

// The images of --source SOURCE (dense, brick, model:…, render:VOLUME, dump:DIR) for a w × h
// screen. `reserved`: a rank that holds no image (−1: none); the others then hold the images of
// P − 1 ranks. Collective.
BenchInputs make_inputs(const std::string& source, unsigned seed, int w, int h, const comm::Communicator& world,
                        int reserved);

// Every rank's partial image on the display rank, in visibility order (outside the timed frames).
std::vector<image::Image> gather_inputs(const composite::Context& ctx, const image::Image& mine);

// --dump DIR: this rank's partial image, and (display rank) the layout that dump:DIR reads back.
void dump_inputs(const std::string& dir, const composite::Context& ctx, const image::Image& mine);

}  // namespace scrim::app
