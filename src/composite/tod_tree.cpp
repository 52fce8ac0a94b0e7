// TOD-Tree: Task-Overlapped Direct send Tree (Grosset et al. 2015; dissertation sec. 4.2.1,
// Algorithms 1–3). Ordered, any P (extraneous ranks, a last locality that is not full, p < r),
// sparse: only pixels inside active rects travel.
//
//   Stage 1 (Alg. 1), grouped direct send: the ranks, in visibility order, form localities of r
//     consecutive ranks (comm/tod_tree_layout.hpp); within a locality every member owns 1/r of
//     the image and receives that region from the others. Regions are horizontal strips of
//     rows, as in the original, so every piece is a run of whole rows of its image, sent and
//     received in place. Receives are advertised first; members in the first half of the
//     locality send front to back, the others back to front, so that not everyone sends to the
//     same member first; the first half blends front to back (each piece behind what it has),
//     the second half back to front, into one blend buffer. The original zeroes that buffer
//     while the messages fly; here it starts as a copy of the first piece in blending order
//     (zeroed only where that piece does not reach) — the same image with one pass less, which
//     is less memory traffic even where the zeroing would overlap the wait.
//   Stage 2 (Alg. 2), k-ary tree per region over the owners of that region, one per locality: in
//     each round the first of every k receives the others' images, which lie behind it. The
//     dissertation blends the background in the last round "while waiting" and keeps colour and
//     alpha apart; blending the background before the images behind it had arrived would put it
//     in front of them, so here the last round's receiver blends the received images behind its
//     own first and then the background behind everything, in the same pass that drops alpha —
//     which is exact. Over an opaque background the result is opaque, so only its colour (3
//     floats a pixel) is kept: the gather sends a quarter less. With --keep-alpha, or a
//     background that is not opaque, RGBA travels.
//   Stage 3 (Alg. 3), gather: the display rank's final image is the receive buffer; each region's
//     colour lands in place through a strided MPI datatype. The display posts these receives
//     before stage 1, so that regions finished early land while it composites its own.
//
// Blending runs on OpenMP threads with vectorised kernels (image/blend.cpp). Sends are
// asynchronous throughout (stage 2's are blocking in the original; a rank that owns several
// regions takes part in several trees, where blocking sends could deadlock) and are completed
// at the end, when the stage-1 buffers are freed.
#include <omp.h>

#include <algorithm>
#include <optional>

#include "exchange.hpp"
#include "wire.hpp"
#include "scrim/base/fault.hpp"
#include "scrim/base/simulation.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/timer.hpp"
#include "scrim/comm/tod_tree_layout.hpp"
#include "scrim/composite/compositor.hpp"
#include "scrim/composite/tod_tree_plan.hpp"
#include "scrim/image/blend.hpp"

namespace scrim::composite {

namespace {

using image::Image;

// A region's final pixels on its last holder: RGB packed from the blend buffer over an opaque
// background, else the RGBA blend buffer itself.
// With a sparse encoding, a region that is mostly transparent travels instead as its blend
// buffer's runs, before the background, which the display blends (`wire`).
struct FinalRegion {
  int region;
  Rect rect;
  AlignedBuffer<float> rgb;
  Image rgba;
  std::optional<OutgoingPiece> wire;
  std::span<const float> data() const {
    if (wire) return wire->words();
    return rgba.rect().empty() ? std::span<const float>(rgb.span()) : rgba.floats();
  }
};

// acc = acc over (piece of `image` inside `rect`), or (piece) over acc: straight from the
// image's rows, without copying the piece out first.
void blend_piece(Image& acc, const Image& image, const Rect& rect, bool behind, int threads) {
  for (int y = rect.y0; y < rect.y1; ++y) {
    float* a = acc.row(y) + 4 * (rect.x0 - acc.rect().x0);
    const float* p = image.row(y) + 4 * (rect.x0 - image.rect().x0);
    if (behind)
      image::blend_under(a, p, rect.width(), threads);
    else
      image::blend_in_front(a, p, rect.width(), threads);
  }
}

int stage1_tag(int region) { return tod_stage1_tag(region); }
int stage2_tag(int region, int round) { return tod_stage2_tag(region, round); }

class TodTree final : public Compositor {
 public:
  std::string name() const override { return "tod-tree"; }

  void validate(const Context& ctx) const override { tod_tree_parameters(ctx); }

  std::string parameters(const Context& ctx) const override { return describe_tod_tree_parameters(ctx); }

