// DSRB and dsrb-tod equal the serial front-to-back reference (≤ 1e-5) on the number of ranks
// this program runs on (the scheduler included in P): random visibility orders, empty ranks,
// chains shorter than r, r ∈ {1, 2, 4, 16, 32}, both scheduler placements, and rendering
// overlapped the way scrim render does it — the context from expected rects, start() before
// rendering, progress() while ranks render for random times, and compose() with rendered
// images that cover less than expected (sometimes nothing) — under every kind of delay, for
// several seeds. Every run has a deadline: a lost region or a deadlock fails instead of hanging.
#include <gtest/gtest.h>

#include <chrono>
#include <random>
#include <thread>

#include "partial_images.hpp"
#include "scrim/base/error.hpp"
#include "scrim/comm/request.hpp"

namespace scrim {
namespace {

using image::Image;
using testing::kScenarios;
using testing::Scenario;

// Every rank's delay (ms) in one run: none, uniform, or a few slow ranks.
std::vector<double> delays(const std::string& kind, int P, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<double> d(static_cast<std::size_t>(P), 0.0);
  for (int r = 0; r < P; ++r) {
    if (kind == "uniform") d[static_cast<std::size_t>(r)] = std::uniform_real_distribution<double>(0, 8)(rng);
    if (kind == "skewed") d[static_cast<std::size_t>(r)] = rng() % 4 == 0 ? 15.0 : 0.0;
  }
  return d;
}

// One overlapped frame; returns the largest error on the display rank (on every rank).
float overlapped_error(const std::string& name, const Scenario& s, const composite::Options& o, const std::string& delay,
                       unsigned seed, bool shrink) {
  comm::Communicator world = comm::Communicator::world();
  const int P = world.size(), me = world.rank();
  std::unique_ptr<composite::Compositor> c = composite::make_compositor(name);
  std::vector<Image> expected = testing::make_images(s, P);
  const int reserved = c->reserved_rank(P, o);
  if (reserved >= 0) expected[static_cast<std::size_t>(reserved)] = Image(s.width, s.height, Rect{});
  // What each rank "rendered": its expected image, cut to fewer rows (or none) for some ranks —
  // as a transfer function that hides part of a brick does.
  std::mt19937 rng(seed * 31u + 7u);
  std::vector<Image> rendered;
  for (const Image& e : expected) {
    Rect r = e.rect();
    const unsigned pick = rng() % 4;
    if (shrink && !r.empty() && pick == 0) r = Rect{};
    if (shrink && !r.empty() && pick == 1) r.y1 = r.y0 + std::max(1, r.height() / 2);
    Image im(s.width, s.height, r);
    for (int y = r.y0; y < r.y1; ++y) std::copy_n(e.row(y), 4 * r.width(), im.row(y));
    rendered.push_back(std::move(im));
  }
  const std::vector<int> order = testing::make_order(s, P);
  const int display = s.display < 0 ? P - 1 : s.display;
  composite::Context ctx = composite::make_context(world, order, expected[static_cast<std::size_t>(me)].rect(), s.width,
                                                   s.height, s.background, display, o, 1);
  c->validate(ctx);
  composite::Stats stats;
  const std::vector<double> wait = delays(delay, P, seed);
  world.barrier();
  c->start(ctx, stats);
  const auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(static_cast<int64_t>(1000 * wait[static_cast<std::size_t>(me)]));
  while (std::chrono::steady_clock::now() < until) {
    c->progress();
    std::this_thread::sleep_for(std::chrono::microseconds(50));
  }
  Image result = c->compose(rendered[static_cast<std::size_t>(me)], ctx, stats);
  float error = 0;
  if (me == display) {
    std::vector<Image> in_order;
    for (int r : order) in_order.push_back(rendered[static_cast<std::size_t>(r)]);
    error = image::max_abs_difference(result, composite::serial_reference(in_order, s.background));
  } else {
    EXPECT_TRUE(result.rect().empty());
  }
  return static_cast<float>(world.max(error));
}

TEST(Dsrb, EqualsTheSerialReferenceForEveryRegionCountAndSchedulerPlacement) {
  for (const char* name : {"dsrb", "dsrb-tod"})
    for (composite::DsrbScheduler scheduler : {composite::DsrbScheduler::dedicated, composite::DsrbScheduler::colocated})
      for (int r : {1, 2, 4, 16, 32})
        for (const Scenario& s : {kScenarios[0], kScenarios[1], kScenarios[3], kScenarios[5]}) {
          composite::Options o;
          o.dsrb.regions = r;
          o.dsrb.scheduler = scheduler;
          o.dsrb.group = 3;
          std::unique_ptr<composite::Compositor> c = composite::make_compositor(name);
          EXPECT_LE(testing::compose_error(*c, s, o, comm::Communicator::world()), 1e-5f)
              << name << " " << composite::name_of(scheduler) << " r=" << r << " on " << s.name;
        }
}

TEST(Dsrb, OverlappedWithRenderingUnderEveryDelayModel) {
  for (const char* name : {"dsrb", "dsrb-tod"})
    for (composite::DsrbScheduler scheduler : {composite::DsrbScheduler::dedicated, composite::DsrbScheduler::colocated})
      for (const char* delay : {"none", "uniform", "skewed"})
        for (unsigned seed : {1u, 2u, 3u}) {
          composite::Options o;
          o.dsrb.scheduler = scheduler;
          o.dsrb.regions = seed == 3 ? 32 : 16;
          const Scenario& s = kScenarios[seed % 2 ? 0 : 1];
          EXPECT_LE(overlapped_error(name, s, o, delay, seed, true), 1e-5f)
              << name << " " << composite::name_of(scheduler) << " delay " << delay << " seed " << seed << " on " << s.name;
        }
}

TEST(Dsrb, KeepAlphaAndBackgrounds) {
  for (image::Rgba bg : {image::Rgba{0.2f, 0.3f, 0.4f, 1.0f}, image::Rgba{0.1f, 0.05f, 0.0f, 0.5f}, image::Rgba{0, 0, 0, 0}})
    for (bool keep : {false, true}) {
      Scenario s = kScenarios[0];
      s.background = bg;
      composite::Options o;
      o.keep_alpha = keep;
      o.dsrb.regions = 4;
      std::unique_ptr<composite::Compositor> c = composite::make_compositor("dsrb");
      EXPECT_LE(testing::compose_error(*c, s, o, comm::Communicator::world()), 1e-5f)
          << "background alpha " << bg.a << " keep-alpha " << keep;
    }
}

TEST(Dsrb, SeveralFramesInARowStayApart) {
  // The same compositor object, frame after frame, with no barrier between: messages of one
  // frame must never be taken for the next.
  comm::Communicator world = comm::Communicator::world();
  for (const char* name : {"dsrb", "dsrb-tod"}) {
    composite::Options o;
    o.dsrb.scheduler = composite::DsrbScheduler::colocated;
    std::unique_ptr<composite::Compositor> c = composite::make_compositor(name);
    const Scenario& s = kScenarios[0];
    std::vector<Image> images = testing::make_images(s, world.size());
    composite::Context ctx = composite::make_context(world, testing::make_order(s, world.size()),
                                                     images[static_cast<std::size_t>(world.rank())].rect(), s.width, s.height,
                                                     s.background, 0, o, 1);
    std::vector<Image> in_order;
    for (int r : ctx.order) in_order.push_back(images[static_cast<std::size_t>(r)]);
    const Image reference = composite::serial_reference(in_order, s.background);
    for (int frame = 0; frame < 6; ++frame) {
      composite::Stats stats;
      Image out = c->compose(images[static_cast<std::size_t>(world.rank())], ctx, stats);
      const float error = world.rank() == 0 ? image::max_abs_difference(out, reference) : 0.0f;
      EXPECT_LE(world.max(error), 1e-5f) << name << " frame " << frame;
    }
  }
}

// Values that are wrong whatever the frame are refused on every rank by make_context
// (Options::check, the command line's one check); what depends on the frame, by validate().
TEST(Dsrb, BadParametersFailOnEveryRankBeforeAnythingIsSent) {
  comm::Communicator world = comm::Communicator::world();
  std::vector<int> order(static_cast<std::size_t>(world.size()));
  for (int i = 0; i < world.size(); ++i) order[static_cast<std::size_t>(i)] = i;
  auto message = [&](composite::Options o, Rect rect) -> std::string {
    composite::Context ctx = composite::make_context(world, order, rect, 8, 8, {}, 0, o, 1);
    try {
      composite::make_compositor("dsrb")->validate(ctx);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  };
  auto refused = [&](composite::Options o) -> std::string {
    try {
      composite::make_context(world, order, {}, 8, 8, {}, 0, o, 1);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  };
  composite::Options regions;
  regions.dsrb.regions = 0;
  EXPECT_NE(refused(regions).find("--regions 0"), std::string::npos);
  composite::Options group;
  group.dsrb.group = 1;
  EXPECT_NE(refused(group).find("--group 1"), std::string::npos);
  if (world.size() > 1) {  // the dedicated scheduler's rank holds an image
    EXPECT_NE(message({}, Rect{0, 0, 8, 8}).find("must hold no image"), std::string::npos);
  }
}

}  // namespace
}  // namespace scrim
