// TOD-Tree (dissertation sec. 4.2.1, Algorithms 1–3) on host memory: the stages are
// tod_tree_driver.hpp's; this file is the backend that holds the pixels. Ordered, any P
// (extraneous ranks, a last locality that is not full, p < r), sparse: only pixels inside active
// rects travel, in the wire's encoding (wire.hpp). Blending runs on OpenMP threads with the
// vectorised kernels of image/blend.cpp.
#include <optional>

#include "blend_sweep.hpp"
#include "exchange.hpp"
#include "wire.hpp"
#include "scrim/base/simulation.hpp"
#include "scrim/base/timer.hpp"
#include "scrim/composite/compositor.hpp"
#include "scrim/composite/tod_tree_driver.hpp"
#include "scrim/composite/tod_tree_plan.hpp"
#include "scrim/image/blend.hpp"

namespace scrim::composite {

namespace {

using image::Image;

class HostBackend {
 public:
  using Buffer = Image;
  // A piece on its way in, and once arrived, decoded (dense or runs).
  struct Incoming {
    IncomingPiece in;
    comm::Request request;
    Piece piece;
  };
  // A region's final pixels on its last holder: RGB over an opaque background, else the RGBA
  // blend buffer itself; or, under a sparse encoding, the buffer's runs before the background,
  // which the display blends (final_runs).
  struct Final {
    int region;
    AlignedBuffer<float> rgb;
    Image rgba;
    std::optional<OutgoingPiece> runs;
    std::span<const float> data() const {
      if (runs) return runs->words();
      return rgba.rect().empty() ? std::span<const float>(rgb.span()) : rgba.floats();
    }
  };

  HostBackend(const Context& ctx, Stats& stats)
      : ctx_(ctx), stats_(stats), opaque_(ctx.background.a == 1.0f && !ctx.options.keep_alpha), pieces_(ctx, stats) {}

  Image buffer(const Rect& rect) const { return Image(ctx_.width, ctx_.height, rect, Image::Uninitialised{}); }

  Incoming receive(const Rect& rect, int from, int tag) {
    Incoming in;
    if (rect.empty()) return in;
    in.in = IncomingPiece(ctx_, rect);
    in.request = in.in.receive(from, tag, ctx_, stats_);
    return in;
  }
  void arrive(Incoming& in) { in.piece = wait_and_take(in.request, in.in, stats_); }
  bool ready(Incoming& in) {
    // The simulation blends piece by piece, as it charges them (a test there costs simulated time).
    if (sim::timing_only()) return in.request.done();
    int64_t words = 0;
    if (!in.request.test(&words)) return false;
    in.in.arrived(words);
    in.piece = in.in.take(stats_);
    return true;
  }
  void send(const Image& image, const Rect& piece, int to, int tag) { pieces_.send(image, piece, to, tag); }
  void flush() {}

  // In one sweep over the buffer (blend_sweep.hpp); the arrived pieces go once blended.
  void blend(Image& acc, std::span<const TodTreeStep<Image, Incoming>> steps) {
    using Op = TodTreeStep<Image, Incoming>::Op;
    std::vector<Layer> layers;
    for (const auto& step : steps) {
      const Layer::Op op = step.op == Op::start ? Layer::Op::start : step.op == Op::behind ? Layer::Op::behind : Layer::Op::in_front;
      layers.push_back(step.in ? Layer::of(step.in->piece, op) : Layer::of(*step.image, step.rect, op));
    }
    timed([&] { blend_sweep(acc, layers, ctx_.threads); });
    for (const auto& step : steps)
      if (step.in) step.in->piece = Piece();
  }

  Final finish(Image& acc, int region, bool may_send_runs) {
    Stopwatch clock;
    Final out{region, {}, {}, {}};
    if (may_send_runs) {  // runs before the background, where they pay (final_runs; its encoding is counted there)
      const double encoding_before = stats_.encode_seconds;
      std::optional<OutgoingPiece> runs = final_runs(acc, acc.rect(), opaque_ ? 3 : 4, ctx_, stats_);
      stats_.blend_seconds -= stats_.encode_seconds - encoding_before;
      if (runs) {
        out.runs = std::move(*runs);
        out.rgba = std::move(acc);  // what the runs were cut from
        stats_.blend_seconds += clock.seconds();
        return out;
      }
    }
    if (!opaque_) {  // RGBA travels: the blend buffer itself, over the background in place
      blend_background(acc, ctx_, stats_);
      out.rgba = std::move(acc);
      return out;
    }
    const int64_t n = acc.rect().area();
    out.rgb = AlignedBuffer<float>(static_cast<std::size_t>(3 * n), AlignedBuffer<float>::Pixels{});
    if (n > 0) image::strip_alpha(acc.floats().data(), out.rgb.data(), n, ctx_.background, ctx_.threads);
    stats_.blend_seconds += clock.seconds();
    return out;
  }

  void send_final(const Final& f, int to) {
    const std::span<const float> data = f.data();
    if (data.empty()) return;
    finals_out_.push_back(comm::Request::send(*ctx_.comm, data, to, comm::kGather));
    stats_.bytes_sent += static_cast<int64_t>(data.size_bytes());
    // What it would have taken as finished pixels (runs save the difference).
    const int channels = opaque_ ? 3 : 4;
    stats_.dense_bytes_sent += f.runs ? int64_t{4} * channels * f.rgba.rect().area() : static_cast<int64_t>(data.size_bytes());
    ++stats_.messages_sent;
  }
  void place(const std::vector<Final>& finals, TodTreeGather& gather) {
    for (const Final& f : finals) gather.place(f.region, f.data().data());
  }
  void wait_for_sends() {
    comm::wait_all(finals_out_);
    pieces_.wait_all();  // then the stage-1 buffers go
  }

 private:
  template <typename F>
  void timed(F blend) {
    Stopwatch clock;
    blend();
    stats_.blend_seconds += clock.seconds();
  }

  const Context& ctx_;
  Stats& stats_;
  const bool opaque_;
  Outbox pieces_;  // stages 1 and 2: pieces in the wire encoding
  std::vector<comm::Request> finals_out_;  // stage 3: finished regions
};

class TodTree final : public Compositor {
 public:
  std::string name() const override { return "tod-tree"; }
  void validate(const Context& ctx) const override { tod_tree_parameters(ctx); }
  std::string parameters(const Context& ctx) const override { return describe_tod_tree_parameters(ctx); }

  void prepare(const Image& mine, const Context& ctx) override {
    // Whole regions (--tod-dense, for measuring what sparsity saves), as the original sends them:
    // the image is widened to the full screen first.
    if (ctx.options.tod.whole_regions && ctx.size() > 1) widened_ = mine.expanded();
  }

  Image compose(const Image& mine, const Context& ctx, Stats& stats) override {
    if (ctx.size() == 1) return final_image(mine, ctx);
    const bool whole = ctx.options.tod.whole_regions;
    const TodTreePlan plan = make_tod_tree_plan(ctx, whole);
    HostBackend backend(ctx, stats);
    return TodTreeFrame<HostBackend>(backend, whole ? widened_ : mine, plan, ctx, stats).compose();
  }

 private:
  Image widened_;
};

}  // namespace

std::unique_ptr<Compositor> make_tod_tree() { return std::make_unique<TodTree>(); }

}  // namespace scrim::composite
