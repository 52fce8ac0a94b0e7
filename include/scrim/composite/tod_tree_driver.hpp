// TOD-Tree's three stages (Grosset et al. 2015; dissertation sec. 4.2.1, Algorithms 1–3), written
// once over a backend that owns the pixels: host memory (composite/tod_tree.cpp) or a Device's
// (gpu/device_tod_tree.cpp; ch. 5.2.2: "the only changes needed are blending and memory
// allocation"). The driver decides who sends what to whom, in which order, and what is blended
// on which side; the backend allocates, blends and moves pixels.
//
//   Stage 1 (Alg. 1), grouped direct send: localities of r consecutive ranks in visibility order;
//     every member owns 1/r of the image (a strip of rows) and receives that region from the
//     others. Receives are posted first; the first half of a locality sends front to back and
//     blends front to back (each piece behind what it has), the second half back to front (each
//     piece in front), so that not everyone sends to the same member first. The blend buffer
//     starts as a copy of the first piece in blending order (zeroed only where that piece does
//     not reach), not zeroed while the messages fly: one pass less. Pieces are blended in
//     sweeps: the next piece in order, waited for, and every later one already there, in one
//     pass over the buffer (the host's blend_sweep.hpp), not one pass a piece.
//   Stage 2 (Alg. 2), a k-ary tree per region over the region's owners, one per locality: in each
//     round one of every k receives the others' images and blends them, those in front in front
//     of its own and those behind behind it. The receiver is the group's first, as published,
//     except in the group that holds the display's locality: there it is that one, so the tree
//     ends beside the display and stage 3 stays within its locality (its node, where localities
//     are nodes) instead of crossing the network from the front locality. The last
//     round's receiver then blends the background behind everything in the same pass that drops
//     alpha (the dissertation blends it "while waiting", which would put it in front of images
//     that had not arrived yet). Over an opaque background only colour travels on: a quarter less.
//   Stage 3 (Alg. 3), gather: each region lands in the display's final image, in place where its
//     rows are whole ones, else unpacked into place on arrival. The display posts these receives
//     before stage 1, so that regions finished early land while it composites its own.
//
// Sends are asynchronous throughout (stage 2's are blocking in the original; a rank that owns
// several regions takes part in several trees, where blocking sends could deadlock) and are
// completed at the end.
//
// A backend provides (see tod_tree.cpp's HostBackend for the reference one):
//   Buffer                       an image of a rect: rows contiguous, full screen coordinates
//   Incoming                     a piece on its way in, default-constructible (nothing to receive)
//   Final                        a region's finished pixels on its last holder
//   Buffer buffer(rect)                             uninitialised pixels for `rect`
//   Incoming receive(rect, from_rank, tag)          posts a receive (nothing for an empty rect)
//   void arrive(Incoming&)                          waits for it
//   void send(const Buffer&, piece, to_rank, tag)   the rows of `piece` (queued until flush())
//   void flush()                                    sends what is queued
//   bool ready(Incoming&)                           whether it arrived (then it is taken), without waiting
//   void blend(acc, std::span<const Step>)          the steps in order (TodTreeStep), in as few
//                                                   passes over acc as the backend can
//   Final finish(acc, region, may_send_runs)        background behind, alpha dropped if opaque
//   void send_final(const Final&, to_rank)          stage 3 (queued until flush())
//   void place(const std::vector<Final>&, TodTreeGather&)   the display's own regions
//   void wait_for_sends()
#pragma once

#include <optional>
#include <span>
#include <vector>

#include "scrim/base/aligned_buffer.hpp"
#include "scrim/base/fault.hpp"
#include "scrim/base/trace.hpp"
#include "scrim/comm/request.hpp"
#include "scrim/comm/tod_tree_layout.hpp"
#include "scrim/composite/compositor.hpp"
#include "scrim/composite/tod_tree_plan.hpp"

namespace scrim::composite {

// The display's end of stage 3, in host memory whatever the backend: the final image, with the
// background where no region lands, and one receive per region another rank holds (`channels`
// floats a pixel: 3 over an opaque background, else 4). A holder may send the
// wire's pieces of its region instead (a sparse encoding; TodTreeFrame's may_send_runs): a
// shorter message, decoded and blended over the background on arrival.
class TodTreeGather {
 public:
  TodTreeGather(const TodTreePlan& plan, int channels, const Context& ctx, Stats& stats);
  TodTreeGather(const TodTreeGather&) = delete;
  TodTreeGather& operator=(const TodTreeGather&) = delete;
  // A region this rank finished itself: `channels` floats a pixel, packed.
  void place(int region, const float* packed);
  // Waits for the other regions; returns the final image.
  image::Image receive_all();