  void prepare(const Image& mine, const Context& ctx) override {
    // Without sparsity (--tod-dense, for measuring what it saves) every rank sends its whole
    // regions, as the original does: its image is widened to the full screen first.
    if (!ctx.options.tod_sparse && ctx.size() > 1) dense_ = mine.expanded();
  }

  Image compose(const Image& input, const Context& ctx, Stats& stats) override {
    const comm::Communicator& comm = *ctx.comm;
    const int P = ctx.size();
    if (P == 1) return finish_alone(input, ctx);
    const bool dense = !ctx.options.tod_sparse;
    const Image& mine = dense ? dense_ : input;
    const TodTreePlan plan = make_tod_tree_plan(ctx, dense);
    const auto& localities = plan.layout.localities();
    const int k = plan.layout.k();
    const int v = ctx.position(comm.rank());
    const int l = plan.layout.locality_of(v);
    const comm::Locality& L = localities[static_cast<std::size_t>(l)];
    const std::vector<int> my_regions = plan.layout.regions_of(v);
    const bool opaque = ctx.background.a == 1.0f && !ctx.options.keep_alpha;
    Outbox pieces(ctx, stats);  // stage 1 and 2: pieces in the wire encoding
    auto send_piece = [&](const Image& image, const Rect& piece, int to_position, int tag) {
      pieces.send(image, piece, ctx.order[static_cast<std::size_t>(to_position)], tag);
    };
    std::vector<comm::Request> sends;  // stage 3: finished regions, dense
    auto send = [&](std::span<const float> data, int to_position, int tag) {
      if (data.empty()) return;
      sends.push_back(comm::Request::send(comm, data, ctx.order[static_cast<std::size_t>(to_position)], tag));
      stats.bytes_sent += static_cast<int64_t>(data.size_bytes());
      stats.dense_bytes_sent += static_cast<int64_t>(data.size_bytes());  // final regions travel as they are
      ++stats.messages_sent;
    };

    // The display posts the gather's receives first, into its final image, so that a region
    // finished early flows in while the display still composites its own: posted at the end of
    // its stage 2, a rank in a tree waited there for its slowest partner before any other region
    // could land (131 simulated ranks, 2048², r = 87: the display began the gather at 10.3 ms of
    // 18.0, and its 7.7 ms of receiving the image followed).
    const int channels = opaque ? 3 : 4;
    Image out;
    FinalReceives gathering;
    if (comm.rank() == ctx.display_rank) {
      TraceScope posting(stats.trace, "stage 3: post the gather");
      out = final_image(plan, opaque, ctx);
      gathering = post_final_receives(out, plan, channels, ctx, stats);
    }

    // ---- Stage 1: grouped direct send (Algorithm 1) -------------------------------------
    fault_point_round(1, comm.rank());
    // Advertise the receive buffers: one piece of each region this rank owns from every other
    // member of the locality.
    std::optional<TraceScope> phase(std::in_place, stats.trace, "stage 1: buffer setup");
    struct Incoming {
      IncomingPiece in;
      comm::Request request;
      Piece take(Stats& st) { return wait_and_take(request, in, st); }
    };
    std::vector<std::vector<Incoming>> incoming(my_regions.size());  // [my region][member]
    for (std::size_t m = 0; m < my_regions.size(); ++m) {
      const int region = my_regions[m];
      incoming[m].resize(static_cast<std::size_t>(L.size));
      for (int u = L.first; u < L.first + L.size; ++u) {
        if (u == v) continue;
        Rect piece = intersect(plan.rects[static_cast<std::size_t>(u)], plan.strips[static_cast<std::size_t>(region)]);
        if (piece.empty()) continue;
        Incoming& in = incoming[m][static_cast<std::size_t>(u - L.first)];
        in.in = IncomingPiece(ctx, piece);
        in.request = in.in.receive(ctx.order[static_cast<std::size_t>(u)], stage1_tag(region), ctx, stats);
      }
    }
    // Send: the first half of the locality front to back, the second half back to front.
    phase.emplace(stats.trace, "stage 1: send");
    const int member = v - L.first;
    const bool first_half = 2 * member < L.size;
    for (int step = 0; step < L.size; ++step) {
      const int u = first_half ? L.first + step : L.first + L.size - 1 - step;
      if (u == v) continue;
      for (int region : plan.layout.regions_of(u))
        send_piece(mine, piece_rect(mine, plan.strips[static_cast<std::size_t>(region)]), u, stage1_tag(region));
    }
    // One blend buffer per owned region, covering everything the tree will merge into it.
    phase.emplace(stats.trace, "stage 1: blend buffer");
    const int rounds = plan.layout.tree_rounds();
    std::vector<Image> acc;
    for (std::size_t m = 0; m < my_regions.size(); ++m) {
      long long reach = 1;
      for (int j = 0; j < rounds && l % (reach * k) == 0; ++j) reach *= k;
      acc.emplace_back(ctx.width, ctx.height, plan.merged(my_regions[m], l, reach), Image::Uninitialised{});
    }
    // Blend in the order the algorithm gives.
    phase.reset();
    {
      Stopwatch clock;
      for (std::size_t m = 0; m < my_regions.size(); ++m) {
        const Rect& strip = plan.strips[static_cast<std::size_t>(my_regions[m])];
        bool started = false;
        for (int step = 0; step < L.size; ++step) {
          const int u = first_half ? L.first + step : L.first + L.size - 1 - step;
          Incoming& in = incoming[m][static_cast<std::size_t>(u - L.first)];
          if (u == v) {
            const Rect piece = piece_rect(mine, strip);
            TraceScope blending(stats.trace, "stage 1: blend");
            if (!started)
              start_from(acc[m], mine, piece);
            else  // front to back (first half): the piece lies behind what is blended; back to front: in front
              blend_piece(acc[m], mine, piece, first_half, ctx.threads);
            started = true;
            continue;
          }
          Piece piece;
          {
            TraceScope waiting(stats.trace, "stage 1: receive / wait");
            piece = in.take(stats);
          }
          TraceScope blending(stats.trace, "stage 1: blend");
          if (!started)
            start_from(acc[m], piece);
          else if (first_half)
            accumulate_under(acc[m], piece, ctx.threads);
          else
            accumulate_in_front(acc[m], piece, ctx.threads);
          started = true;
        }
        if (!started) zero_outside(acc[m], Rect{});
        incoming[m].clear();  // deallocate the receive buffers
      }
      stats.blend_seconds += clock.seconds();
    }

    // ---- Stage 2: k-ary tree per region (Algorithm 2) -----------------------------------
    const int localities_count = static_cast<int>(localities.size());
    std::vector<FinalRegion> finals;
    const bool displays = comm.rank() == ctx.display_rank;  // its own regions need not travel
    for (std::size_t m = 0; m < my_regions.size(); ++m) {
      const int region = my_regions[m];
      bool sent = false;
      long long step = 1;
      for (int j = 0; j < rounds && !sent; ++j, step *= k) {
        fault_point_round(2 + j, comm.rank());
        if (l % (step * k) != 0) {  // a sender this round: hand everything to the receiver in front
          TraceScope sending(stats.trace, "stage 2: send");
          send_piece(acc[m], acc[m].rect(), plan.layout.owner(static_cast<int>(l - l % (step * k)), region), stage2_tag(region, j));
          sent = true;
          break;
        }
        std::vector<Incoming> from;
        for (int c = 1; c < k && l + c * step < localities_count; ++c) {
          const int t = static_cast<int>(l + c * step);
          Incoming in;
          in.in = IncomingPiece(ctx, plan.merged(region, t, step));
          in.request = in.in.receive(ctx.order[static_cast<std::size_t>(plan.layout.owner(t, region))], stage2_tag(region, j), ctx, stats);
          from.push_back(std::move(in));
        }
        const bool last = j == rounds - 1;
        if (last) {
          finals.push_back(finish_region(acc[m], from, region, ctx, opaque, !displays, stats));
        } else {
          for (Incoming& in : from) {
            Piece piece;
            {
              TraceScope waiting(stats.trace, "stage 2: receive / wait");
              piece = in.take(stats);
            }
            TraceScope blending(stats.trace, "stage 2: blend");
            Stopwatch clock;
            accumulate_under(acc[m], piece, ctx.threads);
            stats.blend_seconds += clock.seconds();
          }
        }
      }
      if (rounds == 0) {  // one locality: its owners are the final holders
        std::vector<Incoming> none;
        finals.push_back(finish_region(acc[m], none, region, ctx, opaque, !displays, stats));
      }
    }

    // ---- Stage 3: gather (Algorithm 3) ---------------------------------------------------
    std::optional<TraceScope> gather(std::in_place, stats.trace, "stage 3: final gather");
    fault_point("gather", comm.rank());
    for (const FinalRegion& f : finals)
      if (comm.rank() != ctx.display_rank) {
        send(f.data(), ctx.position(ctx.display_rank), comm::kGather);
        if (f.wire) stats.dense_bytes_sent += int64_t{4} * channels * f.rect.area() - static_cast<int64_t>(f.data().size_bytes());
      }
    if (comm.rank() == ctx.display_rank) receive_finals(out, plan, finals, gathering, channels, ctx, stats);
    gather.reset();
    {
      TraceScope waiting(stats.trace, "send completion");
      comm::wait_all(sends);
      pieces.wait_all();  // then the stage-1 buffers go
    }
    return out;
  }

