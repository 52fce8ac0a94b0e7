// DSRB's display rank (composite-internal; dsrb.cpp): the final image is the receive buffer
// (Alg. 4: "create a buffer for final receive, launch asynchronous MPI receive for final image").
// Each finished region's header names its rect; its pixels then land in place — RGB over an
// opaque background, else RGBA — and the rest of its strip is background. A region the
// scheduler finds empty arrives as a header of no pixels; what no rank can reach is background
// from the start.
#pragma once

#include <list>
#include <optional>

#include "dsrb_plan.hpp"
#include "wire.hpp"
#include "scrim/comm/request.hpp"
#include "scrim/composite/compositor.hpp"

namespace scrim::composite::dsrb {

class Display {
 public:
  Display(const Context& ctx, const Plan& plan, int frame, Stats& stats);
  Display(const Display&) = delete;
  Display& operator=(const Display&) = delete;

  // Takes in the headers and the regions that have landed; false when nothing happened.
  bool serve();
  bool complete() const { return regions_left_ == 0; }
  image::Image take() { return std::move(out_); }

 private:
  // A region in flight: finished pixels landing in place (type), or the wire's pieces of the
  // holder's blend buffer before the background (piece), blended over it on arrival.
  struct Landing {
    std::optional<comm::Datatype> type;
    comm::Request request;
    std::optional<IncomingPiece> piece;
  };
  void land(int region, const Rect& rect, bool runs, int from);
  bool opaque() const { return ctx_.background.a == 1.0f && !ctx_.options.keep_alpha; }

  const Context& ctx_;
  const Plan& plan_;
  int frame_;
  Stats& stats_;
  image::Image out_;
  std::list<Landing> landing_;
  int regions_left_ = 0;  // regions not yet complete in out_
};

}  // namespace scrim::composite::dsrb