 private:
  const TodTreePlan& plan_;
  const Context& ctx_;
  Stats& stats_;
  int channels_;
  image::Image out_;
  std::vector<Rect> rects_;                   // by receive
  std::vector<comm::Datatype> types_;
  std::vector<comm::Request> receives_;
};

// One step of blending into a buffer: the part of this rank's image inside `rect`, or a piece
// that arrived, as the buffer's start (acc = it, transparent wherever it does not reach), behind
// what the buffer holds, or in front of it.
template <typename Buffer, typename Incoming>
struct TodTreeStep {
  enum class Op { start, behind, in_front };
  Op op;
  const Buffer* image = nullptr;
  Rect rect;
  Incoming* in = nullptr;
};

template <typename Backend>
class TodTreeFrame {
 public:
  using Buffer = typename Backend::Buffer;
  using Incoming = typename Backend::Incoming;
  using Final = typename Backend::Final;
  using Step = TodTreeStep<Buffer, Incoming>;
  using Op = typename Step::Op;

  // `mine` is this rank's image (ctx.rects[rank], or the whole screen for whole regions).
  TodTreeFrame(Backend& backend, const Buffer& mine, const TodTreePlan& plan, const Context& ctx, Stats& stats)
      : b_(backend),
        mine_(mine),
        plan_(plan),
        ctx_(ctx),
        stats_(stats),
        rank_(ctx.rank()),
        v_(ctx.position(rank_)),
        my_locality_(plan.layout.locality_of(v_)),
        locality_(plan.layout.localities()[static_cast<std::size_t>(my_locality_)]),
        my_regions_(plan.layout.regions_of(v_)),
        first_half_(2 * (v_ - locality_.first) < locality_.size),
        channels_(ctx.background.a == 1.0f && !ctx.options.keep_alpha ? 3 : 4),
        displays_(rank_ == ctx.display_rank) {}

  image::Image compose() {
    if (displays_) {
      TraceScope posting(stats_.trace, "stage 3: post the gather");
      gather_.emplace(plan_, channels_, ctx_, stats_);
    }
    stage1();
    stage2();
    return stage3();
  }

 private:
  // Algorithm 1: grouped direct send within the locality.
  void stage1() {
    fault_point_round(1, rank_);
    std::optional<TraceScope> phase(std::in_place, stats_.trace, "stage 1: buffer setup");
    std::vector<std::vector<Incoming>> incoming(my_regions_.size());  // [my region][member]
    for (std::size_t m = 0; m < my_regions_.size(); ++m) {
      incoming[m].resize(static_cast<std::size_t>(locality_.size));
      for (int u = locality_.first; u < locality_.first + locality_.size; ++u)
        if (u != v_)
          incoming[m][static_cast<std::size_t>(u - locality_.first)] =
              b_.receive(intersect(rect_at(u), strip(my_regions_[m])), rank_at(u), tod_stage1_tag(my_regions_[m]));
    }
    phase.emplace(stats_.trace, "stage 1: send");
    for (int step = 0; step < locality_.size; ++step) {
      const int u = member_at(step);
      if (u == v_) continue;
      for (int region : plan_.layout.regions_of(u))
        b_.send(mine_, intersect(mine_.rect(), strip(region)), rank_at(u), tod_stage1_tag(region));
    }
    b_.flush();
    // One blend buffer per owned region, covering everything the tree will merge into it.
    phase.emplace(stats_.trace, "stage 1: blend buffer");
    long long reach = 1;  // the localities this one holds the merge of when its last round is done
    for (int j = 0; j < plan_.layout.tree_rounds() && receives_in_round(reach); ++j) reach *= plan_.layout.k();
    for (int region : my_regions_) acc_.push_back(b_.buffer(plan_.merged(region, my_locality_ - my_locality_ % reach, reach)));
    phase.reset();
    for (std::size_t m = 0; m < my_regions_.size(); ++m) {
      // The region's pieces in blending order: the first starts the buffer, each later one goes
      // behind it (first half) or in front of it (second half).
      std::vector<Step> steps;
      for (int step = 0; step < locality_.size; ++step) {
        const int u = member_at(step);
        const Op op = step == 0 ? Op::start : first_half_ ? Op::behind : Op::in_front;
        if (u == v_)
          steps.push_back({op, &mine_, intersect(mine_.rect(), strip(my_regions_[m])), nullptr});
        else
          steps.push_back({op, nullptr, Rect{}, &incoming[m][static_cast<std::size_t>(u - locality_.first)]});
      }
      blend_in_sweeps(acc_[m], steps, "stage 1: receive / wait", "stage 1: blend");
      incoming[m].clear();  // the receive buffers go
    }
  }