 private:
  // r and k for this frame: given, from the Edison table, or minimising the cost model.
  // The last round's receiver (or the lone owner, without a tree): the received images behind
  // its own, in order, as they come; then, in one pass, the background behind everything and
  // alpha dropped (over an opaque background) — the region's final pixels.
  template <typename Incomings>
  static FinalRegion finish_region(Image& acc, Incomings& from, int region, const Context& ctx, bool opaque,
                                   bool send_runs, Stats& stats) {
    for (auto& in : from) {
      Piece piece;
      {
        TraceScope waiting(stats.trace, "stage 2: receive / wait");
        piece = in.take(stats);
      }
      if (piece.empty()) continue;
      TraceScope blending(stats.trace, "stage 2: blend");
      Stopwatch clock;
      accumulate_under(acc, piece, ctx.threads);
      stats.blend_seconds += clock.seconds();
    }
    TraceScope background(stats.trace, "stage 2: background, strip alpha");
    Stopwatch clock;
    const image::Rgba bg = ctx.background;
    FinalRegion out{region, acc.rect(), {}, {}, {}};
    const int channels = opaque ? 3 : 4;
    if (send_runs) {  // runs before the background, where they pay (final_runs)
      if (std::optional<OutgoingPiece> runs = final_runs(acc, acc.rect(), channels, ctx, stats)) {
        out.wire = std::move(*runs);
        out.rgba = std::move(acc);  // what the runs were cut from
        stats.blend_seconds += clock.seconds();
        return out;
      }
    }
    if (!opaque) {  // RGBA travels: the blend buffer itself, over the background in place
      blend_background(acc, ctx, stats);
      out.rgba = std::move(acc);
      return out;
    }
    const int64_t n = out.rect.area();
    out.rgb = AlignedBuffer<float>(static_cast<std::size_t>(3 * n), AlignedBuffer<float>::Pixels{});
    const float* c = out.rect.empty() ? nullptr : acc.floats().data();
    float* o = out.rgb.data();
#pragma omp parallel for num_threads(ctx.threads > 0 ? ctx.threads : omp_get_max_threads()) schedule(static) if (n > 65536)
    for (int64_t i = 0; i < n; ++i) {
      const float t = 1 - c[4 * i + 3];
      o[3 * i + 0] = c[4 * i + 0] + t * bg.r;
      o[3 * i + 1] = c[4 * i + 1] + t * bg.g;
      o[3 * i + 2] = c[4 * i + 2] + t * bg.b;
    }
    stats.blend_seconds += clock.seconds();
    return out;
  }

