// Several partial images per rank: a rank renders each of its blocks (or pieces of blocks,
// partition::BoxOrder) into an image of its own, and the images of all ranks are composited in
// the one global visibility order, by any compositor, exactly.
//
// First, on each rank, the fragments that are consecutive in the global order (a run) are
// blended into one image: nothing is sent for them. Where every rank's fragments form one run,
// that is one image per rank and the frame is one ordinary compose() call. Where a rank's runs
// are not contiguous (another rank's fragment lies between two of them for this camera), the
// runs are cut into passes: consecutive runs, from the front, as long as no rank appears twice.
// Each pass is one compose() call of the unchanged compositor over every rank (a rank with no
// run in the pass gives an empty image, which lies anywhere in the order); the display rank
// blends the passes' images front to back and the background once, at the end. Passes are
// consecutive in the order and each is exact, so the frame is exact with every compositor.
//
// Each pass costs a whole compose() (its latency, its gather) and the display's blend of its
// image, so where the runs need more than kPassesKept = 1 pass (a checkerboard of blocks: 12 on
// four ranks) the frame goes instead in one round of direct send over the runs
// (fragment_direct_send.hpp: each rank sends each run's part of each of P row strips to the
// strip's owner, which blends them in the global order; the display gathers the strips). That
// path is exact too, but it is direct send whatever the compositor: the user's compositor (its
// tree, its schedule, IceT, DSRB's overlap with rendering) composites the frames of one pass,
// direct send those of more. FragmentPath forces either.
#pragma once

#include <vector>

#include "scrim/comm/communicator.hpp"
#include "scrim/composite/compositor.hpp"
#include "scrim/image/image.hpp"

namespace scrim::composite {

// The passes a global fragment order needs: `owners[i]` is fragment i's rank, front to back. Each
// pass lists the ranks of its runs front to back, each rank at most once. At least one pass
// (with no ranks where there are no fragments).
std::vector<std::vector<int>> fragment_passes(const std::vector<int>& owners);

// How compose_fragments composites runs that need several passes.
enum class FragmentPath {
  automatic,    // the compositor where kPassesKept passes do, else direct send over the runs
  passes,       // always the passes, each a compose() of the given compositor
  direct_send,  // always one round of direct send over the runs (also for one pass)
};
// The most passes kept under FragmentPath::automatic. Measured (BENCHMARKS.md, issue 37): on four
// ranks direct send over the runs took 0.6-0.84 of two radix-k passes' compositing time; at 1,024
// simulated ranks one TOD-Tree pass cost 1.18 ms and direct send over the same runs 1.34 ms, so
// two passes (2.4 ms and the display's blend) lose to it too.
constexpr int kPassesKept = 1;
// Direct send packs a rect in one word: screens up to this side (automatic keeps the passes above).
constexpr int kDirectSendMaxSide = 32767;

// What compose_fragments needs of the frame besides the images.
struct FragmentFrame {
  int width = 0, height = 0;
  image::Rgba background{0, 0, 0, 0};  // blended once, at the end
  int display_rank = 0;
  Options options;
  int threads = 0;
  FragmentPath path = FragmentPath::automatic;
};

// What compose_fragments did.
struct FragmentOutcome {
  int passes = 0;            // the passes the order needs (fragment_passes), whichever path ran
  bool direct_send = false;  // they went in one round of direct send over the runs
};

// Collective. `owners`: every fragment's rank front to back (the same on every rank); `mine`:
// this rank's fragments in the order they appear there (each with its rect). The final image on
// the display rank, an empty one elsewhere; `stats` sums the passes, and `outcome` (when given)
// says what ran. Throws the same Error on every rank for a bad context (make_context's checks,
// FragmentPath::direct_send on a screen over kDirectSendMaxSide); a failure inside compose()
// propagates as the compositor's does.
image::Image compose_fragments(Compositor& compositor, const comm::Communicator& comm, const std::vector<int>& owners,
                               std::vector<image::Image> mine, const FragmentFrame& frame, Stats& stats,
                               FragmentOutcome* outcome = nullptr);

}  // namespace scrim::composite
