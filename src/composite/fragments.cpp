#include "scrim/composite/fragments.hpp"

#include <algorithm>

#include "scrim/base/error.hpp"
#include "scrim/base/strings.hpp"
#include "scrim/image/blend.hpp"
#include "fragment_direct_send.hpp"

namespace scrim::composite {

namespace {

// The ranks of the runs of `owners`, front to back (consecutive fragments of one rank merged).
std::vector<int> runs_of(const std::vector<int>& owners) {
  std::vector<int> runs;
  for (int r : owners)
    if (runs.empty() || runs.back() != r) runs.push_back(r);
  return runs;
}

void add(Stats& sum, const Stats& s) {
  sum.bytes_sent += s.bytes_sent;
  sum.bytes_received += s.bytes_received;
  sum.messages_sent += s.messages_sent;
  sum.messages_received += s.messages_received;
  sum.seconds += s.seconds;
  sum.blend_seconds += s.blend_seconds;
  sum.encode_seconds += s.encode_seconds;
  sum.dense_bytes_sent += s.dense_bytes_sent;
  if (!s.decision.empty()) sum.decision = s.decision;
}

}  // namespace

std::vector<std::vector<int>> fragment_passes(const std::vector<int>& owners) {
  std::vector<std::vector<int>> passes(1);
  for (int r : runs_of(owners)) {
    if (std::find(passes.back().begin(), passes.back().end(), r) != passes.back().end()) passes.emplace_back();
    passes.back().push_back(r);
  }
  return passes;
}

image::Image compose_fragments(Compositor& compositor, const comm::Communicator& comm, const std::vector<int>& owners,
                               std::vector<image::Image> mine, const FragmentFrame& frame, Stats& stats,
                               FragmentOutcome* outcome) {
  const int me = comm.rank(), P = comm.size();
  const auto mine_count = std::count(owners.begin(), owners.end(), me);
  SCRIM_CHECK(static_cast<std::size_t>(mine_count) == mine.size());
  // This rank's runs, each blended into one image over the bounding rect of its fragments,
  // front to back (a run of one fragment is that fragment).
  std::vector<image::Image> runs;
  {
    std::size_t next = 0;
    for (std::size_t i = 0; i < owners.size();) {
      std::size_t end = i + 1;
      while (end < owners.size() && owners[end] == owners[i]) ++end;
      if (owners[i] == me) {
        if (end - i == 1) {
          runs.push_back(std::move(mine[next++]));
        } else {
          Rect bounds;
          for (std::size_t k = next; k < next + (end - i); ++k) bounds = bounding(bounds, mine[k].rect());
          image::Image run(frame.width, frame.height, bounds);
          for (std::size_t k = i; k < end; ++k) image::accumulate_under(run, mine[next++], frame.threads);
          runs.push_back(std::move(run));
        }
      }
      i = end;
    }
  }
  const std::vector<std::vector<int>> plan = fragment_passes(owners);
  const bool fits = std::max(frame.width, frame.height) <= kDirectSendMaxSide;
  if (frame.path == FragmentPath::direct_send && !fits)
    throw Error(cat("direct send over fragments takes screens up to ", kDirectSendMaxSide, " pixels a side, not ",
                    frame.width, "x", frame.height, "; composite in passes or render a smaller image"));
  const bool direct = frame.path == FragmentPath::direct_send ||
                      (frame.path == FragmentPath::automatic && fits && static_cast<int>(plan.size()) > kPassesKept);
  if (outcome) *outcome = {static_cast<int>(plan.size()), direct};
  if (direct) return compose_runs_direct(comm, runs_of(owners), runs, frame, stats);
  // One pass: the frame is one compose() call with the real background, as for one image per rank.
  const bool one = plan.size() == 1;
  const image::Rgba pass_background = one ? frame.background : image::Rgba{0, 0, 0, 0};
  image::Image result;
  std::size_t next_run = 0;
  for (const std::vector<int>& ranks : plan) {
    std::vector<int> order = ranks;
    for (int r = 0; r < P; ++r)
      if (std::find(ranks.begin(), ranks.end(), r) == ranks.end()) order.push_back(r);
    const bool here = std::find(ranks.begin(), ranks.end(), me) != ranks.end();
    image::Image image = here ? std::move(runs[next_run++]) : image::Image(frame.width, frame.height, Rect{});
    Context ctx = make_context(comm, order, image.rect(), frame.width, frame.height, pass_background, frame.display_rank,
                               frame.options, frame.threads);
    compositor.validate(ctx);
    Stats pass_stats;
    pass_stats.trace = stats.trace;
    if (compositor.overlaps_rendering() && P > 1) compositor.start(ctx, pass_stats);
    compositor.prepare(image, ctx);
    image::Image composed = compositor.compose(image, ctx, pass_stats);
    add(stats, pass_stats);
    if (me != frame.display_rank) continue;
    if (result.width() == 0)
      result = std::move(composed);
    else
      image::accumulate_under(result, composed, frame.threads);
  }
  SCRIM_CHECK(next_run == runs.size());
  if (me == frame.display_rank && !(result.rect() == result.full_rect())) result = result.expanded();
  if (me == frame.display_rank && !one)
    image::blend_background(result.floats().data(), result.pixel_count(), frame.background, frame.threads);
  return result;
}

}  // namespace scrim::composite
