#include "compositing.hpp"

#include <cstdlib>
#include <cstring>
#include <functional>

#include "parts.hpp"
#include "radix_composite.hpp"
#include "diagnostics.hpp"
#include "pixels.hpp"
#include "scrim/base/error.hpp"
#include "scrim/comm/collective_error.hpp"
#include "timing.hpp"

namespace scrim::icet {

namespace {

// scrim's defaults, but for two: DSRB's scheduler by default sets a rank aside that renders
// nothing, and under an application every rank renders, so it schedules on a compositing rank
// (as `auto` runs it); and TOD-Tree's node window is off, because the image is made here from
// IceT's buffer inside the application's compositing time, so its copy into the window would be
// in the frame (BENCHMARKS.md, issue 40). The one place that knows of an option.
composite::Options options_for(const std::string& name) {
  composite::Options o;
  if (name == "dsrb" || name == "dsrb-tod") o.dsrb.scheduler = composite::DsrbScheduler::colocated;
  o.tod.node_window = false;
  return o;
}

std::string usable_compositors() {
  std::string names;
  for (const composite::CompositorInfo& c : composite::registry())
    if (c.ordered) names += (names.empty() ? "" : ", ") + c.name;
  return names;
}

std::string check_name(const std::string& name) {
  for (const composite::CompositorInfo& c : composite::registry())
    if (c.name == name) {
      if (c.ordered) return "";
      return cat("scrim: error: ", kCompositorVariable, "=", name, " cannot composite in visibility order; set it to ",
                 "tod-tree, dsrb, radix-k or auto");
    }
  return cat("scrim: error: ", kCompositorVariable, "=", name, " is not one of scrim's compositors; set it to tod-tree, ",
             "dsrb, radix-k or auto (the default), or one of ", usable_compositors());
}

Viewport tile_of(const State& s, int tile) {
  const std::vector<IceTInt> v = s.integers(ICET_TILE_VIEWPORTS);
  const auto i = static_cast<std::size_t>(4 * tile);
  return {v[i], v[i + 1], v[i + 2], v[i + 3]};
}

std::vector<int> composite_order(const State& s) {
  if (s.enabled(ICET_ORDERED_COMPOSITE)) {
    const std::vector<IceTInt> o = s.integers(ICET_COMPOSITE_ORDER);
    return {o.begin(), o.end()};
  }
  std::vector<int> o(static_cast<std::size_t>(s.integer(ICET_NUM_PROCESSES)));
  for (std::size_t i = 0; i < o.size(); ++i) o[i] = static_cast<int>(i);
  return o;
}

int display_of(const State& s, int tile) { return s.integers(ICET_DISPLAY_NODES)[static_cast<std::size_t>(tile)]; }

Rect rect_of(const Viewport& v) { return v[2] > 0 && v[3] > 0 ? Rect{v[0], v[1], v[0] + v[2], v[1] + v[3]} : Rect{}; }

IceTEnum result_depth_format(const State& s) {
  const auto color = static_cast<IceTEnum>(s.integer(ICET_COLOR_FORMAT));
  if (s.enabled(ICET_COMPOSITE_ONE_BUFFER) && color != ICET_IMAGE_COLOR_NONE) return ICET_IMAGE_DEPTH_NONE;
  return static_cast<IceTEnum>(s.integer(ICET_DEPTH_FORMAT));
}

// Whether the true background goes under the blended image. IceT 2.2's sequential and reduce
// strategies put it there whether or not ICET_CORRECT_COLORED_BACKGROUND is on (the decompression
// their collection uses falls through to the correcting one); the others only when it is on.
bool background_under(const State& s) {
  if (s.boolean(ICET_NEED_BACKGROUND_CORRECTION)) return true;
  const auto strategy = static_cast<IceTEnum>(s.integer(ICET_STRATEGY));
  return strategy == ICET_STRATEGY_SEQUENTIAL || (strategy == ICET_STRATEGY_REDUCE && s.enabled(ICET_COLLECT_IMAGES));
}

void add_to(State& s, IceTEnum timer, double seconds) { s.set_double(timer, s.real(timer) + seconds); }

}  // namespace

Compositing::Compositing(MPI_Comm comm, const State&) : blend_comm_(comm::Communicator::local()) {
  if (comm == MPI_COMM_NULL)
    throw IceTFailure(ICET_INVALID_VALUE,
                      "scrim: error: scrim's IceT composites over MPI; make the context's communicator with "
                      "icetCreateMPICommunicator");
  MPI_Comm blend = MPI_COMM_NULL;
  MPI_Comm_dup(comm, &blend);
  MPI_Comm_dup(comm, &radix_comm_);
  blend_comm_ = comm::Communicator(blend);
  const char* named = std::getenv(kCompositorVariable);
  name_ = named && *named ? named : kDefaultCompositor;
  problem_ = check_name(name_);
  // Every rank must run the same compositor, or they would wait for each other's messages forever.
  const std::vector<std::size_t> all = blend_comm_.allgather(std::hash<std::string>{}(name_));
  for (std::size_t r = 0; r < all.size(); ++r)
    if (all[r] != all[0] && problem_.empty())
      problem_ = cat("scrim: error: ", kCompositorVariable, " differs between ranks (rank ", r,
                     " names another compositor than rank 0); set it alike on every rank");
}

Compositing::~Compositing() {
  started_.reset();
  compositor_.reset();  // it may still complete a reduction on the communicator (auto)
  MPI_Comm blend = blend_comm_.raw();
  int finalised = 0;
  MPI_Finalized(&finalised);
  if (finalised) return;  // the application ended MPI first; nothing can be freed any more
  if (blend != MPI_COMM_NULL) MPI_Comm_free(&blend);
  if (radix_comm_ != MPI_COMM_NULL) MPI_Comm_free(&radix_comm_);
}

composite::Compositor& Compositing::compositor() {
  if (!compositor_) compositor_ = composite::make_compositor(name_);
  return *compositor_;
}

void Compositing::before_render(const State& s, int tile, const Viewport& expected) {
  started_.reset();
  started_tile_ = -1;
  if (static_cast<IceTEnum>(s.integer(ICET_COMPOSITE_MODE)) != ICET_COMPOSITE_MODE_BLEND || blends_bytes(s)) return;
  composite::Compositor& c = compositor();
  if (!c.overlaps_rendering()) return;
  const Viewport t = tile_of(s, tile);
  auto ctx = std::make_unique<composite::Context>(composite::make_context(
      blend_comm_, composite_order(s), rect_of(expected), t[2], t[3], image::Rgba{}, display_of(s, tile),
      options_for(name_), 0));
  c.validate(*ctx);
  stats_ = composite::Stats{};  // start() and compose() report into the same record
  try {
    c.start(*ctx, stats_);
  } catch (const std::exception& e) {
    comm::abort_job(blend_comm_, cat("scrim's IceT: ", name_, " failed to start: ", e.what()));
  }
  started_ = std::move(ctx);
  started_tile_ = tile;
}

bool Compositing::blends_bytes(const State& s) const {
  return static_cast<IceTEnum>(s.integer(ICET_COLOR_FORMAT)) == ICET_IMAGE_COLOR_RGBA_UBYTE &&
         (name_ == "auto" || name_ == "radix-k");
}

const ImageBuffer* Compositing::composite(State& s, int tile, const TilePart& mine, double render_seconds,
                                          double render_end) {
  if (static_cast<IceTEnum>(s.integer(ICET_COMPOSITE_MODE)) != ICET_COMPOSITE_MODE_BLEND) return depth(s, tile, mine);
  if (blends_bytes(s)) return blend_bytes(s, tile, mine);
  return blend(s, tile, mine, render_seconds, render_end);
}

const ImageBuffer* Compositing::blend_bytes(State& s, int tile, const TilePart& mine) {
  const Viewport t = tile_of(s, tile);
  const double t0 = wall_seconds();
  Part part = ubyte_part(mine, pool_);
  add_to(s, ICET_COMPRESS_TIME, wall_seconds() - t0);
  const int display = display_of(s, tile);
  RadixStats stats;
  std::vector<Part> strips;
  const bool displays = blend_comm_.rank() == display;
  const TileOut out = displays ? ubyte_tile(result_, t[2], t[3], result_depth_format(s)) : TileOut{};
  try {
    strips = radix_composite(radix_comm_, composite_order(s), std::move(part), t[3], display, over_ubyte(), pool_, stats, out);
  } catch (const std::exception& e) {
    comm::abort_job(blend_comm_, cat("scrim's IceT: 8-bit compositing failed: ", e.what()));
  }
  add_to(s, ICET_BLEND_TIME, stats.merge_seconds);
  s.set_int(ICET_BYTES_SENT, s.integer(ICET_BYTES_SENT) + static_cast<IceTInt>(stats.bytes_sent));
  const double t1 = wall_seconds();
  if (displays) {
    const std::vector<IceTFloat> background = s.floats(ICET_TRUE_BACKGROUND_COLOR);
    finish_ubyte_tile(strips, result_, background_under(s) ? background.data() : nullptr);
  }
  for (Part& p : strips) pool_.give(std::move(p.pixels));
  add_to(s, ICET_COLLECT_TIME, stats.collect_seconds + wall_seconds() - t1);
  return displays ? &result_ : nullptr;
}

const ImageBuffer* Compositing::blend(State& s, int tile, const TilePart& mine, double render_seconds, double render_end) {
  const auto format = static_cast<IceTEnum>(s.integer(ICET_COLOR_FORMAT));
  if (format == ICET_IMAGE_COLOR_NONE)
    throw IceTFailure(ICET_INVALID_OPERATION, "Blending needs colour: the color format is ICET_IMAGE_COLOR_NONE.");
  if (format == ICET_IMAGE_COLOR_RGB_FLOAT)
    throw IceTFailure(ICET_INVALID_OPERATION,
                      "scrim: error: scrim's IceT does not blend ICET_IMAGE_COLOR_RGB_FLOAT images (they have no alpha; "
                      "IceT keeps the front one); use ICET_IMAGE_COLOR_RGBA_FLOAT");
  const Viewport t = tile_of(s, tile);
  const bool started = started_ && started_tile_ == tile;
  composite::Compositor& c = compositor();

  const double t0 = wall_seconds();
  const std::optional<Rect> fixed = started ? std::optional<Rect>(started_->rects[static_cast<std::size_t>(blend_comm_.rank())])
                                            : std::nullopt;
  const image::Image image = to_scrim_image(mine, format, t[2], t[3], fixed);
  add_to(s, ICET_COMPRESS_TIME, wall_seconds() - t0);

  // A compositor that started before rendering composites in the context it started with.
  composite::Context fresh;
  if (!started) {
    fresh = composite::make_context(blend_comm_, composite_order(s), image.rect(), t[2], t[3], image::Rgba{},
                                    display_of(s, tile), options_for(name_), 0);
    stats_ = composite::Stats{};
  }
  composite::Context& ctx = started ? *started_ : fresh;
  ctx.render_seconds = render_seconds;
  ctx.render_end = render_end;
  image::Image out;
  try {
    if (!started) {
      c.validate(ctx);
      c.prepare(image, ctx);
    }
    out = c.compose(image, ctx, stats_);
  } catch (const std::exception& e) {
    // Other ranks may be waiting for this one's messages: end the job rather than hang it.
    comm::abort_job(blend_comm_, cat("scrim's IceT: compositing with ", name_, " failed: ", e.what()));
  }
  started_.reset();
  add_to(s, ICET_BLEND_TIME, stats_.blend_seconds);
  s.set_int(ICET_BYTES_SENT, s.integer(ICET_BYTES_SENT) + static_cast<IceTInt>(stats_.bytes_sent));
  if (blend_comm_.rank() != display_of(s, tile)) return nullptr;

  const double t1 = wall_seconds();
  const std::vector<IceTFloat> background = s.floats(ICET_TRUE_BACKGROUND_COLOR);
  from_scrim_image(out, result_, format, result_depth_format(s), background_under(s) ? background.data() : nullptr);
  add_to(s, ICET_COMPRESS_TIME, wall_seconds() - t1);
  return &result_;
}

const ImageBuffer* Compositing::depth(State& s, int tile, const TilePart& mine) {
  const auto color = static_cast<IceTEnum>(s.integer(ICET_COLOR_FORMAT));
  if (static_cast<IceTEnum>(s.integer(ICET_DEPTH_FORMAT)) != ICET_IMAGE_DEPTH_FLOAT)
    throw IceTFailure(ICET_INVALID_OPERATION, "Cannot use Z buffer compositing operation with no Z buffer.");
  const Viewport t = tile_of(s, tile);
  const std::size_t cb = color_bytes(color);

  const double t0 = wall_seconds();
  Part part = depth_part(mine, cb, pool_);
  add_to(s, ICET_COMPRESS_TIME, wall_seconds() - t0);

  const int display = display_of(s, tile);
  RadixStats stats;
  std::vector<Part> strips;
  try {
    strips = radix_composite(radix_comm_, composite_order(s), std::move(part), t[3], display, closest_depth(cb), pool_, stats);
  } catch (const std::exception& e) {
    comm::abort_job(blend_comm_, cat("scrim's IceT: z-buffer compositing failed: ", e.what()));
  }
  add_to(s, ICET_BLEND_TIME, stats.merge_seconds);
  s.set_int(ICET_BYTES_SENT, s.integer(ICET_BYTES_SENT) + static_cast<IceTInt>(stats.bytes_sent));
  if (blend_comm_.rank() != display) {
    add_to(s, ICET_COLLECT_TIME, stats.collect_seconds);
    return nullptr;
  }

  const double t1 = wall_seconds();
  result_.reshape(color, result_depth_format(s), t[2], t[3]);
  // The background as one pixel of the colour format.
  std::vector<std::byte> background(cb);
  if (color == ICET_IMAGE_COLOR_RGBA_UBYTE) {
    const IceTInt word = s.integer(ICET_BACKGROUND_COLOR_WORD);
    std::memcpy(background.data(), &word, 4);
  } else if (cb) {
    const std::vector<IceTFloat> bg = s.floats(ICET_BACKGROUND_COLOR);
    std::memcpy(background.data(), bg.data(), cb);
  }
  depth_tile_to_image(strips, cb, background, result_);
  for (Part& p : strips) pool_.give(std::move(p.pixels));
  add_to(s, ICET_COLLECT_TIME, stats.collect_seconds + wall_seconds() - t1);
  return &result_;
}

}  // namespace scrim::icet
