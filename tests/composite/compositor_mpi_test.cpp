// Every registered compositor equals the serial front-to-back reference (max abs error ≤ 1e-5) on
// the same partial images, for the number of ranks this program runs on: random active rects,
// empty ranks, single-pixel rects, images that do not overlap, odd image sizes, random
// visibility orders that are not rank order, a display rank other than 0, and a non-black
// background; radix-k also with every factorisation of P it accepts.
#include <gtest/gtest.h>

#include <random>

#include "scrim/base/error.hpp"
#include "scrim/comm/schedule.hpp"
#include "scrim/composite/compositor.hpp"

namespace scrim {
namespace {

using image::Image;

struct Scenario {
  const char* name;
  int width, height;
  unsigned seed;
  enum Rects { Random, SomeEmpty, SinglePixels, Disjoint, Full } rects;
  bool shuffle_order;
  int display;  // −1: the last rank
  image::Rgba background;
};

// Partial images of every rank, made the same way on every rank from the seed.
std::vector<Image> make_images(const Scenario& s, int P) {
  std::mt19937 rng(s.seed * 7919u + static_cast<unsigned>(P));
  std::uniform_real_distribution<float> u(0, 1);
  std::vector<Image> images;
  for (int r = 0; r < P; ++r) {
    Rect rect;
    switch (s.rects) {
      case Scenario::Random: {
        int x0 = static_cast<int>(u(rng) * s.width), y0 = static_cast<int>(u(rng) * s.height);
        rect = {x0, y0, x0 + 1 + static_cast<int>(u(rng) * (s.width - x0)), y0 + 1 + static_cast<int>(u(rng) * (s.height - y0))};
        rect = intersect(rect, Rect{0, 0, s.width, s.height});
        break;
      }
      case Scenario::SomeEmpty:
        rect = r % 3 == 1 ? Rect{} : Rect{r % 5, r % 7, s.width - r % 4, s.height - r % 3};
        break;
      case Scenario::SinglePixels: {
        int x = static_cast<int>(u(rng) * s.width) % s.width, y = static_cast<int>(u(rng) * s.height) % s.height;
        rect = {x, y, x + 1, y + 1};
        break;
      }
      case Scenario::Disjoint: {  // a column each: nothing overlaps
        int w = std::max(1, s.width / P);
        rect = intersect(Rect{r * w, 0, (r + 1) * w, s.height}, Rect{0, 0, s.width, s.height});
        break;
      }
      case Scenario::Full:
        rect = {0, 0, s.width, s.height};
        break;
    }
    Image im(s.width, s.height, rect);
    for (int y = im.rect().y0; y < im.rect().y1; ++y)
      for (int x = 0; x < im.rect().width(); ++x) {
        float* p = im.row(y) + 4 * x;
        float a = u(rng) * 0.6f;
        p[0] = a * u(rng);
        p[1] = a * u(rng);
        p[2] = a * u(rng);
        p[3] = a;
      }
    images.push_back(std::move(im));
  }
  return images;
}

std::vector<int> make_order(const Scenario& s, int P) {
  std::vector<int> order(static_cast<std::size_t>(P));
  for (int i = 0; i < P; ++i) order[static_cast<std::size_t>(i)] = i;
  if (s.shuffle_order) std::shuffle(order.begin(), order.end(), std::mt19937(s.seed + 1));
  return order;
}

const Scenario kScenarios[] = {
    {"random_rects_shuffled", 257, 131, 1, Scenario::Random, true, 0, {0.2f, 0.3f, 0.4f, 1.0f}},
    {"some_empty_ranks", 64, 48, 2, Scenario::SomeEmpty, true, -1, {0, 0, 0, 0}},
    {"single_pixels", 37, 29, 3, Scenario::SinglePixels, true, 0, {1.0f, 0.5f, 0.25f, 1.0f}},
    {"disjoint", 91, 17, 4, Scenario::Disjoint, false, -1, {0, 0, 0, 0}},
    {"dense_rank_order", 50, 40, 5, Scenario::Full, false, 0, {0.1f, 0.1f, 0.1f, 1.0f}},
    {"dense_shuffled_display_last", 33, 70, 6, Scenario::Full, true, -1, {0, 0, 0, 0}},
};

float compose_error(composite::Compositor& c, const Scenario& s, const composite::Options& options,
                    const comm::Communicator& world) {
  const int P = world.size(), me = world.rank();
  std::vector<Image> images = make_images(s, P);
  std::vector<int> order = make_order(s, P);
  const int display = s.display < 0 ? P - 1 : s.display;
  composite::Context ctx = composite::make_context(world, order, images[static_cast<std::size_t>(me)].rect(), s.width,
                                                   s.height, s.background, display, options, 1);
  c.validate(ctx);
  composite::Stats stats;
  c.prepare(images[static_cast<std::size_t>(me)], ctx);
  Image result = c.compose(images[static_cast<std::size_t>(me)], ctx, stats);
  float error = 0;
  if (me == display) {
    std::vector<Image> in_order;
    for (int r : order) in_order.push_back(images[static_cast<std::size_t>(r)]);
    Image reference = composite::serial_reference(in_order, s.background);
    EXPECT_EQ(result.rect(), result.full_rect());
    error = result.rect() == result.full_rect() ? image::max_abs_difference(result, reference) : 1.0f;
  } else {
    EXPECT_TRUE(result.rect().empty()) << "only the display rank gets the image";
  }
  return static_cast<float>(world.max(error));
}

TEST(Compositors, EqualTheSerialReference) {
  comm::Communicator world = comm::Communicator::world();
  for (const composite::CompositorInfo& info : composite::registry()) {
    if (!info.ordered) continue;  // refused for volumes: see the next test
    for (const Scenario& s : kScenarios) {
      std::unique_ptr<composite::Compositor> c = info.make();
      float error = compose_error(*c, s, {}, world);
      EXPECT_LE(error, 1e-5f) << info.name << " on " << s.name << " with " << world.size() << " ranks";
    }
  }
}

TEST(Compositors, UnorderedOnesAreRefusedBeforeAnyImageIsSent) {
  comm::Communicator world = comm::Communicator::world();
  std::vector<int> order(static_cast<std::size_t>(world.size()));
  for (int i = 0; i < world.size(); ++i) order[static_cast<std::size_t>(i)] = i;
  composite::Context ctx = composite::make_context(world, order, Rect{0, 0, 8, 8}, 8, 8, {}, 0, {}, 1);
  for (const composite::CompositorInfo& info : composite::registry()) {
    if (info.ordered) continue;
    try {
      info.make()->validate(ctx);
      ADD_FAILURE() << info.name << " was not refused";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("does not support ordered compositing"), std::string::npos) << e.what();
    }
  }
}

TEST(Compositors, IceTIsThereWhenBuiltWithIt) {
#ifdef SCRIM_HAVE_ICET
  int icet = 0;
  for (const composite::CompositorInfo& info : composite::registry()) icet += info.name.rfind("icet:", 0) == 0;
  EXPECT_EQ(icet, 10);
#else
  GTEST_SKIP() << "built without IceT (SCRIM_WITH_ICET=OFF)";
#endif
}

// Every ordered factorisation of n into factors ≥ 2 (n = 1: the empty one).
void factorisations(int n, std::vector<int>& prefix, std::vector<std::vector<int>>& out) {
  if (n == 1) {
    out.push_back(prefix);
    return;
  }
  for (int k = 2; k <= n; ++k)
    if (n % k == 0) {
      prefix.push_back(k);
      factorisations(n / k, prefix, out);
      prefix.pop_back();
    }
}

TEST(RadixK, EveryFactorisationEqualsTheSerialReference) {
  comm::Communicator world = comm::Communicator::world();
  std::vector<std::vector<int>> all;
  std::vector<int> prefix;
  factorisations(world.size(), prefix, all);
  for (const std::vector<int>& factors : all) {
    if (factors.empty()) continue;
    composite::Options options;
    options.radix = factors;
    std::unique_ptr<composite::Compositor> c = composite::make_compositor("radix-k");
    float error = compose_error(*c, kScenarios[0], options, world);
    EXPECT_LE(error, 1e-5f) << comm::RadixSchedule(world.size(), factors).describe();
  }
}

TEST(RadixK, FactorsThatDoNotMultiplyToPAreRefusedOnEveryRank) {
  comm::Communicator world = comm::Communicator::world();
  composite::Options options;
  options.radix = {world.size() + 1};
  std::unique_ptr<composite::Compositor> c = composite::make_compositor("radix-k");
  std::vector<int> order(static_cast<std::size_t>(world.size()));
  for (int i = 0; i < world.size(); ++i) order[static_cast<std::size_t>(i)] = i;
  composite::Context ctx = composite::make_context(world, order, Rect{0, 0, 8, 8}, 8, 8, {}, 0, options, 1);
  try {
    c->validate(ctx);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("multiplies to"), std::string::npos) << e.what();
  }
}

TEST(Context, DisagreeingImageSizesFailOnEveryRankWithTheMessage) {
  comm::Communicator world = comm::Communicator::world();
  std::vector<int> order(static_cast<std::size_t>(world.size()));
  for (int i = 0; i < world.size(); ++i) order[static_cast<std::size_t>(i)] = i;
  // Rank 1 (or, alone, rank 0 with an impossible rect) gets different inputs.
  const bool odd_one = world.size() > 1 ? world.rank() == 1 : true;
  const int size = odd_one && world.size() > 1 ? 64 : 32;
  const Rect rect = odd_one && world.size() == 1 ? Rect{0, 0, 40, 40} : Rect{0, 0, 4, 4};
  try {
    composite::make_context(world, order, rect, size, size, {}, 0, {}, 1);
    ADD_FAILURE() << "no error on rank " << world.rank();
  } catch (const Error& e) {
    const std::string expected = world.size() > 1 ? "rank 1: this rank composites a 64x64 image but rank 0 a 32x32"
                                                  : "lies outside the 32x32 image";
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace scrim
