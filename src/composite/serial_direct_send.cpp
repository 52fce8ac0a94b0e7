// Serial direct send (dissertation sec. 2.7): every rank sends its partial image — only the
// pixels of its active rect — to the display rank, which blends them in visibility order as
// they arrive. Ordered, any P, sparse. The display rank does all the blending: the baseline.
#include "exchange.hpp"
#include "scrim/base/fault.hpp"
#include "scrim/composite/compositor.hpp"

namespace scrim::composite {

namespace {

class SerialDirectSend final : public Compositor {
 public:
  std::string name() const override { return "serial-direct-send"; }

  image::Image compose(const image::Image& mine, const Context& ctx, Stats& stats) override {
    const comm::Communicator& comm = *ctx.comm;
    if (ctx.size() == 1) return final_image(mine, ctx);
    fault_point_round(1, comm.rank());
    if (comm.rank() != ctx.display_rank) {
      Outbox outbox(ctx, stats);
      outbox.send(mine, mine.rect(), ctx.display_rank, comm::kSerial);
      outbox.wait_all();
      return image::Image();
    }
    // The receives first, and MPI let run between bands of the accumulator's start (a whole
    // screen zeroed): without a progress thread, a large message over TCP flows only once its
    // receive is posted and only while MPI runs, so a start that ran first and alone would hold
    // the network still (BENCHMARKS, "over the emulated network").
    const int P = ctx.size();
    std::vector<comm::Request> receives;
    std::vector<IncomingPiece> buffers;
    std::vector<int> positions, empty;
    for (int v = 0; v < P; ++v) {
      const int r = ctx.order[static_cast<std::size_t>(v)];
      if (r == comm.rank()) continue;
      const Rect& rect = ctx.rects[static_cast<std::size_t>(r)];
      if (rect.empty()) {
        empty.push_back(v);
        continue;
      }
      buffers.emplace_back(ctx, rect);
      positions.push_back(v);
    }
    for (std::size_t i = 0; i < buffers.size(); ++i) {
      const int r = ctx.order[static_cast<std::size_t>(positions[i])];
      receives.push_back(buffers[i].receive(r, comm::kSerial, ctx, stats));
    }
    comm::progress(comm);
    OrderedAccumulator acc(mine, mine.rect(), Rect{0, 0, ctx.width, ctx.height}, ctx.position(comm.rank()), P,
                           ctx.threads, [&] { comm::progress(comm); });
    for (int v : empty) acc.arrive(v, Piece(), stats);
    accumulate_arrivals(receives, buffers, positions, acc, stats);
    return final_image(acc.take(), ctx);
  }
};

}  // namespace

std::unique_ptr<Compositor> make_serial_direct_send() { return std::make_unique<SerialDirectSend>(); }

}  // namespace scrim::composite