  // Algorithm 2: a k-ary tree per region over its owners, one per locality.
  void stage2() {
    const int rounds = plan_.layout.tree_rounds(), k = plan_.layout.k();
    const int localities = static_cast<int>(plan_.layout.localities().size());
    for (std::size_t m = 0; m < my_regions_.size(); ++m) {
      const int region = my_regions_[m];
      Buffer& acc = acc_[m];
      long long step = 1;
      for (int j = 0; j < rounds; ++j, step *= k) {
        fault_point_round(2 + j, rank_);
        const long long group = my_locality_ - my_locality_ % (step * k);
        if (!receives_in_round(step)) {  // a sender this round: everything to the group's holder
          TraceScope sending(stats_.trace, "stage 2: send");
          const int receiver = plan_.layout.owner(plan_.holder(group, step * k), region);
          b_.send(acc, acc.rect(), rank_at(receiver), tod_stage2_tag(region, j));
          b_.flush();
          break;
        }
        // The group's other members, nearest first on each side: those in front go in front of
        // what this rank holds, those behind behind it.
        const long long mine = my_locality_ - my_locality_ % step;
        std::vector<long long> members;
        for (long long t = mine - step; t >= group; t -= step) members.push_back(t);
        for (long long t = mine + step; t < group + step * k && t < localities; t += step) members.push_back(t);
        std::vector<Incoming> from;
        for (long long t : members)
          from.push_back(b_.receive(plan_.merged(region, t, step), rank_at(plan_.layout.owner(plan_.holder(t, step), region)),
                                    tod_stage2_tag(region, j)));
        std::vector<Step> steps;
        for (std::size_t i = 0; i < members.size(); ++i)
          steps.push_back({members[i] < mine ? Op::in_front : Op::behind, nullptr, Rect{}, &from[i]});
        blend_in_sweeps(acc, steps, "stage 2: receive / wait", "stage 2: blend");
        if (j == rounds - 1) finish(acc, region);
      }
      if (rounds == 0) finish(acc, region);  // one locality: its owners are the final holders
    }
  }

  // Algorithm 3: every final region to the display.
  image::Image stage3() {
    std::optional<TraceScope> gather(std::in_place, stats_.trace, "stage 3: final gather");
    fault_point("gather", rank_);
    image::Image out;
    if (displays_) {
      b_.place(finals_, *gather_);
      out = gather_->receive_all();
    } else {
      for (const Final& f : finals_) b_.send_final(f, ctx_.display_rank);
      b_.flush();
    }
    gather.reset();
    TraceScope waiting(stats_.trace, "send completion");
    b_.wait_for_sends();
    return out;
  }

  // Blends the steps into acc in order, in sweeps: each takes the next step, waiting for its
  // piece, and every later one already there, and blends them in one pass over the buffer.
  void blend_in_sweeps(Buffer& acc, std::vector<Step>& steps, const char* waiting, const char* blending) {
    for (std::size_t next = 0; next < steps.size();) {
      if (steps[next].in) {
        TraceScope wait(stats_.trace, waiting);
        b_.arrive(*steps[next].in);
      }
      std::size_t end = next + 1;
      while (end < steps.size() && (!steps[end].in || b_.ready(*steps[end].in))) ++end;
      TraceScope blend(stats_.trace, blending);
      b_.blend(acc, std::span<const Step>(steps).subspan(next, end - next));
      next = end;
    }
  }

  // The region's last holder: the background behind, alpha dropped over an opaque one.
  void finish(Buffer& acc, int region) {
    TraceScope background(stats_.trace, "stage 2: background, strip alpha");
    finals_.push_back(b_.finish(acc, region, !displays_));
  }

  // Whether this locality holds its group's merge in the tree round that merges groups of
  // `step` × k localities (of which it holds its own `step`'s): it is the group's holder.
  bool receives_in_round(long long step) const {
    const long long group = my_locality_ - my_locality_ % (step * plan_.layout.k());
    return plan_.holder(group, step * plan_.layout.k()) == my_locality_;
  }

  // The locality's members in the order this rank sends to them and blends their pieces.
  int member_at(int step) const {
    return first_half_ ? locality_.first + step : locality_.first + locality_.size - 1 - step;
  }
  int rank_at(int position) const { return ctx_.order[static_cast<std::size_t>(position)]; }
  const Rect& rect_at(int position) const { return plan_.rects[static_cast<std::size_t>(position)]; }
  const Rect& strip(int region) const { return plan_.strips[static_cast<std::size_t>(region)]; }

  Backend& b_;
  const Buffer& mine_;
  const TodTreePlan& plan_;
  const Context& ctx_;
  Stats& stats_;
  const int rank_, v_, my_locality_;
  const comm::Locality& locality_;
  const std::vector<int> my_regions_;
  const bool first_half_;
  const int channels_;
  const bool displays_;
  std::vector<Buffer> acc_;     // by owned region
  std::vector<Final> finals_;   // the regions this rank finished
  std::optional<TodTreeGather> gather_;  // the display's
};

}  // namespace scrim::composite
