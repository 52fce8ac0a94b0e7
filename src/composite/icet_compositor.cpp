// IceT (Moreland et al.), the compositing library of ParaView and VisIt, behind scrim's
// Compositor interface, for side-by-side comparisons on the same partial images.
//
// Settings, chosen to give IceT its best: ordered compositing (ICET_ORDERED_COMPOSITE with
// the k-d visibility order), float RGBA colour and no depth, one tile covering the image on the
// display rank, and every rank's valid-pixel viewport (its active rect) passed to
// icetCompositeImage, which lets IceT skip the empty parts. The background is blended by scrim
// after IceT, as for every scrim compositor (IceT's own background handling differs between
// strategies unless ICET_CORRECT_COLORED_BACKGROUND is set). IceT reads a full-screen colour
// buffer: prepare() copies the active rect into one, outside the timed frame.
//
// IceT's split and vtree strategies do not support ordered compositing and would return wrong
// images; they are listed but refused for volume rendering.
#include <IceT.h>
#include <IceTMPI.h>

#include <cstring>

#include "exchange.hpp"
#include "scrim/base/error.hpp"
#include "scrim/composite/compositor.hpp"
#include "scrim/image/blend.hpp"

namespace scrim::composite {

namespace {

class IceTCompositor final : public Compositor {
 public:
  IceTCompositor(std::string name, IceTEnum strategy, IceTEnum single) : name_(std::move(name)), strategy_(strategy), single_(single) {}
  ~IceTCompositor() override {
    if (context_) icetDestroyContext(context_);
    if (communicator_) icetDestroyMPICommunicator(communicator_);
  }

  std::string name() const override { return name_; }

  void validate(const Context& ctx) const override {
    if (strategy_ == ICET_STRATEGY_SPLIT || strategy_ == ICET_STRATEGY_VTREE)
      throw Error(cat(name_, ": IceT's ", strategy_ == ICET_STRATEGY_SPLIT ? "split" : "vtree",
                      " strategy does not support ordered compositing and would give a wrong volume image; use "
                      "icet:reduce, icet:direct or one of the icet:sequential-* strategies"));
    (void)ctx;
  }

  void prepare(const image::Image& mine, const Context& ctx) override {
    if (ctx.size() == 1) return;
    const std::size_t floats = static_cast<std::size_t>(4) * ctx.width * ctx.height;
    if (buffer_.size() != floats) {
      buffer_ = AlignedBuffer<float>(floats);
      buffer_.fill(0.0f);
      previous_ = {};
    }
    // Clear what the last image left outside this one's rect, then copy this one's rect.
    const int w = ctx.width;
    for (int y = previous_.y0; y < previous_.y1; ++y)
      std::memset(buffer_.data() + 4 * (int64_t{y} * w + previous_.x0), 0, sizeof(float) * 4 * previous_.width());
    const Rect& r = mine.rect();
    for (int y = r.y0; y < r.y1; ++y)
      std::memcpy(buffer_.data() + 4 * (int64_t{y} * w + r.x0), mine.row(y), sizeof(float) * 4 * r.width());
    previous_ = r;
    prepared_ = &mine;
  }

  image::Image compose(const image::Image& mine, const Context& ctx, Stats& stats) override {
    if (ctx.size() == 1) return final_image(mine, ctx);
    SCRIM_CHECK(prepared_ == &mine);
    use_context(ctx);
    icetResetTiles();
    icetAddTile(0, 0, ctx.width, ctx.height, ctx.display_rank);
    icetSetColorFormat(ICET_IMAGE_COLOR_RGBA_FLOAT);
    icetSetDepthFormat(ICET_IMAGE_DEPTH_NONE);
    icetCompositeMode(ICET_COMPOSITE_MODE_BLEND);
    icetEnable(ICET_ORDERED_COMPOSITE);
    icetCompositeOrder(ctx.order.data());
    icetStrategy(strategy_);
    icetSingleImageStrategy(single_);
    const Rect& r = mine.rect();
    // IceT wants a viewport even for an empty image; a 0×0 one at the origin means "nothing".
    const IceTInt viewport[4] = {r.x0, r.y0, r.width(), r.height()};
    const IceTDouble identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    const IceTFloat background[4] = {0, 0, 0, 0};
    IceTImage result = icetCompositeImage(buffer_.data(), nullptr, viewport, identity, identity, background);
    IceTInt sent = 0;
    icetGetIntegerv(ICET_BYTES_SENT, &sent);
    stats.bytes_sent += sent;
    prepared_ = nullptr;
    if (ctx.rank() != ctx.display_rank) return image::Image();
    if (icetImageIsNull(result)) throw Error(cat(name_, ": IceT returned no image on the display rank"));
    image::Image out(ctx.width, ctx.height, Rect{0, 0, ctx.width, ctx.height}, image::Image::Uninitialised{});
    icetImageCopyColorf(result, out.floats().data(), ICET_IMAGE_COLOR_RGBA_FLOAT);
    image::blend_background(out.floats().data(), out.pixel_count(), ctx.background, ctx.threads);
    return out;
  }

