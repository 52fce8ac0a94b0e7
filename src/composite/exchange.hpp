// The machinery the compositors share (composite-internal): pieces of images inside strips,
// the ordered accumulator, the radix-k round driver and the final gather.
#pragma once

#include <functional>
#include <span>
#include <vector>

#include "scrim/comm/request.hpp"
#include "scrim/comm/schedule.hpp"
#include "scrim/composite/compositor.hpp"
#include "wire.hpp"

namespace scrim::composite {

// The part of `image` inside `strip` (a strip is a row range of the full width): its rows are
// contiguous in the image's buffer, so it is sent and received in place, without packing.
Rect piece_rect(const image::Image& image, const Rect& strip);
std::span<const float> piece_floats(const image::Image& image, const Rect& piece);
std::span<float> piece_floats(image::Image& image, const Rect& piece);

// A blend buffer's start: acc = the part of `image` (or the piece) inside `piece`, transparent
// wherever that does not reach — only what it leaves uncovered is zeroed.
void start_from(image::Image& acc, const image::Image& image, const Rect& piece);
void start_from(image::Image& acc, const Piece& piece);

// Blends the contributions of one group into one image as they arrive, in visibility order:
// the group's members are positions 0..k−1 and this rank is `self`. Whenever the piece just in
// front of what has been blended so far, or just behind it, is there, it is blended; others
// wait their turn. The result covers `rect`, the bounding rect of all contributions.
class OrderedAccumulator {
 public:
  // `own` is this rank's contribution: the part of `image` inside `piece` (piece ⊆ rect). When it
  // covers the whole rect it initialises the accumulation directly; otherwise the rest is zeroed.
  // `between`, where given, runs between bands of rows of that start (16 MB each): the caller
  // lets MPI move the messages in flight meanwhile (comm::progress), for a start that would
  // otherwise hold the network still.
  OrderedAccumulator(const image::Image& image, const Rect& piece, const Rect& rect, int self, int members, int threads,
                     const std::function<void()>& between = {});
  // The piece of member `position` arrived (an empty piece when the member sends nothing);
  // blends whatever can be blended now.
  void arrive(int position, Piece piece, Stats& stats);
  // The same, blending nothing yet: pieces that arrived together are then blended in one sweep.
  void hold(int position, Piece piece);
  // Blends every held piece that is next to what has been blended, in one sweep.
  void drain(Stats& stats);
  bool complete() const { return front_ == 0 && back_ == members_ - 1; }
  image::Image take();

 private:
  image::Image acc_;
  std::vector<Piece> waiting_;
  std::vector<bool> arrived_;
  int front_, back_, members_, threads_;
};

// Waits for every posted receive and hands each piece, as it lands, to `acc` as member
// `members[i]` (requests[i] fills buffers[i]).
void accumulate_arrivals(std::vector<comm::Request>& requests, std::vector<IncomingPiece>& buffers,
                         const std::vector<int>& members, OrderedAccumulator& acc, Stats& stats);

// The state of the radix-k rounds after they ran: this rank's image for its final strip, and
// for every participant its strip and the rect of its image (the same on every rank).
struct RadixState {
  image::Image image;
  std::vector<Rect> strips;
  std::vector<Rect> rects;
};

// Where every participant's strip and image rect stand after `schedule` has run, from the
// rects they start with: the same computation run_radix does round by round, without any
// communication (for ranks that do not take part but receive the result).
RadixState radix_layout(const Context& ctx, const comm::RadixSchedule& schedule, std::vector<Rect> rects);

// Runs `schedule` over the participants `ranks` (ranks[v] is participant v, in visibility
// order). `mine` covers the whole screen's strip; `rects[v]` is participant v's rect. Ranks that
// are not participants must not call this.
RadixState run_radix(const Context& ctx, const std::vector<int>& ranks, const comm::RadixSchedule& schedule,
                     const image::Image& mine, std::vector<Rect> rects, Stats& stats);

// Every participant sends its final image (inside its strip) to the display rank, which puts the
// pieces in place and blends the background. Returns the final image on the display rank.
image::Image gather_to_display(const Context& ctx, const std::vector<int>& ranks, const image::Image& mine,
                               const std::vector<Rect>& rects, bool participant, Stats& stats);

// The final image made of `image`, which holds everything blended: widened to the full screen,
// over the background (a single rank's, or the display's once every piece is in).
image::Image final_image(image::Image image, const Context& ctx);

// Blends the background under `image` (nothing to do for a transparent background).
void blend_background(image::Image& image, const Context& ctx, Stats& stats);


}  // namespace scrim::composite
