#include "dsrb_display.hpp"

#include <algorithm>

#include "dsrb_messages.hpp"
#include "exchange.hpp"
#include "scrim/image/fill.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/timer.hpp"

namespace scrim::composite::dsrb {

Display::Display(const Context& ctx, const Plan& plan, int frame, Stats& stats)
    : ctx_(ctx), plan_(plan), frame_(frame), stats_(stats) {
  TraceScope scope(stats.trace, "dsrb: final image");
  out_ = image::Image(ctx.width, ctx.height, Rect{0, 0, ctx.width, ctx.height}, image::Image::Uninitialised{});
  std::vector<Rect> reachable;  // (RGB lands where alpha must already be the background's 1)
  if (!opaque())
    for (std::size_t i = 0; i < plan.regions.size(); ++i)
      if (plan.reachable[i]) reachable.push_back(plan.regions[i]);
  image::fill_uncovered(out_, reachable, ctx.background);
  regions_left_ = static_cast<int>(std::count(plan.reachable.begin(), plan.reachable.end(), true));
}

bool Display::serve() {
  const comm::Communicator& comm = *ctx_.comm;
  bool any = false;
  while (std::optional<comm::Arrival> a = comm::probe(comm, comm::kAnySource, header_tag(frame_))) {
    const RegionHeader h = decode_header(comm::receive_ints(comm, *a));
    land(h.region, h.rect, h.runs, a->source);
    any = true;
  }
  for (auto it = landing_.begin(); it != landing_.end();) {
    int64_t words = 0;
    if (!it->request.test(it->piece ? &words : nullptr)) {
      ++it;
      continue;
    }
    if (it->piece) {  // over the background, which the region's rect already holds
      it->piece->arrived(words);
      const Piece piece = it->piece->take(stats_);
      Stopwatch clock;
      accumulate_in_front(out_, piece, ctx_.threads);
      stats_.blend_seconds += clock.seconds();
    }
    it = landing_.erase(it);
    --regions_left_;
    any = true;
  }
  return any;
}

void Display::land(int region, const Rect& rect, bool runs, int from) {
  if (region < 0 || region >= static_cast<int>(plan_.regions.size())) throw InternalError(cat("DSRB: a header for region ", region));
  const Rect& strip = plan_.regions[static_cast<std::size_t>(region)];
  const bool rgb = opaque();
  if (!rgb) {  // RGBA: background where the region's rect does not reach (and inside it, under runs)
    const Rect landing = runs ? Rect{} : rect;
    for (int y = strip.y0; y < strip.y1; ++y) {
      const bool in = !landing.empty() && y >= landing.y0 && y < landing.y1;
      image::fill_rect(out_, Rect{strip.x0, y, in ? landing.x0 : strip.x1, y + 1}, ctx_.background);
      if (in) image::fill_rect(out_, Rect{landing.x1, y, strip.x1, y + 1}, ctx_.background);
    }
  }
  if (rect.empty()) {
    --regions_left_;
    return;
  }
  Landing& l = landing_.emplace_back();
  if (runs) {
    l.piece.emplace(ctx_, rect);
    l.request = l.piece->receive(from, final_tag(region, frame_), ctx_, stats_);
    return;
  }
  const int channels = rgb ? 3 : 4;
  l.type.emplace(comm::Datatype::pixels_in_rows(rect.height(), rect.width(), channels, int64_t{4} * out_.width()));
  l.request = comm::Request::receive(*ctx_.comm, out_.row(rect.y0) + 4 * rect.x0, *l.type, from, final_tag(region, frame_));
  stats_.bytes_received += int64_t{4} * channels * rect.area();
  ++stats_.messages_received;
}

}  // namespace scrim::composite::dsrb
