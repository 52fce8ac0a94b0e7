#include "fragment_direct_send.hpp"

#include <algorithm>
#include <numeric>
#include <optional>
#include <utility>

#include "exchange.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/fault.hpp"
#include "scrim/base/timer.hpp"
#include "scrim/comm/schedule.hpp"

namespace scrim::composite {

namespace {

// A rect in one word, 16 bits a coordinate (compose_fragments takes this path only for screens
// below kDirectSendMaxSide pixels a side), so that every run's rect travels in one all-reduce.
int64_t pack(const Rect& r) {
  if (r.empty()) return 0;
  return int64_t{r.x0} | int64_t{r.y0} << 16 | int64_t{r.x1} << 32 | int64_t{r.y1} << 48;
}

Rect unpack(int64_t word) {
  auto field = [&](int shift) { return static_cast<int>((word >> shift) & 0xffff); };
  return {field(0), field(16), field(32), field(48)};
}

// The strips [first, last) whose rows meet `r`'s (strips are consecutive row ranges, top down,
// some perhaps empty): a run touches a few strips, not P, which keeps the set-up O(runs) at
// thousands of ranks.
std::pair<std::size_t, std::size_t> strips_meeting(const std::vector<Rect>& strips, const Rect& r) {
  if (r.empty()) return {0, 0};
  const auto first = std::partition_point(strips.begin(), strips.end(), [&](const Rect& s) { return s.y1 <= r.y0; });
  const auto last = std::partition_point(first, strips.end(), [&](const Rect& s) { return s.y0 < r.y1; });
  return {static_cast<std::size_t>(first - strips.begin()), static_cast<std::size_t>(last - strips.begin())};
}

// The strips for `count` owners (ranks 0 … count − 1), padded to P with empty strips below the
// covered area (so that the strips stay in row order).
std::vector<Rect> owned_strips(const Rect& covered, int count, int P, std::span<const int64_t> row_work) {
  std::vector<Rect> strips = comm::split_rows(covered, count, row_work);
  strips.resize(static_cast<std::size_t>(P), Rect{covered.x0, covered.y1, covered.x1, covered.y1});
  return strips;
}

// How many ranks own a strip: of P, P/2, P/4, …, 1, the count whose exchange the cost model
// (α a message, β a pixel sent, γ a pixel blended) prices lowest — the busiest owner's messages
// and pixels, the busiest sender's messages, and the display's α a strip. Every run's part in a
// strip is one message, so strips of a row or two (P in the thousands) make a message of every
// run at every row, where pixels cost little next to α.
int owner_count(const std::vector<Rect>& rects, const std::vector<int>& run_owners, const Rect& covered, int P,
                std::span<const int64_t> row_work, const model::Machine& m) {
  int best = P;
  double best_cost = -1;
  for (int count = P; count >= 1; count /= 2) {
    const std::vector<Rect> strips = owned_strips(covered, count, P, row_work);
    std::vector<double> received(static_cast<std::size_t>(P), 0), sent(static_cast<std::size_t>(P), 0);
    for (std::size_t g = 0; g < rects.size(); ++g) {
      const auto [first, last] = strips_meeting(strips, rects[g]);
      for (std::size_t v = first; v < last; ++v) {
        const int64_t pixels = intersect(rects[g], strips[v]).area();
        if (pixels == 0 || static_cast<int>(v) == run_owners[g]) continue;
        received[v] += m.alpha + (m.beta + m.gamma) * static_cast<double>(pixels);
        sent[static_cast<std::size_t>(run_owners[g])] += m.alpha;
      }
    }
    const double cost = *std::max_element(received.begin(), received.end()) +
                        *std::max_element(sent.begin(), sent.end()) + m.alpha * count;
    if (best_cost < 0 || cost < best_cost) best = count, best_cost = cost;
    if (count == 1) break;
  }
  return best;
}

}  // namespace

image::Image compose_runs_direct(const comm::Communicator& comm, const std::vector<int>& run_owners,
                                 const std::vector<image::Image>& mine, const FragmentFrame& frame, Stats& stats) {
  const int me = comm.rank(), P = comm.size();
  std::vector<int> ranks(static_cast<std::size_t>(P));
  std::iota(ranks.begin(), ranks.end(), 0);
  Rect my_bounds;
  for (const image::Image& run : mine) my_bounds = bounding(my_bounds, run.rect());
  const Context ctx = make_context(comm, ranks, my_bounds, frame.width, frame.height, frame.background,
                                   frame.display_rank, frame.options, frame.threads);
  Stopwatch clock;
  std::optional<TraceScope> setup(std::in_place, stats.trace, "buffer setup");
  // Every run's rect, and the strips of the area they cover.
  std::vector<std::size_t> my_runs;  // their positions in the global order
  for (std::size_t g = 0; g < run_owners.size(); ++g)
    if (run_owners[g] == me) my_runs.push_back(g);
  SCRIM_CHECK(my_runs.size() == mine.size());
  std::vector<int64_t> packed(run_owners.size(), 0);
  for (std::size_t i = 0; i < mine.size(); ++i) packed[my_runs[i]] = pack(mine[i].rect());
  comm.sum_in_place(packed);
  std::vector<Rect> rects(packed.size());
  Rect covered;
  for (std::size_t g = 0; g < packed.size(); ++g) covered = bounding(covered, rects[g] = unpack(packed[g]));
  const int owners = owner_count(rects, run_owners, covered, P, ctx.row_work, ctx.options.machine);
  stats.figures["strip_owners"] = owners;
  const std::vector<Rect> strips = owned_strips(covered, owners, P, ctx.row_work);
  const Rect& my_strip = strips[static_cast<std::size_t>(me)];

  // My strip: the part of every run inside it, in the global order. The accumulation starts
  // from this rank's first part there, or from an empty member in front of all when it has none.
  std::vector<std::size_t> parts;  // runs with a part here
  Rect held;
  for (std::size_t g = 0; g < rects.size(); ++g) {
    const Rect part = intersect(rects[g], my_strip);
    if (part.empty()) continue;
    parts.push_back(g);
    held = bounding(held, part);
  }
  const auto seed_at = std::find_if(parts.begin(), parts.end(), [&](std::size_t g) { return run_owners[g] == me; });
  const bool own_seed = seed_at != parts.end();
  const int shift = own_seed ? 0 : 1;  // positions of the parts behind the empty member
  const image::Image none(frame.width, frame.height, Rect{});
  const auto mine_of = [&](std::size_t g) -> const image::Image& {
    return mine[static_cast<std::size_t>(std::lower_bound(my_runs.begin(), my_runs.end(), g) - my_runs.begin())];
  };
  OrderedAccumulator acc(own_seed ? mine_of(*seed_at) : none, own_seed ? intersect(rects[*seed_at], my_strip) : Rect{},
                         held, own_seed ? static_cast<int>(seed_at - parts.begin()) : 0,
                         static_cast<int>(parts.size()) + shift, frame.threads);
  const int tag = comm::kRound;
  std::vector<comm::Request> receives;
  std::vector<IncomingPiece> buffers;
  std::vector<int> from;
  buffers.reserve(parts.size());
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const std::size_t g = parts[i];
    if (run_owners[g] == me) continue;
    buffers.emplace_back(ctx, intersect(rects[g], my_strip));
    from.push_back(static_cast<int>(i) + shift);
  }
  // One rank's runs reach the owner in the order it sends them (MPI does not overtake between
  // one pair of ranks with one tag), which is the order these receives are posted in.
  for (std::size_t i = 0, b = 0; i < parts.size(); ++i)
    if (run_owners[parts[i]] != me) receives.push_back(buffers[b++].receive(run_owners[parts[i]], tag, ctx, stats));
  setup.reset();

