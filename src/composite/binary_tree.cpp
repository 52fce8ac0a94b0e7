// Binary tree (dissertation sec. 2.7): in ⌈log₂ P⌉ rounds, the rank at visibility position v with
// v mod 2^(i+1) = 0 receives the image of position v + 2^i, which lies just behind everything it
// holds, and blends it behind; position 0 ends with the whole image and hands it to the display
// rank. Whole images travel (their active rects), so late rounds move more data: the baseline
// for tree-shaped reduction. Ordered, any P, sparse.
#include "exchange.hpp"
#include "wire.hpp"
#include "scrim/base/fault.hpp"
#include "scrim/composite/compositor.hpp"
#include "scrim/base/timer.hpp"
#include "scrim/image/blend.hpp"

namespace scrim::composite {

namespace {

class BinaryTree final : public Compositor {
 public:
  std::string name() const override { return "binary-tree"; }

  image::Image compose(const image::Image& mine, const Context& ctx, Stats& stats) override {
    const comm::Communicator& comm = *ctx.comm;
    const int P = ctx.size();
    if (P == 1) return final_image(mine, ctx);
    const int v = ctx.position(comm.rank());
    // The rect of the image that position u holds after merging positions [u, u + span).
    auto held_rect = [&](int u, int span) {
      Rect r;
      for (int w = u; w < std::min(P, u + span); ++w) r = bounding(r, ctx.rects[static_cast<std::size_t>(ctx.order[static_cast<std::size_t>(w)])]);
      return r;
    };
    // What this rank holds: its own image, or what it merged. With a sparse encoding the own
    // image starts as runs (where the rule picks sparse) and two sparse images merge
    // sparse-over-sparse, as IceT does, so that a sparse result is forwarded without re-encoding.
    Piece merged;
    bool own = true;
    if (std::optional<image::SparseImage> runs = encode_runs(mine, ctx.options.wire, stats)) {
      merged.sparse = std::move(*runs);
      merged.is_sparse = true;
      own = false;
    }
    for (int step = 1, round = 1; step < P; step *= 2, ++round) {
      fault_point_round(round, comm.rank());
      const int tag = comm::kRound + step;
      if (v % (2 * step) == step) {  // hand everything to the partner in front, then stop
        Outbox outbox(ctx, stats);
        const int to = ctx.order[static_cast<std::size_t>(v - step)];
        if (own)
          outbox.send(mine, mine.rect(), to, tag);
        else if (merged.is_sparse)
          outbox.send(merged.sparse, to, tag);
        else
          outbox.send(merged.dense, merged.dense.rect(), to, tag);
        outbox.wait_all();
        merged = Piece();
        own = false;
        break;
      }
      if (v % (2 * step) == 0 && v + step < P) {
        const Rect behind = held_rect(v + step, step);
        if (behind.empty()) continue;
        IncomingPiece in(ctx, behind);
        comm::Request r = in.receive(ctx.order[static_cast<std::size_t>(v + step)], tag, ctx, stats);
        Piece back = wait_and_take(r, in, stats);
        Stopwatch clock;
        if (!own && merged.is_sparse && back.is_sparse) {
          merged.sparse = image::over(merged.sparse, back.sparse);
        } else {
          const image::Image front = own ? image::Image() : merged.take_dense();
          merged.dense = image::over(own ? mine : front, back.take_dense(), ctx.threads);
          merged.sparse = image::SparseImage();
          merged.is_sparse = false;
        }
        own = false;
        stats.blend_seconds += clock.seconds();
      }
    }
    const image::Image held = own ? image::Image() : merged.take_dense();
    // Position 0 holds the whole image; the display rank gets it.
    std::vector<int> ranks = {ctx.order[0]};
    std::vector<Rect> rects = {held_rect(0, P)};
    return gather_to_display(ctx, ranks, own ? mine : held, rects, v == 0, stats);
  }
};

}  // namespace

std::unique_ptr<Compositor> make_binary_tree() { return std::make_unique<BinaryTree>(); }

}  // namespace scrim::composite
