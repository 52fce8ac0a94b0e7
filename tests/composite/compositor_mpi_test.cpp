// Every registered compositor equals the serial front-to-back reference (max abs error ≤ 1e-5) on
// the same partial images, for the number of ranks this program runs on: random active rects,
// empty ranks, single-pixel rects, images that do not overlap, odd image sizes, random
// visibility orders that are not rank order, a display rank other than 0, and a non-black
// background; radix-k also with every factorisation of P it accepts. The context: disagreement
// fails on every rank; how many ranks share a core.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <sched.h>
#include <unistd.h>

#include "scrim/base/error.hpp"
#include "scrim/comm/schedule.hpp"
#include "scrim/composite/compositor.hpp"
#include "scrim/model/cost_model.hpp"
#include "partial_images.hpp"

namespace scrim {
namespace {

using image::Image;
using testing::compose_error;
using testing::kScenarios;
using testing::Scenario;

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

// Every encoding, compression and (f32) pixel format is exact, on images with transparent holes
// (so that pieces do go sparse) and without (so that they fall back to dense); uncompressed, also
// with the runs made beforehand (as the renderer makes them), of which slices are sent. Sparse
// on Edison's figures too, where runs encoded inside the frame always pay (over shared memory
// the denser of those pieces go dense).
TEST(Compositors, EveryWireEncodingEqualsTheSerialReference) {
  comm::Communicator world = comm::Communicator::world();
  using composite::Compression;
  using composite::Encoding;
  for (int variant = 0; variant < 3; ++variant)
    for (Compression compression : {Compression::none, Compression::lz4, Compression::zstd}) {
      const Encoding encoding = variant == 2 ? Encoding::automatic : Encoding::sparse;
      composite::Options options;
      options.wire.encoding = encoding;
      options.wire.compression = compression;
      if (variant == 1) options.machine = model::edison();
      for (const composite::CompositorInfo& info : composite::registry()) {
        if (!info.ordered || !info.uses_wire) continue;
        for (bool holes : {true, false})
          for (bool encoded : {false, true}) {
            if (encoded && compression != Compression::none) continue;
            for (const Scenario& s : kScenarios) {
              std::unique_ptr<composite::Compositor> c = info.make();
              const float error = compose_error(*c, s, options, world, holes, encoded);
              EXPECT_LE(error, 1e-5f) << info.name << " on " << s.name << (holes ? " with holes" : "")
                                      << (encoded ? ", runs made beforehand" : "") << ", encoding "
                                      << static_cast<int>(encoding) << (variant == 1 ? " on Edison's figures" : "")
                                      << ", compression " << static_cast<int>(compression)
                                      << ", " << world.size() << " ranks";
            }
          }
      }
    }
}

// Under --encoding auto a finished region goes to the display as runs only where the cost model
// says the bytes saved outweigh the display's work on them: never over shared memory (the
// default machine, β ≈ γ), on Edison's figures (β ≈ 230 γ) for a region a tenth active. Either
// way the image is exact.
TEST(Compositors, AutoSendsFinalRunsOnlyWhereTheModelSaysTheyPay) {
  comm::Communicator world = comm::Communicator::world();
  const int P = world.size(), me = world.rank();
  const int w = 96, h = 64;
  auto sparse_image = [&](int rank) {  // full screen, a tenth of its pixels active
    Image im(w, h, Rect{0, 0, w, h});
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        if ((x * 7 + y * 3) % 10 == 0) {
          const float a = 0.2f + 0.1f * static_cast<float>(rank % 5);
          float* px = im.row(y) + 4 * x;
          px[0] = 0.5f * a, px[1] = 0.25f * a, px[2] = 0.125f * a, px[3] = a;
        }
    return im;
  };
  const image::Rgba background{0.1f, 0.2f, 0.3f, 1.0f};
  for (const char* name : {"tod-tree", "dsrb"}) {
    double sent[2] = {0, 0};
    for (int edison = 0; edison < 2; ++edison) {
      composite::Options options;
      options.wire.encoding = composite::Encoding::automatic;
      if (edison) options.machine = model::edison();
      std::unique_ptr<composite::Compositor> c = composite::make_compositor(name);
      const int reserved = c->reserved_rank(P, options);
      std::vector<Image> images;
      std::vector<int> order;
      for (int r = 0; r < P; ++r) {
        images.push_back(r == reserved ? Image(w, h, Rect{}) : sparse_image(r));
        order.push_back(P - 1 - r);
      }
      composite::Context ctx = composite::make_context(world, order, images[static_cast<std::size_t>(me)].rect(), w, h,
                                                       background, 0, options, 1);
      c->validate(ctx);
      composite::Stats stats;
      c->prepare(images[static_cast<std::size_t>(me)], ctx);
      Image result = c->compose(images[static_cast<std::size_t>(me)], ctx, stats);
      float error = 0;
      if (me == 0) {
        std::vector<Image> in_order;
        for (int r : order) in_order.push_back(images[static_cast<std::size_t>(r)]);
        error = image::max_abs_difference(result, composite::serial_reference(in_order, background));
      }
      EXPECT_LE(world.max(error), 1e-5f) << name << (edison ? " on Edison's figures" : " over shared memory");
      sent[edison] = static_cast<double>(world.sum(stats.bytes_sent));
    }
    // Regions finish away from the display: TOD-Tree's with two ranks or more, DSRB's (whose
    // last rank schedules) with three or more.
    if (P >= (std::string(name) == "dsrb" ? 3 : 2)) {
      EXPECT_LT(sent[1], sent[0]) << name << ": the finished regions should travel as runs on Edison's figures only";
    }
  }
}

// Half-float transport stays within the bound docs/wire.md states: 2^-11 per channel for every
// time a piece travels, and a piece travels at most once per round plus the final gather.
TEST(Compositors, HalfFloatTransportStaysWithinItsBound) {
  comm::Communicator world = comm::Communicator::world();
  composite::Options options;
  options.wire.pixels = image::PixelFormat::f16;
  float largest = 0;
  for (composite::Encoding encoding : {composite::Encoding::dense, composite::Encoding::sparse}) {
    options.wire.encoding = encoding;
    for (const composite::CompositorInfo& info : composite::registry()) {
      if (!info.ordered || !info.uses_wire) continue;
      for (const Scenario& s : kScenarios) {
        std::unique_ptr<composite::Compositor> c = info.make();
        const float error = compose_error(*c, s, options, world, true);
        // At most P hops (DSRB's longest chain), at most 2^-11 each: 2^-11 · P.
        EXPECT_LE(error, std::ldexp(1.0f, -11) * static_cast<float>(std::max(2, world.size())))
            << info.name << " on " << s.name << ", " << world.size() << " ranks";
        largest = std::max(largest, error);
      }
    }
  }
  if (world.size() > 1) {
    EXPECT_GT(largest, 0.0f) << "f16 changed nothing, so it was not used";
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

// How many ranks share a core: here every rank is on this machine, and may run on the CPUs its
// mask gives it (all of them under --bind-to none, one under --bind-to core); then made-up nodes
// and masks, as a cluster's.
TEST(Context, RanksPerCoreAreTheBusiestNodesRanksOverItsCores) {
  comm::Communicator world = comm::Communicator::world();
  const int P = world.size();
  std::vector<int> order(static_cast<std::size_t>(P));
  for (int i = 0; i < P; ++i) order[static_cast<std::size_t>(i)] = i;
  const composite::Context ctx = composite::make_context(world, order, Rect{0, 0, 4, 4}, 4, 4, {}, 0, {}, 1);
  cpu_set_t mask;
  CPU_ZERO(&mask);
  ASSERT_EQ(sched_getaffinity(0, sizeof mask, &mask), 0);
  const long online = sysconf(_SC_NPROCESSORS_ONLN);
  // Every rank's mask the same size here (mpirun gives them alike): the node's cores are the
  // fewer of its online CPUs and the masks' sum.
  const double cores = std::min<double>(static_cast<double>(online), static_cast<double>(P) * CPU_COUNT(&mask));
  EXPECT_DOUBLE_EQ(ctx.ranks_per_core, std::max(1.0, P / cores)) << P << " ranks, " << online << " online";

  using composite::ranks_per_core;
  // Eight ranks free to run on a 2-CPU node: four a core.
  EXPECT_DOUBLE_EQ(ranks_per_core(std::vector<uint64_t>(8, 7), std::vector<int>(8, 2), std::vector<int>(8, 2)), 4);
  // 64 ranks bound to a core each on a 64-CPU node: one a core, not 64.
  EXPECT_DOUBLE_EQ(ranks_per_core(std::vector<uint64_t>(64, 7), std::vector<int>(64, 1), std::vector<int>(64, 64)), 1);
  // Two ranks with 8 threads' worth of CPUs each on 16 CPUs: fewer ranks than cores, 1.
  EXPECT_DOUBLE_EQ(ranks_per_core({7, 7}, {8, 8}, {16, 16}), 1);
  // Two nodes: three ranks on 2 CPUs, one on 4: the busier node's 1.5.
  EXPECT_DOUBLE_EQ(ranks_per_core({1, 1, 1, 2}, {2, 2, 2, 4}, {2, 2, 2, 4}), 1.5);
  // Nothing known: 1.
  EXPECT_DOUBLE_EQ(ranks_per_core({}, {}, {}), 1);
  EXPECT_DOUBLE_EQ(ranks_per_core({1, 1}, {0, 0}, {0, 0}), 1);
}

}  // namespace
}  // namespace scrim
