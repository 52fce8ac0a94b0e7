// Several partial images per rank (composite::compose_fragments): every ordered compositor gives
// the serial front-to-back reference of all fragments in the global order (max abs error ≤ 1e-5),
// where each rank's fragments are contiguous in the order (one pass) and where they are not
// (several passes), with a rank that has none, a non-black background and random rects, pass by
// pass and in one round of direct send over the fragments (dense and sparse on the wire), which
// also equals the passes' image; automatic takes direct send exactly where the passes exceed
// kPassesKept; and fragment_passes cuts the order into the fewest passes in which no rank appears
// twice.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "scrim/base/error.hpp"
#include "scrim/base/strings.hpp"
#include "scrim/composite/compositor.hpp"
#include "scrim/composite/fragments.hpp"

namespace scrim {
namespace {

using image::Image;

TEST(FragmentPasses, MergeRunsAndCutWhereARankWouldAppearTwice) {
  using V = std::vector<std::vector<int>>;
  EXPECT_EQ(composite::fragment_passes({}), V{{}});
  EXPECT_EQ(composite::fragment_passes({0, 0, 1, 1, 2}), (V{{0, 1, 2}}));
  EXPECT_EQ(composite::fragment_passes({0, 1, 0}), (V{{0, 1}, {0}}));
  EXPECT_EQ(composite::fragment_passes({2, 0, 0, 1, 0, 0, 2, 1}), (V{{2, 0, 1}, {0, 2, 1}}));
}

// A random image with rect inside w × h (sometimes empty), the same on every rank for one seed.
Image random_fragment(std::mt19937& rng, int w, int h) {
  std::uniform_real_distribution<float> u(0, 1);
  Rect rect;
  if (u(rng) > 0.1f) {
    const int x0 = static_cast<int>(u(rng) * (w - 1)), y0 = static_cast<int>(u(rng) * (h - 1));
    rect = {x0, y0, x0 + 1 + static_cast<int>(u(rng) * (w - x0 - 1)), y0 + 1 + static_cast<int>(u(rng) * (h - y0 - 1))};
  }
  Image im(w, h, rect);
  for (float* p = im.floats().data(); p < im.floats().data() + im.floats().size(); p += 4) {
    if (u(rng) < 0.4f) continue;  // transparent: runs for the sparse encoding
    const float a = 0.05f + 0.6f * u(rng);
    p[0] = a * u(rng), p[1] = a * u(rng), p[2] = a * u(rng), p[3] = a;
  }
  return im;
}

struct Case {
  std::vector<int> owners;          // every fragment's rank, front to back
  std::vector<Image> fragments;     // in the same order
};

// `contiguous`: each rank's fragments one run; otherwise shuffled. The last rank (P > 1) has none.
Case make_case(int P, unsigned seed, bool contiguous, int w, int h) {
  std::mt19937 rng(seed);
  Case c;
  const int holders = P > 1 ? P - 1 : 1;
  for (int r = 0; r < holders; ++r) {
    const int n = std::uniform_int_distribution<int>(1, 6)(rng);
    for (int i = 0; i < n; ++i) c.owners.push_back(r);
  }
  if (contiguous) {
    std::vector<int> ranks(static_cast<std::size_t>(holders));
    for (int r = 0; r < holders; ++r) ranks[static_cast<std::size_t>(r)] = r;
    std::shuffle(ranks.begin(), ranks.end(), rng);
    std::vector<int> owners;
    for (int r : ranks)
      for (int o : c.owners)
        if (o == r) owners.push_back(r);
    c.owners = owners;
  } else {
    std::shuffle(c.owners.begin(), c.owners.end(), rng);
  }
  for (std::size_t i = 0; i < c.owners.size(); ++i) c.fragments.push_back(random_fragment(rng, w, h));
  return c;
}

float max_error(const Image& out, const Image& reference) {
  float error = 0;
  for (std::size_t i = 0; i < out.floats().size(); ++i)
    error = std::max(error, std::fabs(out.floats()[i] - reference.floats()[i]));
  return error;
}

TEST(Fragments, EveryCompositorEqualsTheSerialReference) {
  comm::Communicator world = comm::Communicator::world();
  const int P = world.size(), me = world.rank();
  const int w = 37, h = 29;
  const image::Rgba background{0.2f, 0.3f, 0.1f, 1};
  int several_passes = 0;
  for (unsigned seed = 1; seed <= 3; ++seed)
    for (bool contiguous : {true, false}) {
      const Case c = make_case(P, seed * 31u + static_cast<unsigned>(P), contiguous, w, h);
      const Image reference = composite::serial_reference(c.fragments, background);
      std::vector<Image> mine;
      for (std::size_t i = 0; i < c.owners.size(); ++i)
        if (c.owners[i] == me) mine.push_back(c.fragments[i]);
      const int needed = static_cast<int>(composite::fragment_passes(c.owners).size());
      if (contiguous) {
        EXPECT_EQ(needed, 1);
      }
      if (needed > 1) ++several_passes;
      const std::string what = cat(contiguous ? "contiguous" : "not contiguous", ", seed ", seed, ", ", P, " ranks, ",
                                   needed, " passes");
      Image passes_image;  // radix-k's, pass by pass
      for (const composite::CompositorInfo& info : composite::registry()) {
        if (!info.ordered) continue;
        for (composite::FragmentPath path : {composite::FragmentPath::passes, composite::FragmentPath::automatic}) {
          composite::Options options;
          options.dsrb.scheduler = composite::DsrbScheduler::colocated;  // every rank holds fragments
          std::unique_ptr<composite::Compositor> compositor = info.make();
          composite::Stats stats;
          composite::FragmentFrame frame{w, h, background, 0, options, 1};
          frame.path = path;
          composite::FragmentOutcome outcome;
          const Image out = composite::compose_fragments(*compositor, world, c.owners, mine, frame, stats, &outcome);
          EXPECT_EQ(outcome.passes, needed);
          const bool automatic = path == composite::FragmentPath::automatic;
          EXPECT_EQ(outcome.direct_send, automatic && needed > composite::kPassesKept) << info.name << ", " << what;
          if (me != 0) continue;
          ASSERT_EQ(out.rect(), out.full_rect()) << info.name;
          EXPECT_LE(max_error(out, reference), 1e-5f) << info.name << (automatic ? ", auto, " : ", passes, ") << what;
          if (info.name == "radix-k" && !automatic) passes_image = out;
        }
      }
      // Direct send over the fragments, forced (also for one pass), dense and sparse on the wire.
      for (composite::Encoding encoding : {composite::Encoding::dense, composite::Encoding::sparse}) {
        composite::Options options;
        options.wire.encoding = encoding;
        std::unique_ptr<composite::Compositor> unused = composite::make_compositor("radix-k");
        composite::Stats stats;
        composite::FragmentFrame frame{w, h, background, 0, options, 1};
        frame.path = composite::FragmentPath::direct_send;
        composite::FragmentOutcome outcome;
        const Image out = composite::compose_fragments(*unused, world, c.owners, mine, frame, stats, &outcome);
        EXPECT_TRUE(outcome.direct_send);
        EXPECT_EQ(outcome.passes, needed);
        if (me != 0) continue;
        ASSERT_EQ(out.rect(), out.full_rect());
        const std::string how = cat("direct send, ", composite::name_of(encoding), ", ", what);
        EXPECT_LE(max_error(out, reference), 1e-5f) << how;
        EXPECT_LE(max_error(out, passes_image), 1e-5f) << how << ", against the passes";
      }
    }
  if (P > 2) {
    EXPECT_GT(several_passes, 0) << "no case had non-contiguous fragments";
  }
}

// The screen's side that direct send packs is checked before anything is sent, on every rank.
TEST(Fragments, DirectSendRefusesScreensItCannotPack) {
  comm::Communicator world = comm::Communicator::world();
  std::unique_ptr<composite::Compositor> compositor = composite::make_compositor("radix-k");
  composite::Stats stats;
  composite::FragmentFrame frame{composite::kDirectSendMaxSide + 1, 4, {0, 0, 0, 0}, 0, composite::Options{}, 1};
  frame.path = composite::FragmentPath::direct_send;
  EXPECT_THROW(composite::compose_fragments(*compositor, world, {}, {}, frame, stats), Error);
}

}  // namespace
}  // namespace scrim