  // The display's final image, before anything lands in it: background where no rect reaches.
  // (The background, like every scrim colour, is premultiplied: what a transparent pixel becomes
  // over it.) Where RGB lands, alpha must already be the background's 1: then the whole image is
  // filled first; RGBA regions overwrite everything, so only what they leave is filled.
  static Image final_image(const TodTreePlan& plan, bool opaque, const Context& ctx) {
    Image out(ctx.width, ctx.height, Rect{0, 0, ctx.width, ctx.height}, Image::Uninitialised{});
    const int localities = static_cast<int>(plan.layout.localities().size());
    std::vector<Rect> finished;
    if (!opaque)
      for (int region = 0; region < plan.layout.regions(); ++region) finished.push_back(plan.merged(region, 0, localities));
    fill_uncovered(out, finished, ctx.background);
    return out;
  }

  // The gather's receives on the display, one per region another rank holds, in region order (a
  // holder of several sends them in that order, with one tag).
  struct FinalReceives {
    std::vector<Rect> rects;
    std::vector<comm::Datatype> types;
    std::vector<comm::Request> receives;
  };

  // Every region's receive is posted in place, so that finished pixels (`channels` floats a
  // pixel) land where they belong.
  static FinalReceives post_final_receives(Image& out, const TodTreePlan& plan, int channels, const Context& ctx,
                                           Stats& stats) {
    const comm::Communicator& comm = *ctx.comm;
    const int localities = static_cast<int>(plan.layout.localities().size());
    FinalReceives f;
    for (int region = 0; region < plan.layout.regions(); ++region) {
      const Rect rect = plan.merged(region, 0, localities);
      const int holder = ctx.order[static_cast<std::size_t>(plan.layout.owner(0, region))];
      if (rect.empty() || holder == comm.rank()) continue;
      f.rects.push_back(rect);
      f.types.push_back(comm::Datatype::pixels_in_rows(rect.height(), rect.width(), channels, int64_t{4} * ctx.width));
      f.receives.push_back(comm::Request::receive(comm, out.row(rect.y0) + 4 * rect.x0, f.types.back(), holder, comm::kGather));
      ++stats.messages_received;
    }
    return f;
  }

