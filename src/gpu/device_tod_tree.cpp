// TOD-Tree on device memory (dissertation ch. 5.2.2: "the only changes needed are blending and
// memory allocation"). The three stages follow composite/tod_tree.cpp step for step — read it
// first; its comments on regions, send order, blend order and the last round's background are
// not repeated here — with these differences:
//   - every image buffer is device memory (DeviceImage), blended by the Device's kernels, which
//     take a piece inside a wider image as rows with a pitch (one launch a piece, not a row);
//   - messages travel from and into device memory, or through pinned host buffers (transport());
//     device memory is sent only after a stream synchronisation, since the kernels that write it
//     run asynchronously;
//   - the display rank's final image is host memory: RGB or RGBA regions land in place through
//     the strided datatype, as on the CPU; its own regions are copied down.
// The layout (comm::TodTreeLayout), the regions (split_rows of the bounding rect of all active
// rects), the tags, and the choice of r and k are the CPU compositor's.
#include "device_tod_tree.hpp"

#include "scrim/composite/tod_tree_plan.hpp"

#include <algorithm>
#include <optional>

#include "../composite/exchange.hpp"  // composite::fill_uncovered
#include "scrim/base/error.hpp"
#include "scrim/base/timer.hpp"
#include "scrim/comm/request.hpp"
#include "scrim/comm/schedule.hpp"
#include "scrim/comm/tod_tree_layout.hpp"

