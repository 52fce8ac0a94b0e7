// TOD-Tree on device memory: the backend of composite/tod_tree_driver.hpp whose buffers are
// DeviceImages and whose blends are the Device's kernels, which take a piece inside a wider image
// as rows with a pitch (one launch a piece, not a row). Device memory is sent only after a stream
// synchronisation, since the kernels that write it run asynchronously: sends are queued and
// flushed together after one. The display rank's final image is host memory (TodTreeGather):
// regions land in place there as on the CPU; its own are copied down.
#include "scrim/gpu/device_tod_tree.hpp"

#include <algorithm>
#include <optional>
#include <span>

#include "scrim/base/error.hpp"
#include "scrim/comm/request.hpp"
#include "scrim/composite/tod_tree_driver.hpp"
#include "scrim/composite/tod_tree_plan.hpp"

namespace scrim::gpu {

namespace {

using composite::Context;
using composite::Stats;
using Copy = Device::Copy;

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

// The messages of one compose call: device memory in place, or staged through pinned buffers.
class Transfers {
 public:
  Transfers(Device& d, const comm::Communicator& c, bool staged, Stats& stats)
      : device_(d), comm_(c), staged_(staged), stats_(stats) {}

  // A piece to receive into device memory (no data: nothing to receive).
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

  // Queues `floats` floats of device memory at `data` (which must stay alive until finish()),
  // sent at flush(), after one stream synchronisation.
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
      sends_.push_back(comm::Request::send(comm_, std::span<const float>(from, static_cast<std::size_t>(q.floats)), q.to, q.tag));
      stats_.bytes_sent += q.floats * static_cast<int64_t>(sizeof(float));
      ++stats_.messages_sent;
    }
    queued_.clear();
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

class DeviceBackend {
 public:
  using Buffer = DeviceImage;
  using Incoming = Transfers::Incoming;
  // A region's final pixels on its last holder, in device memory: RGB over an opaque
  // background, else RGBA.
  struct Final {
    int region;
    DeviceBuffer rgb;
    DeviceImage rgba;
    const float* data() const { return rgba.data() ? rgba.data() : rgb.data(); }
    int64_t floats() const { return static_cast<int64_t>(rgba.data() ? 4 * rgba.pixel_count() : rgb.size()); }
  };

  DeviceBackend(Device& d, bool staged, const Context& ctx, Stats& stats)
      : d_(d), ctx_(ctx), opaque_(ctx.background.a == 1.0f && !ctx.options.keep_alpha), io_(d, *ctx.comm, staged, stats) {}

  DeviceImage buffer(const Rect& rect) { return DeviceImage(d_, ctx_.width, ctx_.height, rect); }
  Incoming receive(const Rect& rect, int from, int tag) {
    Incoming in;
    if (rect.empty()) return in;
    in.piece = DeviceImage(d_, ctx_.width, ctx_.height, rect);
    io_.receive(in, from, tag);
    return in;
  }
  void arrive(Incoming& in) {
    if (in.piece.data()) io_.arrive(in);
  }
  void send(const DeviceImage& image, const Rect& piece, int to, int tag) {
    if (piece.empty()) return;
    SCRIM_CHECK(piece.x0 == image.rect().x0 && piece.x1 == image.rect().x1);  // whole rows, contiguous
    io_.later(image.row(piece.y0), 4 * piece.area(), to, tag);
  }
  void flush() { io_.flush(); }

  // Only a piece with nothing in it is ready without a wait: a device blends piece by piece, one
  // kernel each (its memory is fast enough that sweeps have not been needed).
  bool ready(Incoming& in) { return !in.piece.data(); }
  void blend(DeviceImage& acc, std::span<const composite::TodTreeStep<DeviceImage, Incoming>> steps) {
    using Op = composite::TodTreeStep<DeviceImage, Incoming>::Op;
    for (const auto& step : steps) {
      const DeviceImage& image = step.in ? step.in->piece : *step.image;
      const Rect rect = step.in ? step.in->piece.rect() : step.rect;
      if (step.op == Op::start)
        start_from(d_, acc, image, rect);
      else
        blend_piece(acc, image, rect, step.op == Op::behind);
    }
  }
  void blend_piece(DeviceImage& acc, const DeviceImage& image, const Rect& rect, bool behind) {
    if (rect.empty()) return;
    float* a = acc.at(rect.x0, rect.y0);
    const float* p = image.at(rect.x0, rect.y0);
    if (behind)
      d_.under(a, acc.rect().width(), p, image.rect().width(), rect.width(), rect.height());
    else
      d_.in_front(a, acc.rect().width(), p, image.rect().width(), rect.width(), rect.height());
  }

