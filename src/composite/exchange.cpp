#include "exchange.hpp"
#include "scrim/base/fault.hpp"

#include <algorithm>
#include <optional>

#include "blend_sweep.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/simulation.hpp"
#include "scrim/base/timer.hpp"
#include "scrim/image/blend.hpp"
#include "scrim/image/fill.hpp"

namespace scrim::composite {

using image::Image;

Rect piece_rect(const Image& image, const Rect& strip) { return intersect(image.rect(), strip); }

std::span<const float> piece_floats(const Image& image, const Rect& piece) {
  if (piece.empty()) return {};
  SCRIM_CHECK(piece.x0 == image.rect().x0 && piece.x1 == image.rect().x1);
  return {image.row(piece.y0), static_cast<std::size_t>(4 * piece.area())};
}

std::span<float> piece_floats(Image& image, const Rect& piece) {
  if (piece.empty()) return {};
  SCRIM_CHECK(piece.x0 == image.rect().x0 && piece.x1 == image.rect().x1);
  return {image.row(piece.y0), static_cast<std::size_t>(4 * piece.area())};
}

OrderedAccumulator::OrderedAccumulator(const Image& image, const Rect& piece, const Rect& rect, int self, int members,
                                       int threads, const std::function<void()>& between)
    : acc_(image.width(), image.height(), rect, Image::Uninitialised{}),
      waiting_(static_cast<std::size_t>(members)),
      arrived_(static_cast<std::size_t>(members), false),
      front_(self),
      back_(self),
      members_(members),
      threads_(threads) {
  arrived_[static_cast<std::size_t>(self)] = true;
  if (!between) {
    start_from(acc_, image, piece);
    return;
  }
  const int band = std::max(1, (1 << 20) / std::max(1, rect.width()));  // 16 MB of float RGBA pixels
  for (int y = rect.y0; y < rect.y1; y += band) {
    image::zero_outside(acc_, piece, y, y + band);
    image::copy_rect(acc_, image, intersect(piece, Rect{rect.x0, y, rect.x1, std::min(rect.y1, y + band)}));
    between();
  }
}

void start_from(Image& acc, const Image& image, const Rect& piece) {
  image::zero_outside(acc, piece);
  image::copy_rect(acc, image, piece);
}

void start_from(Image& acc, const Piece& piece) {
  if (!piece.is_sparse) return start_from(acc, piece.dense, piece.rect());
  image::zero_outside(acc, piece.rect());
  copy_into(acc, piece);
}

void OrderedAccumulator::arrive(int position, Piece piece, Stats& stats) {
  hold(position, std::move(piece));
  drain(stats);
}

void OrderedAccumulator::hold(int position, Piece piece) {
  waiting_[static_cast<std::size_t>(position)] = std::move(piece);
  arrived_[static_cast<std::size_t>(position)] = true;
}

void OrderedAccumulator::drain(Stats& stats) {
  if (!(front_ > 0 && arrived_[static_cast<std::size_t>(front_ - 1)]) &&
      !(back_ < members_ - 1 && arrived_[static_cast<std::size_t>(back_ + 1)]))
    return;
  TraceScope scope(stats.trace, "blend");
  Stopwatch clock;
  // Grow the blended run [front_, back_] while its neighbours are there: front pieces go in
  // front of the accumulation, back pieces behind it, all in one sweep (blend_sweep.hpp). Over is
  // associative, so any interleaving of the two sides gives the same image.
  const int front = front_, back = back_;
  std::vector<Layer> layers;
  while (front_ > 0 && arrived_[static_cast<std::size_t>(front_ - 1)])
    layers.push_back(Layer::of(waiting_[static_cast<std::size_t>(--front_)], Layer::Op::in_front));
  while (back_ < members_ - 1 && arrived_[static_cast<std::size_t>(back_ + 1)])
    layers.push_back(Layer::of(waiting_[static_cast<std::size_t>(++back_)], Layer::Op::behind));
  blend_sweep(acc_, layers, threads_);
  for (int m = front_; m < front; ++m) waiting_[static_cast<std::size_t>(m)] = Piece();
  for (int m = back + 1; m <= back_; ++m) waiting_[static_cast<std::size_t>(m)] = Piece();
  stats.blend_seconds += clock.seconds();
}

Image OrderedAccumulator::take() {
  SCRIM_CHECK(complete());
  return std::move(acc_);
}

void accumulate_arrivals(std::vector<comm::Request>& requests, std::vector<IncomingPiece>& buffers,
                         const std::vector<int>& members, OrderedAccumulator& acc, Stats& stats) {
  auto hold = [&](std::size_t i, int64_t words) {
    IncomingPiece& in = buffers[i];
    in.arrived(words);
    acc.hold(members[i], in.take(stats));
  };
  while (true) {
    int done;
    int64_t words = 0;
    {
      TraceScope waiting(stats.trace, "receive / wait");
      done = comm::wait_any(requests, &words);
    }
    if (done < 0) return;
    hold(static_cast<std::size_t>(done), words);
    // And every other piece already there, so that one sweep blends them all. (Not in the
    // simulation, where a test costs simulated time and blending is charged piece by piece.)
    if (!sim::timing_only())
      for (std::size_t i = 0; i < requests.size(); ++i)
        if (!requests[i].done() && requests[i].test(&words)) hold(i, words);
    acc.drain(stats);
  }
}

namespace {

// One round's effect on every participant's strip and rect.
void advance(const comm::RadixSchedule& schedule, int j, std::span<const int64_t> work, std::vector<Rect>& strips,
             std::vector<Rect>& rects) {
  const int k = schedule.rounds()[static_cast<std::size_t>(j)].k;
  const int P = static_cast<int>(strips.size());
  std::vector<Rect> next_strips(strips.size()), next_rects(rects.size());
  for (int u = 0; u < P; ++u) {
    next_strips[static_cast<std::size_t>(u)] =
        comm::split_rows(strips[static_cast<std::size_t>(u)], k, work)[static_cast<std::size_t>(schedule.digit(j, u))];
    Rect r;
    for (int m : schedule.group(j, u))
      r = bounding(r, intersect(rects[static_cast<std::size_t>(m)], next_strips[static_cast<std::size_t>(u)]));
    next_rects[static_cast<std::size_t>(u)] = r;
  }
  strips = std::move(next_strips);
  rects = std::move(next_rects);
}

}  // namespace

// The first strip every participant splits: what some rank covers, not the whole screen, so
// that over sparse images (bricks filling a corner) the pieces are equal shares of real pixels.
// Pixels outside it are background on the display rank.
static Rect covered_bounds(const std::vector<Rect>& rects) {
  Rect all;
  for (const Rect& r : rects) all = bounding(all, r);
  return all;
}

RadixState radix_layout(const Context& ctx, const comm::RadixSchedule& schedule, std::vector<Rect> rects) {
  std::vector<Rect> strips(rects.size(), covered_bounds(rects));
  for (int j = 0; j < static_cast<int>(schedule.rounds().size()); ++j) advance(schedule, j, ctx.row_work, strips, rects);
  return {image::Image(), std::move(strips), std::move(rects)};
}

RadixState run_radix(const Context& ctx, const std::vector<int>& ranks, const comm::RadixSchedule& schedule,
                     const Image& input, std::vector<Rect> rects, Stats& stats) {
  const comm::Communicator& comm = *ctx.comm;
  const int P = static_cast<int>(ranks.size());
  const int v = static_cast<int>(std::find(ranks.begin(), ranks.end(), comm.rank()) - ranks.begin());
  SCRIM_CHECK_LT(v, P);
  std::vector<Rect> strips(static_cast<std::size_t>(P), covered_bounds(rects));
  Image held;  // this rank's image after the last round (the input until the first one)
  for (int j = 0; j < static_cast<int>(schedule.rounds().size()); ++j) {
    fault_point_round(j + 1, comm.rank());
    const Image& mine = j == 0 ? input : held;
    const int k = schedule.rounds()[static_cast<std::size_t>(j)].k;
    const int tag = comm::kRound + j;
    // Every participant's next strip and image rect: the same computation on every rank, so
    // every receiver knows the size of every piece it will get.
    std::vector<Rect> next_strips = strips, next_rects = rects;
    advance(schedule, j, ctx.row_work, next_strips, next_rects);
    std::optional<TraceScope> setup(std::in_place, stats.trace, "buffer setup");
    const std::vector<int> group = schedule.group(j, v);
    const std::vector<Rect> parts = comm::split_rows(strips[static_cast<std::size_t>(v)], k, ctx.row_work);
    const int self = schedule.digit(j, v);
    const Rect& my_part = parts[static_cast<std::size_t>(self)];
    OrderedAccumulator acc(mine, piece_rect(mine, my_part), next_rects[static_cast<std::size_t>(v)], self, k,
                           ctx.threads);
    // Receives first, then sends.
    std::vector<comm::Request> receives;
    std::vector<IncomingPiece> buffers;
    std::vector<int> from;
    for (int m : group) {
      if (m == v) continue;
      Rect piece = intersect(rects[static_cast<std::size_t>(m)], my_part);
      if (piece.empty()) {
        acc.arrive(schedule.digit(j, m), Piece(), stats);
        continue;
      }
      buffers.emplace_back(ctx, piece);
      from.push_back(schedule.digit(j, m));
    }
    for (std::size_t i = 0, b = 0; i < group.size(); ++i) {
      const int m = group[i];
      if (m == v || intersect(rects[static_cast<std::size_t>(m)], my_part).empty()) continue;
      receives.push_back(buffers[b++].receive(ranks[static_cast<std::size_t>(m)], tag, ctx, stats));
    }
    setup.reset();
    std::optional<TraceScope> sending(std::in_place, stats.trace, "send");
    Outbox sends(ctx, stats);
    for (int m : group) {
      if (m == v) continue;
      sends.send(mine, piece_rect(mine, parts[static_cast<std::size_t>(schedule.digit(j, m))]),
                 ranks[static_cast<std::size_t>(m)], tag);
    }
    sending.reset();
    accumulate_arrivals(receives, buffers, from, acc, stats);
    {
      TraceScope waiting(stats.trace, "send completion");
      sends.wait_all();
    }
    held = acc.take();
    strips = std::move(next_strips);
    rects = std::move(next_rects);
  }
  if (schedule.rounds().empty()) held = input;
  return {std::move(held), std::move(strips), std::move(rects)};
}

Image gather_to_display(const Context& ctx, const std::vector<int>& ranks, const Image& mine,
                        const std::vector<Rect>& rects, bool participant, Stats& stats) {
  const comm::Communicator& comm = *ctx.comm;
  TraceScope scope(stats.trace, "final gather");
  fault_point("gather", comm.rank());
  if (comm.rank() != ctx.display_rank) {
    if (participant) {
      Outbox outbox(ctx, stats);
      outbox.send(mine, mine.rect(), ctx.display_rank, comm::kGather);
      outbox.wait_all();
    }
    return Image();
  }
  // The final strips partition the screen; only what their images leave uncovered is zeroed.
  Image out(ctx.width, ctx.height, Rect{0, 0, ctx.width, ctx.height}, Image::Uninitialised{});
  image::fill_uncovered(out, rects, image::Rgba{0, 0, 0, 0});
  std::vector<comm::Request> receives;
  std::vector<IncomingPiece> buffers;
  for (std::size_t u = 0; u < ranks.size(); ++u) {
    if (rects[u].empty()) continue;
    if (ranks[u] == comm.rank()) {
      image::copy_into(out, mine);
      continue;
    }
    buffers.emplace_back(ctx, rects[u]);
    receives.push_back(buffers.back().receive(ranks[u], comm::kGather, ctx, stats));
  }
  while (true) {
    int64_t words = 0;
    const int done = comm::wait_any(receives, &words);
    if (done < 0) break;
    IncomingPiece& in = buffers[static_cast<std::size_t>(done)];
    in.arrived(words);
    copy_into(out, in.take(stats));
  }
  blend_background(out, ctx, stats);
  return out;
}

void blend_background(Image& image, const Context& ctx, Stats& stats) {
  const image::Rgba& bg = ctx.background;
  if (bg.r == 0 && bg.g == 0 && bg.b == 0 && bg.a == 0) return;  // over transparent changes nothing
  Stopwatch clock;
  image::blend_background(image.floats().data(), image.pixel_count(), bg, ctx.threads);
  stats.blend_seconds += clock.seconds();
}

Image final_image(Image image, const Context& ctx) {
  if (image.rect() != image.full_rect()) image = image.expanded();
  Stats ignored;
  blend_background(image, ctx, ignored);
  return image;
}

}  // namespace scrim::composite
