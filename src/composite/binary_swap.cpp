// Binary swap (Ma et al. 1994; dissertation sec. 2.7, eq. 4.6): in log₂ P rounds, partners
// adjacent in visibility order swap halves of their current strip and blend the half they keep.
// For P not a power of two the extra ranks are folded in first: with P' the largest power of two
// below P, the first 2(P − P') ranks in visibility order pair up (0,1), (2,3), …, the back one of
// each pair sends its whole image to the front one, and P' images — still contiguous in
// visibility order — go on to swap. (The "2-3 swap" alternative keeps every rank busy but needs
// uneven groups; folding keeps the schedule a plain radix-2 one.) Ordered, any P, sparse.
#include <bit>

#include "exchange.hpp"
#include "scrim/composite/compositor.hpp"
#include "scrim/image/blend.hpp"

namespace scrim::composite {

namespace {

class BinarySwap final : public Compositor {
 public:
  std::string name() const override { return "binary-swap"; }

  image::Image compose(const image::Image& mine, const Context& ctx, Stats& stats) override {
    const comm::Communicator& comm = *ctx.comm;
    const int P = ctx.size();
    if (P == 1) return final_image(mine, ctx);
    const int swapping = static_cast<int>(std::bit_floor(static_cast<unsigned>(P)));
    const int extra = P - swapping;
    const int v = ctx.position(comm.rank());
    auto rect_at = [&](int position) { return ctx.rects[static_cast<std::size_t>(ctx.order[static_cast<std::size_t>(position)])]; };

    // Fold: (2j, 2j+1) for j < extra; the survivors, in visibility order.
    std::vector<int> ranks;
    std::vector<Rect> rects;
    for (int j = 0; j < extra; ++j) {
      ranks.push_back(ctx.order[static_cast<std::size_t>(2 * j)]);
      rects.push_back(bounding(rect_at(2 * j), rect_at(2 * j + 1)));
    }
    for (int u = 2 * extra; u < P; ++u) {
      ranks.push_back(ctx.order[static_cast<std::size_t>(u)]);
      rects.push_back(rect_at(u));
    }
    std::vector<int> twos(static_cast<std::size_t>(std::countr_zero(static_cast<unsigned>(swapping))), 2);
    const comm::RadixSchedule schedule(swapping, twos);
    image::Image folded;  // the image after folding, where this rank received one
    if (v < 2 * extra) {
      if (v % 2 == 1) {  // folded into the rank in front of it: done after sending
        Outbox outbox(ctx, stats);
        outbox.send(mine, mine.rect(), ctx.order[static_cast<std::size_t>(v - 1)], comm::kFold);
        outbox.wait_all();
        // It may still be the display rank: it knows where the strips will end up.
        return gather_to_display(ctx, ranks, image::Image(), radix_layout(ctx, schedule, rects).rects, false, stats);
      }
      const Rect behind = rect_at(v + 1);
      if (!behind.empty()) {
        IncomingPiece in(ctx, behind);
        comm::Request r = in.receive(ctx.order[static_cast<std::size_t>(v + 1)], comm::kFold, ctx, stats);
        Piece back = wait_and_take(r, in, stats);
        if (!back.is_sparse) {
          folded = image::over(mine, back.dense, ctx.threads);
        } else {
          folded = image::Image(ctx.width, ctx.height, bounding(mine.rect(), behind));
          image::copy_into(folded, mine);
          accumulate_under(folded, back, ctx.threads);
        }
      }
    }
    const image::Image& current = folded.width() ? folded : mine;
    RadixState s = run_radix(ctx, ranks, schedule, current, rects, stats);
    return gather_to_display(ctx, ranks, s.image, s.rects, true, stats);
  }
};

}  // namespace

std::unique_ptr<Compositor> make_binary_swap() { return std::make_unique<BinarySwap>(); }

model::Estimate binary_swap_estimate(const CostQuery& q) {
  return model::Estimate::of(model::binary_swap(q.ranks, double(q.width) * q.height, q.options.machine));
}

}  // namespace scrim::composite