  std::optional<TraceScope> sending(std::in_place, stats.trace, "send");
  fault_point_round(1, me);
  Outbox sends(ctx, stats);
  // Owners in turn from the next rank on, so that the ranks do not all send to rank 0 first.
  std::vector<std::vector<std::size_t>> to(static_cast<std::size_t>(P));  // my runs that reach each strip
  for (std::size_t i = 0; i < mine.size(); ++i) {
    const auto [first, last] = strips_meeting(strips, mine[i].rect());
    for (std::size_t v = first; v < last; ++v) to[v].push_back(i);
  }
  for (int d = 1; d < P; ++d) {
    const int v = (me + d) % P;
    for (std::size_t i : to[static_cast<std::size_t>(v)])
      sends.send(mine[i], intersect(mine[i].rect(), strips[static_cast<std::size_t>(v)]), v, tag);
  }
  sending.reset();
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const std::size_t g = parts[i];
    if (run_owners[g] != me || (own_seed && parts.begin() + static_cast<std::ptrdiff_t>(i) == seed_at)) continue;
    Piece own;
    own.dense = mine_of(g).cropped(intersect(rects[g], my_strip), frame.threads);
    acc.arrive(static_cast<int>(i) + shift, std::move(own), stats);
  }
  accumulate_arrivals(receives, buffers, from, acc, stats);
  {
    TraceScope waiting(stats.trace, "send completion");
    sends.wait_all();
  }
  const image::Image strip_image = acc.take();

  // What every owner holds, for the display's gather (the others send theirs and need none).
  std::vector<Rect> held_by(static_cast<std::size_t>(P));
  if (me == frame.display_rank)
    for (const Rect& r : rects) {
      const auto [first, last] = strips_meeting(strips, r);
      for (std::size_t v = first; v < last; ++v) held_by[v] = bounding(held_by[v], intersect(r, strips[v]));
    }
  image::Image out = gather_to_display(ctx, ranks, strip_image, held_by, true, stats);
  stats.seconds += clock.seconds();
  return out;
}

}  // namespace scrim::composite
