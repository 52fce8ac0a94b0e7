// Radix-k (Peterka et al. 2009; dissertation sec. 2.7, eq. 4.7): the ranks, in visibility order,
// are a mixed-radix grid k₀ × k₁ × …; round j groups the ranks that differ in digit j, each
// member takes 1/kⱼ of the group's current strip and receives that piece from the other
// members, blending in order as pieces arrive. --radix 4,2 gives the factors (their product must
// be P); by default they are chosen as IceT chooses them (target k = 8). The display rank
// gathers the final strips. Ordered, any P, sparse.
#include "exchange.hpp"
#include "scrim/composite/compositor.hpp"

namespace scrim::composite {

namespace {

class RadixK final : public Compositor {
 public:
  std::string name() const override { return "radix-k"; }

  void validate(const Context& ctx) const override { schedule(ctx); }

  std::string parameters(const Context& ctx) const override {
    const comm::RadixSchedule s = schedule(ctx);  // rounds() refers into it: keep it alive
    std::string k;
    for (const comm::RadixRound& r : s.rounds()) {
      k += k.empty() ? "k=" : "x";
      k += std::to_string(r.k);
    }
    return k;
  }

  image::Image compose(const image::Image& mine, const Context& ctx, Stats& stats) override {
    if (ctx.size() == 1) return final_image(mine, ctx);
    std::vector<Rect> rects;
    for (int r : ctx.order) rects.push_back(ctx.rects[static_cast<std::size_t>(r)]);
    RadixState s = run_radix(ctx, ctx.order, schedule(ctx), mine, rects, stats);
    return gather_to_display(ctx, ctx.order, s.image, s.rects, true, stats);
  }

 private:
  static comm::RadixSchedule schedule(const Context& ctx) {
    const std::vector<int>& given = ctx.options.radix;
    if (ctx.size() == 1 && (given.empty() || given == std::vector<int>{1})) return comm::RadixSchedule(1, {});
    return comm::RadixSchedule(ctx.size(), given.empty() ? comm::default_radix_factors(ctx.size()) : given);
  }
};

}  // namespace

std::unique_ptr<Compositor> make_radix_k() { return std::make_unique<RadixK>(); }

model::Estimate radix_k_estimate(const CostQuery& q) {
  const std::vector<int> factors = q.options.radix.empty() ? comm::default_radix_factors(q.ranks) : q.options.radix;
  model::Estimate e = model::Estimate::of(model::radix_k(q.ranks, double(q.width) * q.height, factors, q.options.machine));
  e.radix = factors;
  e.parameters = "radix " + comm::RadixSchedule(q.ranks, factors).describe();
  return e;
}

}  // namespace scrim::composite