  Final finish(DeviceImage& acc, int region, bool /*may_send_runs: the wire's runs are the host's*/) {
    Final f{region, {}, {}};
    if (!opaque_) {
      if (!transparent(ctx_.background)) d_.background(acc.data(), acc.pixel_count(), ctx_.background);
      f.rgba = std::move(acc);
      return f;
    }
    f.rgb = DeviceBuffer(d_, static_cast<std::size_t>(3 * acc.pixel_count()));
    d_.strip_alpha(acc.data(), f.rgb.data(), acc.pixel_count(), ctx_.background);
    return f;
  }
  void send_final(const Final& f, int to) { io_.later(f.data(), f.floats(), to, comm::kGather); }
  // The display's own regions, copied down after one synchronisation.
  void place(const std::vector<Final>& finals, composite::TodTreeGather& gather) {
    std::vector<std::vector<float>> own;
    for (const Final& f : finals) {
      own.emplace_back(static_cast<std::size_t>(f.floats()));
      if (f.floats() > 0) d_.copy(own.back().data(), f.data(), f.floats(), Copy::DeviceToHost);
    }
    d_.synchronize();
    for (std::size_t i = 0; i < finals.size(); ++i) gather.place(finals[i].region, own[i].data());
  }
  void wait_for_sends() {
    io_.finish();  // then the buffers go
    d_.synchronize();
  }

 private:
  Device& d_;
  const Context& ctx_;
  const bool opaque_;
  Transfers io_;
};

}  // namespace

DeviceTodTree::DeviceTodTree(Device& device, bool force_staging)
    : device_(device), staged_(force_staging || !device.mpi_can_take_device_pointers()) {}

std::string DeviceTodTree::transport() const {
  if (staged_) return "host-staged";
  return device_.is_host() ? "host" : "device-direct";
}

// Every piece travels on devices (no node window): r and k priced so.
void DeviceTodTree::validate(const Context& ctx) const { composite::tod_tree_parameters(ctx, 0); }

std::string DeviceTodTree::parameters(const Context& ctx) const { return composite::describe_tod_tree_parameters(ctx, 0); }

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

image::Image DeviceTodTree::final_image(const DeviceImage& mine, const Context& ctx) {
  Device& d = device_;
  // As composite::final_image: the image widened to the screen, then over the background.
  DeviceImage full(d, ctx.width, ctx.height, Rect{0, 0, ctx.width, ctx.height});
  start_from(d, full, mine, mine.rect());
  if (!transparent(ctx.background)) d.background(full.data(), full.pixel_count(), ctx.background);
  return full.download();
}

image::Image DeviceTodTree::compose_device(const DeviceImage& input, const Context& ctx, Stats& stats) {
  SCRIM_CHECK(input.width() == ctx.width && input.height() == ctx.height);
  if (ctx.size() == 1) return final_image(input, ctx);
  const bool whole = ctx.options.tod.whole_regions;
  DeviceImage widened;  // whole regions (--tod-dense): every rank sends them, as the original does
  if (whole && input.rect() != Rect{0, 0, ctx.width, ctx.height}) {
    widened = DeviceImage(device_, ctx.width, ctx.height, Rect{0, 0, ctx.width, ctx.height});
    start_from(device_, widened, input, input.rect());
  }
  const composite::TodTreePlan plan = composite::make_tod_tree_plan(ctx, whole, 0);
  stats.figures["device_direct"] = staged_ ? 0 : 1;
  DeviceBackend backend(device_, staged_, ctx, stats);
  return composite::TodTreeFrame<DeviceBackend>(backend, widened.data() ? widened : input, plan, ctx, stats).compose();
}

}  // namespace scrim::gpu
