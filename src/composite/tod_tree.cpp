// TOD-Tree (dissertation sec. 4.2.1, Algorithms 1–3) on host memory: the stages are
// tod_tree_driver.hpp's; this file is the backend that holds the pixels. Ordered, any P
// (extraneous ranks, a last locality that is not full, p < r), sparse: only pixels inside active
// rects travel, in the wire's encoding (wire.hpp). Blending runs on OpenMP threads with the
// vectorised kernels of image/blend.cpp.
//
// Between ranks of one node, stage 1 moves no pixels: prepare() puts this rank's image in its
// segment of a node window (comm/node_window.hpp) — where a renderer could draw it — and a
// piece's message is then empty, telling its owner to blend it where it lies. The owner says
// when it is done (kWindowReleased), and compose() returns only when every reader has, so the
// next frame may overwrite the segment. float32 uncompressed only, and under a sparse encoding
// a slice of the renderer's runs still travels where copying its share costs less than blending
// everything in place (runs_beat_in_place); f16 and compressed pieces travel, as between nodes.
#include <omp.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>

#include "blend_sweep.hpp"
#include "exchange.hpp"
#include "wire.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/simulation.hpp"
#include "scrim/base/timer.hpp"
#include "scrim/comm/node_window.hpp"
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
    int from = -1;
    bool in_place = false;  // read in the sender's window segment: released once blended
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

  // `window`: the node window every rank of the job has this frame, or none; `windowed`: this
  // rank's image, where prepare() put it in its segment.
  HostBackend(const Context& ctx, Stats& stats, const comm::NodeWindow* window, const Image* windowed)
      : ctx_(ctx),
        stats_(stats),
        opaque_(ctx.background.a == 1.0f && !ctx.options.keep_alpha),
        window_(window),
        windowed_(windowed),
        pieces_(ctx, stats) {}

  Image buffer(const Rect& rect) const { return Image(ctx_.width, ctx_.height, rect, Image::Uninitialised{}); }

  Incoming receive(const Rect& rect, int from, int tag) {
    Incoming in;
    if (rect.empty()) return in;
    in.in = IncomingPiece(ctx_, rect);
    in.request = in.in.receive(from, tag, ctx_, stats_);
    in.from = from;
    return in;
  }
  void arrive(Incoming& in) {
    int64_t words = 0;
    in.request.wait(&words);
    take(in, words);
  }
  bool ready(Incoming& in) {
    // The simulation blends piece by piece, as it charges them (a test there costs simulated time).
    if (sim::timing_only()) return in.request.done();
    int64_t words = 0;
    if (!in.request.test(&words)) return false;
    take(in, words);
    return true;
  }
  void send(const Image& image, const Rect& piece, int to, int tag) {
    if (&image != windowed_ || !window_->of(to) || runs_beat_in_place(ctx_, image, piece)) {
      pieces_.send(image, piece, to, tag);
      return;
    }
    // In place: an empty message says "read it in my segment"; the reader's release comes back.
    if (piece.empty()) return;
    told_.push_back(comm::Request::send(*ctx_.comm, std::span<const float>(), to, tag));
    releases_.push_back(comm::Request::receive(*ctx_.comm, std::span<float>(), to, comm::kWindowReleased));
    ++stats_.messages_sent;
  }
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
      if (step.in) {
        if (step.in->in_place)
          released_.push_back(comm::Request::send(*ctx_.comm, std::span<const float>(), step.in->from, comm::kWindowReleased));
        step.in->piece = Piece();
      }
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
    comm::wait_all(told_);
    comm::wait_all(released_);
    comm::wait_all(releases_);  // no one reads this rank's segment any more
  }

 private:
  // An arrived message: a piece, or (empty, from a rank with a segment) the sender's pixels in place.
  void take(Incoming& in, int64_t words) {
    if (words != 0 || in.in.rect().empty() || !window_ || !window_->of(in.from)) {
      in.in.arrived(words);
      in.piece = in.in.take(stats_);
      return;
    }
    window_->sync();  // the sender's stores, before reading them
    const Rect& piece = in.in.rect();
    const Rect& whole = ctx_.rects[static_cast<std::size_t>(in.from)];  // the segment holds it, rows packed
    SCRIM_CHECK(piece.x0 == whole.x0 && piece.x1 == whole.x1 && piece.y0 >= whole.y0 && piece.y1 <= whole.y1);
    float* at = const_cast<float*>(window_->of(in.from)) + 4 * int64_t{piece.y0 - whole.y0} * whole.width();
    in.piece.dense = Image(ctx_.width, ctx_.height, piece,
                           AlignedBuffer<float>::borrowed(at, static_cast<std::size_t>(4 * piece.area())));
    in.in_place = true;
    stats_.bytes_read_in_place += 16 * piece.area();
  }


  template <typename F>
  void timed(F blend) {
    Stopwatch clock;
    blend();
    stats_.blend_seconds += clock.seconds();
  }

  const Context& ctx_;
  Stats& stats_;
  const bool opaque_;
  const comm::NodeWindow* window_;
  const Image* windowed_;
  Outbox pieces_;  // stages 1 and 2: pieces in the wire encoding
  std::vector<comm::Request> finals_out_;  // stage 3: finished regions
  std::vector<comm::Request> told_;      // empty messages: read it in place
  std::vector<comm::Request> released_;  // to the ranks read in place: done
  std::vector<comm::Request> releases_;  // from the ranks told: done
};

