// The display's end of TOD-Tree's stage 3 (tod_tree_driver.hpp).
#include <algorithm>

#include "exchange.hpp"
#include "scrim/image/fill.hpp"
#include "wire.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/timer.hpp"
#include "scrim/composite/tod_tree_driver.hpp"
#include "scrim/image/blend.hpp"
#include "scrim/image/packed_rows.hpp"

namespace scrim::composite {

TodTreeGather::TodTreeGather(const TodTreePlan& plan, int channels, const Context& ctx, Stats& stats)
    : plan_(plan), ctx_(ctx), stats_(stats), channels_(channels) {
  // Before anything lands: background where no region reaches. (The background, like every
  // scrim colour, is premultiplied: what a transparent pixel becomes over it.) Where RGB lands,
  // alpha must already be the background's 1, so then the whole image is filled; RGBA regions
  // overwrite everything, and only what they leave is filled.
  out_ = image::Image(ctx.width, ctx.height, Rect{0, 0, ctx.width, ctx.height}, image::Image::Uninitialised{});
  std::vector<Rect> finished;
  if (channels == 4)
    for (int region = 0; region < plan.layout.regions(); ++region) finished.push_back(plan.final_rect(region));
  image::fill_uncovered(out_, finished, ctx.background);
  // One receive per region another rank holds, in region order (a holder of several sends them
  // in that order, with one tag), into its place in the final image.
  for (int region = 0; region < plan.layout.regions(); ++region) {
    const Rect rect = plan.final_rect(region);
    const int holder = ctx.order[static_cast<std::size_t>(plan.layout.owner(plan.root, region))];
    if (rect.empty() || holder == ctx.rank()) continue;
    rects_.push_back(rect);
    types_.push_back(comm::Datatype::pixels_in_rows(rect.height(), rect.width(), channels, int64_t{4} * ctx.width));
    receives_.push_back(comm::Request::receive(*ctx.comm, out_.row(rect.y0) + 4 * rect.x0, types_.back(), holder, comm::kGather));
    ++stats.messages_received;
  }
}

void TodTreeGather::place(int region, const float* packed) {
  const Rect rect = plan_.final_rect(region);
  if (!rect.empty()) image::unpack_rows(packed, channels_, rect, out_);
}

image::Image TodTreeGather::receive_all() {
  for (std::size_t left = receives_.size(); left > 0; --left) {
    int64_t words = 0;
    const std::size_t i = static_cast<std::size_t>(comm::wait_any(receives_, &words));
    const Rect& rect = rects_[i];
    if (words == int64_t{channels_} * rect.area()) {  // finished pixels, in place
      stats_.bytes_received += 4 * words;
      continue;
    }
    // The wire's pieces of the holder's blend buffer, spread over the region's rows in the
    // receive's layout: gathered out, decoded, blended over the background there. (No probing
    // for the length: a dense region costs the same under every encoding.)
    IncomingPiece in(ctx_, rect);
    std::span<float> into = in.buffer();
    SCRIM_CHECK(words >= 0 && static_cast<std::size_t>(words) <= into.size());
    image::gather_words(out_, rect, channels_, words, into.data());
    in.arrived(words);
    const Piece piece = in.take(stats_);
    Stopwatch clock;
    image::fill_rect(out_, rect, ctx_.background);  // the words landed there
    accumulate_in_front(out_, piece, ctx_.threads);
    stats_.blend_seconds += clock.seconds();
  }
  return std::move(out_);
}

}  // namespace scrim::composite