 private:
  void use_context(const Context& ctx) {
    if (!context_ || communicator_mpi_ != ctx.comm->raw()) {
      if (context_) icetDestroyContext(context_);
      if (communicator_) icetDestroyMPICommunicator(communicator_);
      communicator_ = icetCreateMPICommunicator(ctx.comm->raw());
      context_ = icetCreateContext(communicator_);
      communicator_mpi_ = ctx.comm->raw();
      icetDiagnostics(ICET_DIAG_ERRORS | ICET_DIAG_ALL_NODES);
    }
    icetSetContext(context_);
  }

  std::string name_;
  IceTEnum strategy_, single_;
  IceTCommunicator communicator_ = nullptr;
  IceTContext context_ = nullptr;
  MPI_Comm communicator_mpi_ = MPI_COMM_NULL;
  AlignedBuffer<float> buffer_;
  Rect previous_;
  const image::Image* prepared_ = nullptr;
};

struct Strategy {
  const char* name;
  IceTEnum strategy, single;
  const char* description;
};

const Strategy kStrategies[] = {
    {"icet:sequential-automatic", ICET_STRATEGY_SEQUENTIAL, ICET_SINGLE_IMAGE_STRATEGY_AUTOMATIC, "IceT sequential, single-image strategy chosen by IceT (radix-kr here)"},
    {"icet:sequential-bswap", ICET_STRATEGY_SEQUENTIAL, ICET_SINGLE_IMAGE_STRATEGY_BSWAP, "IceT sequential with binary swap"},
    {"icet:sequential-tree", ICET_STRATEGY_SEQUENTIAL, ICET_SINGLE_IMAGE_STRATEGY_TREE, "IceT sequential with binary tree"},
    {"icet:sequential-radixk", ICET_STRATEGY_SEQUENTIAL, ICET_SINGLE_IMAGE_STRATEGY_RADIXK, "IceT sequential with radix-k"},
    {"icet:sequential-radixkr", ICET_STRATEGY_SEQUENTIAL, ICET_SINGLE_IMAGE_STRATEGY_RADIXKR, "IceT sequential with radix-kr"},
    {"icet:sequential-bswap-folding", ICET_STRATEGY_SEQUENTIAL, ICET_SINGLE_IMAGE_STRATEGY_BSWAP_FOLDING, "IceT sequential with folded binary swap"},
    {"icet:direct", ICET_STRATEGY_DIRECT, ICET_SINGLE_IMAGE_STRATEGY_AUTOMATIC, "IceT direct send"},
    {"icet:reduce", ICET_STRATEGY_REDUCE, ICET_SINGLE_IMAGE_STRATEGY_AUTOMATIC, "IceT reduce"},
    {"icet:split", ICET_STRATEGY_SPLIT, ICET_SINGLE_IMAGE_STRATEGY_AUTOMATIC, "IceT split (unordered: refused for volumes)"},
    {"icet:vtree", ICET_STRATEGY_VTREE, ICET_SINGLE_IMAGE_STRATEGY_AUTOMATIC, "IceT virtual trees (unordered: refused for volumes)"},
};

}  // namespace

void add_icet_compositors(std::vector<CompositorInfo>& list) {
  for (const Strategy& s : kStrategies) {
    const bool ordered = s.strategy != ICET_STRATEGY_SPLIT && s.strategy != ICET_STRATEGY_VTREE;
    list.push_back({.name = s.name, .description = s.description, .source = "icet_compositor.cpp (IceT 2.2 from ParaView 5.11)",
                    .make = [s] { return std::make_unique<IceTCompositor>(s.name, s.strategy, s.single); },
                    .ordered = ordered, .uses_wire = false});
  }
}

}  // namespace scrim::composite