class TodTree final : public Compositor {
 public:
  std::string name() const override { return "tod-tree"; }
  void validate(const Context& ctx) const override { tod_tree_parameters(ctx, tod_in_place_group(ctx)); }
  std::string parameters(const Context& ctx) const override {
    return describe_tod_tree_parameters(ctx, tod_in_place_group(ctx));
  }

  void prepare(const Image& mine, const Context& ctx) override {
    // Whole regions (--tod-dense, for measuring what sparsity saves), as the original sends them:
    // the image is widened to the full screen first.
    if (ctx.options.tod.whole_regions && ctx.size() > 1) widened_ = mine.expanded();
    // Into this rank's segment of the node window, once compose() has made one (the first frame
    // goes through MPI): not collective, as prepare() is not.
    windowed_ = nullptr;
    if (!tod_tree_uses_node_window(ctx) || !window_ || window_->bytes() != window_bytes(ctx) || !window_->shared()) return;
    if (mine.rect() != ctx.rects[static_cast<std::size_t>(ctx.rank())]) return;
    copy_floats(mine.floats().first(static_cast<std::size_t>(4 * mine.pixel_count())), window_->mine(), ctx.threads);
    window_->sync();
    windowed_ = &mine;
  }

  Image compose(const Image& mine, const Context& ctx, Stats& stats) override {
    if (ctx.size() == 1) return final_image(mine, ctx);
    const bool whole = ctx.options.tod.whole_regions;
    const TodTreePlan plan = make_tod_tree_plan(ctx, whole, tod_in_place_group(ctx));
    // The segment holds the image prepare() was given, for this call only.
    const Image* windowed = windowed_ == &mine ? windowed_ : nullptr;
    windowed_ = nullptr;
    if (tod_tree_uses_node_window(ctx) && (!window_ || window_->bytes() != window_bytes(ctx))) {
      TraceScope making(stats.trace, "node window: made");
      window_.reset();  // collective, as compose() is: every rank has the same options and screen
      window_ = std::make_unique<comm::NodeWindow>(*ctx.comm, window_bytes(ctx));
      if (!window_->failure().empty() && ctx.rank() == ctx.display_rank)
        std::fprintf(stderr, "scrim: warning: TOD-Tree's node window: %s; its pieces go through MPI (--tod-no-window says so)\n",
                     window_->failure().c_str());
    }
    HostBackend backend(ctx, stats, tod_tree_uses_node_window(ctx) ? window_.get() : nullptr, windowed);
    return TodTreeFrame<HostBackend>(backend, whole ? widened_ : mine, plan, ctx, stats).compose();
  }

 private:
  // A segment holds the whole screen, so that any rect fits.
  static std::size_t window_bytes(const Context& ctx) {
    return sizeof(float) * 4 * static_cast<std::size_t>(ctx.width) * static_cast<std::size_t>(ctx.height);
  }
  static void copy_floats(std::span<const float> from, float* to, int threads) {
    const int64_t n = static_cast<int64_t>(from.size()), chunk = 1 << 16;
    const int t = threads > 0 ? threads : omp_get_max_threads();
#pragma omp parallel for num_threads(t) schedule(static) if (n > 4 * chunk)
    for (int64_t i = 0; i < n; i += chunk) std::memcpy(to + i, from.data() + i, sizeof(float) * static_cast<std::size_t>(std::min(chunk, n - i)));
  }

  Image widened_;
  std::unique_ptr<comm::NodeWindow> window_;
  const Image* windowed_ = nullptr;  // the image prepare() put in this rank's segment
};

}  // namespace

std::unique_ptr<Compositor> make_tod_tree() { return std::make_unique<TodTree>(); }

}  // namespace scrim::composite
