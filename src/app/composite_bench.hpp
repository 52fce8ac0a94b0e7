// composite-bench's run (the command line is composite_bench_command.cpp): every compositor (scrim's
// and IceT's) on the same partial images, in the same run, frame after frame.
//
// --warmup untimed frames (one by default), then N frames. A frame starts after a barrier;
// each rank then "renders" for the time --render-delay gives it (none by default) and
// composites. Compositors that overlap compositing with rendering (DSRB) start at once and are
// served while ranks wait; the others start, as in scrim render, after every rank has rendered
// (--start synchronous, the default), or each as soon as its own render ends (--start
// asynchronous). The time of a frame is the compositing time of ch. 6: from the moment the
// slowest rank finished rendering to the final image being complete on the display rank (with
// no delay: from the barrier).
// Per compositor: min, median and max of it, the median whole frame, bytes sent (the most any
// rank sent, and the total), and the largest absolute difference from the serial
// front-to-back reference on the same images (computed outside the timed frames); and the
// median over frames 1–5 of the run, its warm-up included, apart from frames 6 on (auto explores
// in its first frames: what a user waits for first, and what the steady state is).
//
// --interleave runs the first frame of every compositor (and encoding), then the second of every
// one, and so on, so that a busy spell of a shared machine falls on all of them alike: the way
// to compare them where single runs drift by more than the difference.
//
// A compositor that sets a rank aside (DSRB's dedicated scheduler, the last rank) gets it with
// an empty image; when one is listed, every compositor of the run gets the same P − 1 images.
#pragma once

#include <string>

#include "composite_flags.hpp"

namespace scrim::app {

struct BenchFlags {
  std::string size, source = "dense", compositors = "all", json, dump, background = "0,0,0,0", trace;
  std::string render_delay = "none", start = "synchronous";
  std::string encodings;  // several --encoding values, each compositor run with each, in one run
  CompositeFlags compositing;
  int frames = 10, warmup = 1, threads = 0;
  unsigned seed = 1, delay_seed = 1;
  bool interleave = false;   // frame by frame through the compositors, not one compositor's frames in a row
  bool timing_only = false;  // SMPI builds: shared pixel buffers, blending charged as γ per pixel
  bool encode_in_frame = false;  // sparse encodings: no runs made with the inputs (as a renderer makes them)
  double gamma = -1;         // s/pixel for --timing-only (default: the machine's, --params)
  double sim_active = 1;     // --timing-only: the modelled active share of every piece (sparse encodings)
};


// Runs the benchmark; collective.
void run_bench(const BenchFlags& f);

}  // namespace scrim::app