namespace scrim::gpu {

namespace {

using composite::Context;
using composite::Options;
using composite::Stats;
using Copy = Device::Copy;

int stage1_tag(int region) { return composite::tod_stage1_tag(region); }
int stage2_tag(int region, int round) { return composite::tod_stage2_tag(region, round); }

// The floats of `piece` (whole rows of `image`'s rect) in device memory.
float* piece_data(const DeviceImage& image, const Rect& piece) {
  SCRIM_CHECK(piece.x0 == image.rect().x0 && piece.x1 == image.rect().x1);
  return image.row(piece.y0);
}

bool transparent(const image::Rgba& c) { return c.r == 0 && c.g == 0 && c.b == 0 && c.a == 0; }

// acc = the part of `image` inside `piece`, and transparent wherever that does not reach.
void start_from(Device& d, DeviceImage& acc, const DeviceImage& image, const Rect& piece) {
  const Rect& r = acc.rect();
  const int64_t pitch = 4 * int64_t{r.width()};
  if (piece.empty()) return d.zero_rows(acc.data(), pitch, pitch, r.height());
  d.zero_rows(acc.data(), pitch, pitch, piece.y0 - r.y0);                                   // rows above
  d.zero_rows(acc.row(piece.y1 - 1) + pitch, pitch, pitch, r.y1 - piece.y1);                // rows below
  d.zero_rows(acc.row(piece.y0), pitch, 4 * int64_t{piece.x0 - r.x0}, piece.height());      // left of it
  d.zero_rows(acc.at(piece.x1, piece.y0), pitch, 4 * int64_t{r.x1 - piece.x1}, piece.height());  // right
  d.copy_rows(acc.at(piece.x0, piece.y0), pitch, image.at(piece.x0, piece.y0), 4 * int64_t{image.rect().width()},
              4 * int64_t{piece.width()}, piece.height(), Copy::DeviceToDevice);
}

// acc = acc over (the piece of `image` inside `rect`), or (piece) over acc, in one launch.
void blend_piece(Device& d, DeviceImage& acc, const DeviceImage& image, const Rect& rect, bool behind) {
  if (rect.empty()) return;
  float* a = acc.at(rect.x0, rect.y0);
  const float* p = image.at(rect.x0, rect.y0);
  if (behind)
    d.under(a, acc.rect().width(), p, image.rect().width(), rect.width(), rect.height());
  else
    d.in_front(a, acc.rect().width(), p, image.rect().width(), rect.width(), rect.height());
}

// acc = acc over back; acc's rect contains back's (image::accumulate_under).
void accumulate_under(Device& d, DeviceImage& acc, const DeviceImage& back) { blend_piece(d, acc, back, back.rect(), true); }

// A region's final pixels on its last holder, in device memory: RGB over an opaque background,
// else RGBA.
struct FinalRegion {
  int region;
  Rect rect;
  DeviceBuffer rgb;
  DeviceImage rgba;
  const float* data() const { return rgba.data() ? rgba.data() : rgb.data(); }
  int64_t floats() const { return static_cast<int64_t>(rgba.data() ? 4 * rgba.pixel_count() : rgb.size()); }
};

// The display's own region: `channels` floats a pixel, packed, into the RGBA rows at `base`.
void place_rows(const float* from, const Rect& rect, int channels, float* base, int width) {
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

// The messages of one compose call: device memory in place, or staged through pinned buffers.
class Transfers {
 public:
  Transfers(Device& d, const comm::Communicator& c, bool staged, Stats& stats)
      : device_(d), comm_(c), staged_(staged), stats_(stats) {}

  // A piece to receive into device memory.
  struct Incoming {
    DeviceImage piece;
    PinnedBuffer staging;
    comm::Request request;
  };
  void receive(Incoming& in, int from_rank, int tag) {
    const std::size_t n = static_cast<std::size_t>(4 * in.piece.pixel_count());
    float* into = in.piece.data();
    if (staged_) {
      in.staging = PinnedBuffer(device_, n);
      into = in.staging.data();
    }
    in.request = comm::Request::receive(comm_, std::span<float>(into, n), from_rank, tag);
    stats_.bytes_received += static_cast<int64_t>(n * sizeof(float));
    ++stats_.messages_received;
  }
  // Waits for the piece; staged, copies it to the device (ordered before the blends after it).
  void arrive(Incoming& in) {
    in.request.wait();
    if (staged_ && in.staging.data())
      device_.copy(in.piece.data(), in.staging.data(), 4 * in.piece.pixel_count(), Copy::HostToDevice);
  }

  // Sends `floats` floats of device memory at `data` (which must stay alive until finish()).
  // Sends queued with later() go out together at flush(), after one stream synchronisation.
  void later(const float* data, int64_t floats, int to_rank, int tag) {
    if (floats == 0) return;
    queued_.push_back({data, floats, to_rank, tag, nullptr});
    if (staged_) {
      staging_.emplace_back(device_, static_cast<std::size_t>(floats));
      queued_.back().host = staging_.back().data();
      device_.copy(queued_.back().host, data, floats, Copy::DeviceToHost);
    }
  }
  void flush() {
    if (queued_.empty()) return;
    device_.synchronize();  // the kernels (or copies) that wrote the data have finished
    for (const Queued& q : queued_) {
      const float* from = staged_ ? q.host : q.data;
      const std::span<const float> data(from, static_cast<std::size_t>(q.floats));
      sends_.push_back(comm::Request::send(comm_, data, q.to, q.tag));
      stats_.bytes_sent += q.floats * static_cast<int64_t>(sizeof(float));
      ++stats_.messages_sent;
    }
    queued_.clear();
  }
  void send(const float* data, int64_t floats, int to_rank, int tag) {
    later(data, floats, to_rank, tag);
    flush();
  }
  void finish() {
    comm::wait_all(sends_);
    staging_.clear();
  }

 private:
  struct Queued {
    const float* data;
    int64_t floats;
    int to, tag;
    float* host;
  };
  Device& device_;
  const comm::Communicator& comm_;
  bool staged_;
  Stats& stats_;
  std::vector<Queued> queued_;
  std::vector<PinnedBuffer> staging_;
  std::vector<comm::Request> sends_;
};

}  // namespace

DeviceTodTree::DeviceTodTree(Device& device, bool force_staging)
    : device_(device), staged_(force_staging || !device.mpi_can_take_device_pointers()) {}

std::string DeviceTodTree::transport() const {
  if (staged_) return "host-staged";
  return device_.is_host() ? "host" : "device-direct";
}

void DeviceTodTree::validate(const Context& ctx) const { composite::tod_tree_parameters(ctx); }

std::string DeviceTodTree::parameters(const Context& ctx) const { return composite::describe_tod_tree_parameters(ctx); }

void DeviceTodTree::prepare(const image::Image& mine, const Context&) {
  uploaded_ = DeviceImage::upload(device_, mine);
  uploaded_from_ = &mine;
  device_.synchronize();
}

image::Image DeviceTodTree::compose(const image::Image& mine, const Context& ctx, Stats& stats) {
  if (uploaded_from_ != &mine || uploaded_.rect() != mine.rect()) prepare(mine, ctx);
  image::Image out = compose_device(uploaded_, ctx, stats);
  uploaded_ = DeviceImage();
  uploaded_from_ = nullptr;
  return out;
}

image::Image DeviceTodTree::finish_alone(const DeviceImage& mine, const Context& ctx) {
  Device& d = device_;
  // As composite::finish_alone: the image widened to the screen, then over the background.
  DeviceImage full(d, ctx.width, ctx.height, Rect{0, 0, ctx.width, ctx.height});
  start_from(d, full, mine, mine.rect());
  if (!transparent(ctx.background)) d.background(full.data(), full.pixel_count(), ctx.background);
  return full.download();
}

image::Image DeviceTodTree::compose_device(const DeviceImage& input, const Context& ctx, Stats& stats) {
  Device& d = device_;
  const comm::Communicator& comm = *ctx.comm;
  const int P = ctx.size();
  SCRIM_CHECK(input.width() == ctx.width && input.height() == ctx.height);
  if (P == 1) return finish_alone(input, ctx);
  const bool dense = !ctx.options.tod_sparse;
  DeviceImage expanded;  // --tod-dense: every rank sends whole regions, as the original does
  if (dense && input.rect() != Rect{0, 0, ctx.width, ctx.height}) {
    expanded = DeviceImage(d, ctx.width, ctx.height, Rect{0, 0, ctx.width, ctx.height});
    start_from(d, expanded, input, input.rect());
  }
  const DeviceImage& mine = expanded.data() ? expanded : input;
  const composite::TodTreePlan plan = composite::make_tod_tree_plan(ctx, dense);
  const auto& localities = plan.layout.localities();
  const int r = plan.layout.regions(), k = plan.layout.k();
  const int v = ctx.position(comm.rank());
  const int l = plan.layout.locality_of(v);
  const comm::Locality& L = localities[static_cast<std::size_t>(l)];
  const std::vector<int> my_regions = plan.layout.regions_of(v);
  const bool opaque = ctx.background.a == 1.0f && !ctx.options.keep_alpha;
  auto rank_at = [&](int position) { return ctx.order[static_cast<std::size_t>(position)]; };
  Transfers io(d, comm, staged_, stats);
  stats.figures["device_direct"] = staged_ ? 0 : 1;

  // The display posts the gather's receives first, into its (host) final image, as the CPU
  // TOD-Tree does: a region finished early lands while the display composites its own.
  const int channels = opaque ? 3 : 4;
  const int localities_count = static_cast<int>(localities.size());
  image::Image out;
  std::vector<comm::Request> receives;
  std::vector<comm::Datatype> types;
  if (comm.rank() == ctx.display_rank) {
    TraceScope posting(stats.trace, "stage 3: post the gather");
    out = image::Image(ctx.width, ctx.height, Rect{0, 0, ctx.width, ctx.height}, image::Image::Uninitialised{});
    std::vector<Rect> finished;
    if (!opaque)
      for (int region = 0; region < r; ++region) finished.push_back(plan.merged(region, 0, localities_count));
    composite::fill_uncovered(out, finished, ctx.background);
    for (int region = 0; region < r; ++region) {
      const Rect rect = plan.merged(region, 0, localities_count);
      const int holder = plan.layout.owner(0, region);
      if (rect.empty() || rank_at(holder) == comm.rank()) continue;
      // The final image is host memory: the received colour lands in place, as on the CPU.
      types.push_back(comm::Datatype::pixels_in_rows(rect.height(), rect.width(), channels, int64_t{4} * ctx.width));
      receives.push_back(comm::Request::receive(comm, out.row(rect.y0) + 4 * rect.x0, types.back(), rank_at(holder), comm::kGather));
      stats.bytes_received += int64_t{4} * channels * rect.area();
      ++stats.messages_received;
    }
  }

  // ---- Stage 1: grouped direct send (Algorithm 1) -------------------------------------
  std::optional<TraceScope> phase(std::in_place, stats.trace, "stage 1: buffer setup");
  using Incoming = Transfers::Incoming;
  std::vector<std::vector<Incoming>> incoming(my_regions.size());  // [my region][member]
  for (std::size_t m = 0; m < my_regions.size(); ++m) {
    const int region = my_regions[m];
    incoming[m].resize(static_cast<std::size_t>(L.size));
    for (int u = L.first; u < L.first + L.size; ++u) {
      if (u == v) continue;
      const Rect piece = intersect(plan.rects[static_cast<std::size_t>(u)], plan.strips[static_cast<std::size_t>(region)]);
      if (piece.empty()) continue;
      Incoming& in = incoming[m][static_cast<std::size_t>(u - L.first)];
      in.piece = DeviceImage(d, ctx.width, ctx.height, piece);
      io.receive(in, rank_at(u), stage1_tag(region));
    }
  }
  phase.emplace(stats.trace, "stage 1: send");
  const int member = v - L.first;
  const bool first_half = 2 * member < L.size;
  for (int step = 0; step < L.size; ++step) {
    const int u = first_half ? L.first + step : L.first + L.size - 1 - step;
    if (u == v) continue;
    for (int region : plan.layout.regions_of(u)) {
      const Rect piece = intersect(mine.rect(), plan.strips[static_cast<std::size_t>(region)]);
      if (!piece.empty()) io.later(piece_data(mine, piece), 4 * piece.area(), rank_at(u), stage1_tag(region));
    }
  }
  io.flush();
  phase.emplace(stats.trace, "stage 1: blend buffer");
  const int rounds = plan.layout.tree_rounds();
  std::vector<DeviceImage> acc;
  for (std::size_t m = 0; m < my_regions.size(); ++m) {
    long long reach = 1;
    for (int j = 0; j < rounds && l % (reach * k) == 0; ++j) reach *= k;
    acc.emplace_back(d, ctx.width, ctx.height, plan.merged(my_regions[m], l, reach));
  }
  phase.reset();
  for (std::size_t m = 0; m < my_regions.size(); ++m) {
    const Rect& strip = plan.strips[static_cast<std::size_t>(my_regions[m])];
    bool started = false;
    for (int step = 0; step < L.size; ++step) {
      const int u = first_half ? L.first + step : L.first + L.size - 1 - step;
      Incoming& in = incoming[m][static_cast<std::size_t>(u - L.first)];
      // A member with nothing in this region still takes its turn, as on the CPU: first, it
      // starts the buffer as transparent.
      const DeviceImage& source = u == v ? mine : in.piece;
      if (u != v) {
        TraceScope waiting(stats.trace, "stage 1: receive / wait");
        io.arrive(in);
      }
      const Rect piece = u == v ? intersect(mine.rect(), strip) : in.piece.rect();
      TraceScope blending(stats.trace, "stage 1: blend");
      if (!started) {
        start_from(d, acc[m], source, piece);
        started = true;
        continue;
      }
      blend_piece(d, acc[m], source, piece, first_half);
    }
    if (!started) start_from(d, acc[m], mine, Rect{});
    incoming[m].clear();  // the receive buffers go back (reused after the next synchronisation)
  }

  // ---- Stage 2: k-ary tree per region (Algorithm 2) -----------------------------------
  std::vector<FinalRegion> finals;
  // The last round's receiver (or the lone owner): the received images behind its own, then the
  // background behind everything, alpha dropped over an opaque background.
  auto finish_region = [&](DeviceImage& a, std::vector<Incoming>& from, int region) {
    for (Incoming& in : from) {
      if (!in.piece.data()) continue;
      {
        TraceScope waiting(stats.trace, "stage 2: receive / wait");
        io.arrive(in);
      }
      TraceScope blending(stats.trace, "stage 2: blend");
      accumulate_under(d, a, in.piece);
    }
    TraceScope background(stats.trace, "stage 2: background, strip alpha");
    FinalRegion final_region{region, a.rect(), {}, {}};
    if (!opaque) {
      if (!transparent(ctx.background)) d.background(a.data(), a.pixel_count(), ctx.background);
      final_region.rgba = std::move(a);
      return final_region;
    }
    final_region.rgb = DeviceBuffer(d, static_cast<std::size_t>(3 * final_region.rect.area()));
    d.strip_alpha(a.data(), final_region.rgb.data(), final_region.rect.area(), ctx.background);
    return final_region;
  };
  for (std::size_t m = 0; m < my_regions.size(); ++m) {
    const int region = my_regions[m];
    long long step = 1;
    for (int j = 0; j < rounds; ++j, step *= k) {
      if (l % (step * k) != 0) {  // a sender this round: everything to the receiver in front
        TraceScope sending(stats.trace, "stage 2: send");
        const int receiver = plan.layout.owner(static_cast<int>(l - l % (step * k)), region);
        io.send(acc[m].data(), 4 * acc[m].pixel_count(), rank_at(receiver), stage2_tag(region, j));
        break;
      }
      std::vector<Incoming> from;
      for (int c = 1; c < k && l + c * step < localities_count; ++c) {
        const int t = static_cast<int>(l + c * step);
        Incoming in;
        const Rect rect = plan.merged(region, t, step);
        if (!rect.empty()) {
          in.piece = DeviceImage(d, ctx.width, ctx.height, rect);
          io.receive(in, rank_at(plan.layout.owner(t, region)), stage2_tag(region, j));
        }
        from.push_back(std::move(in));
      }
      if (j == rounds - 1) {
        finals.push_back(finish_region(acc[m], from, region));
      } else {
        for (Incoming& in : from) {
          if (!in.piece.data()) continue;
          {
            TraceScope waiting(stats.trace, "stage 2: receive / wait");
            io.arrive(in);
          }
          TraceScope blending(stats.trace, "stage 2: blend");
          accumulate_under(d, acc[m], in.piece);
        }
      }
    }
    if (rounds == 0) {  // one locality: its owners are the final holders
      std::vector<Incoming> none;
      finals.push_back(finish_region(acc[m], none, region));
    }
  }

  // ---- Stage 3: gather (Algorithm 3) ---------------------------------------------------
  std::optional<TraceScope> gather(std::in_place, stats.trace, "stage 3: final gather");
  if (comm.rank() != ctx.display_rank) {
    for (const FinalRegion& f : finals) io.later(f.data(), f.floats(), ctx.display_rank, comm::kGather);
    io.flush();
  }
  if (comm.rank() == ctx.display_rank) {
    std::vector<std::vector<float>> own;  // this rank's regions, copied down
    for (const FinalRegion& f : finals) {
      own.emplace_back(static_cast<std::size_t>(f.floats()));
      if (f.floats() > 0) d.copy(own.back().data(), f.data(), f.floats(), Copy::DeviceToHost);
    }
    d.synchronize();
    for (std::size_t i = 0; i < finals.size(); ++i)
      if (!finals[i].rect.empty())
        place_rows(own[i].data(), finals[i].rect, channels, out.row(finals[i].rect.y0) + 4 * finals[i].rect.x0, ctx.width);
    comm::wait_all(receives);
  }
  gather.reset();
  {
    TraceScope waiting(stats.trace, "send completion");
    io.finish();  // then the buffers go
  }
  d.synchronize();
  return out;
}

}  // namespace scrim::gpu
