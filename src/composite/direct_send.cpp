// Parallel direct send (dissertation sec. 2.7; Hsu 1993, Neumann 1994): the image is cut into P
// horizontal strips, rank at visibility position v owns strip v and receives it from every rank
// whose active rect touches it, blending the pieces in visibility order as they arrive; the
// display rank then gathers the strips. One round of the radix-k driver with k = P.
// Ordered, any P, sparse (empty pieces are never sent).
#include "exchange.hpp"
#include "scrim/composite/compositor.hpp"

namespace scrim::composite {

namespace {

class DirectSend final : public Compositor {
 public:
  std::string name() const override { return "direct-send"; }

  image::Image compose(const image::Image& mine, const Context& ctx, Stats& stats) override {
    if (ctx.size() == 1) return final_image(mine, ctx);
    std::vector<Rect> rects;
    for (int r : ctx.order) rects.push_back(ctx.rects[static_cast<std::size_t>(r)]);
    comm::RadixSchedule schedule(ctx.size(), {ctx.size()});
    RadixState s = run_radix(ctx, ctx.order, schedule, mine, rects, stats);
    return gather_to_display(ctx, ctx.order, s.image, s.rects, true, stats);
  }
};

}  // namespace

std::unique_ptr<Compositor> make_direct_send() { return std::make_unique<DirectSend>(); }

model::Estimate direct_send_estimate(const CostQuery& q) {
  return model::Estimate::of(model::direct_send(q.ranks, double(q.width) * q.height, q.options.machine));
}

}  // namespace scrim::composite