  // The display's own regions placed, and the others as they land. Under a sparse encoding a
  // holder may send the wire's pieces of its blend buffer instead (finish_region, final_runs), so
  // a shorter message is those words, spread over the region's rows in the receive's layout: they
  // are gathered out, decoded and blended over the background there. (No probing for the length:
  // a dense region costs the same under every encoding.)
  static void receive_finals(Image& out, const TodTreePlan& plan, const std::vector<FinalRegion>& finals,
                             FinalReceives& gathering, int channels, const Context& ctx, Stats& stats) {
    const int localities = static_cast<int>(plan.layout.localities().size());
    for (const FinalRegion& f : finals) {
      const Rect rect = plan.merged(f.region, 0, localities);
      if (!rect.empty()) place_rows(f.data().data(), rect, channels, out.row(rect.y0) + 4 * rect.x0, ctx.width);
    }
    const std::vector<Rect>& rects = gathering.rects;
    std::vector<comm::Request>& receives = gathering.receives;
    for (std::size_t left = receives.size(); left > 0; --left) {
      int64_t words = 0;
      const std::size_t i = static_cast<std::size_t>(comm::wait_any(receives, &words));
      const Rect& rect = rects[i];
      if (words == int64_t{channels} * rect.area()) {  // finished pixels, in place
        stats.bytes_received += 4 * words;
        continue;
      }
      IncomingPiece in(ctx, rect);
      std::span<float> into = in.buffer();
      SCRIM_CHECK(words >= 0 && static_cast<std::size_t>(words) <= into.size());
      if (!sim::timing_only()) gather_rows(out.row(rect.y0) + 4 * rect.x0, rect.width(), channels, ctx.width, words, into.data());
      in.arrived(words);
      const Piece piece = in.take(stats);
      Stopwatch clock;
      fill_rect(out, rect, ctx.background);  // the words landed there
      accumulate_in_front(out, piece, ctx.threads);
      stats.blend_seconds += clock.seconds();
    }
  }

  // The first `words` floats of a receive laid out as pixels_in_rows(…, channels, 4 · width)
  // at `base`, packed into `to`.
  static void gather_rows(const float* base, int pixels, int channels, int width, int64_t words, float* to) {
    const int64_t per_row = int64_t{channels} * pixels;
    for (int64_t y = 0; words > 0; ++y) {
      const float* row = base + int64_t{4} * width * y;
      const int64_t n = std::min(words, per_row);
      for (int64_t w = 0; w < n; ++w) to[w] = row[4 * (w / channels) + w % channels];
      to += n;
      words -= n;
    }
  }

  // The display's own region: `channels` floats a pixel, packed, into the RGBA rows at `base`.
  static void place_rows(const float* from, const Rect& rect, int channels, float* base, int width) {
    for (int y = 0; y < rect.height(); ++y) {
      float* row = base + int64_t{4} * width * y;
      const float* in = from + int64_t{channels} * rect.width() * y;
      if (channels == 4) {
        std::copy_n(in, 4 * rect.width(), row);
        continue;
      }
      for (int x = 0; x < rect.width(); ++x) std::copy_n(in + 3 * x, 3, row + 4 * x);
    }
  }

  Image dense_;
};

}  // namespace

std::unique_ptr<Compositor> make_tod_tree() { return std::make_unique<TodTree>(); }

}  // namespace scrim::composite
