// TOD-Tree equals the serial front-to-back reference (≤ 1e-5) for every r ∈ {1, 2, 3, 4, 8} and
// k ∈ {2, 3, 4, 8} on the number of ranks this program runs on — which covers p < r, p not a
// multiple of r, extraneous ranks and several tree rounds — with empty ranks and non-overlapping
// images, with --keep-alpha on and off, over opaque, translucent and transparent backgrounds,
// with whole regions sent (--tod-dense) and with the Edison preset, and for every display rank
// (the tree ends in the display's locality); bad parameters fail on every
// rank with a message. Frame after frame, stage 1 read in place in the node window gives the
// image that pieces through MPI give, bit for bit, while ranks start each frame at different times.
#include <gtest/gtest.h>

#include <chrono>
#include <optional>
#include <thread>

#include "partial_images.hpp"
#include "scrim/base/error.hpp"
#include "scrim/comm/node_window.hpp"
#include "scrim/comm/tod_tree_layout.hpp"
#include "scrim/composite/tod_tree_plan.hpp"

namespace scrim {
namespace {

using testing::compose_error;
using testing::kScenarios;
using testing::Scenario;
using image::Image;

TEST(TodTree, EveryRAndKEqualsTheSerialReference) {
  comm::Communicator world = comm::Communicator::world();
  for (int r : {1, 2, 3, 4, 8})
    for (int k : {2, 3, 4, 8})
      for (const Scenario& s : {kScenarios[0], kScenarios[1], kScenarios[3]}) {
        composite::Options o;
        o.tod.r = r;
        o.tod.k = k;
        std::unique_ptr<composite::Compositor> c = composite::make_compositor("tod-tree");
        float error = compose_error(*c, s, o, world);
        EXPECT_LE(error, 1e-5f) << comm::TodTreeLayout(world.size(), r, k).describe() << " on " << s.name;
      }
}

// The tree ends in the display's locality, wherever that lies in visibility order: its groups
// then receive from in front and from behind, and every display rank gets the reference image.
TEST(TodTree, EveryDisplayRankGetsTheReferenceWithTheTreeEndingBesideIt) {
  comm::Communicator world = comm::Communicator::world();
  for (int display = 0; display < world.size(); ++display)
    for (auto [r, k] : {std::pair{1, 2}, {1, 3}, {2, 2}, {3, 2}})
      for (Scenario s : {kScenarios[0], kScenarios[3]}) {
        s.display = display;
        composite::Options o;
        o.tod.r = r;
        o.tod.k = k;
        o.wire.encoding = s.rects == Scenario::Disjoint ? composite::Encoding::sparse : composite::Encoding::dense;
        std::unique_ptr<composite::Compositor> c = composite::make_compositor("tod-tree");
        const float error = compose_error(*c, s, o, world, s.rects == Scenario::Disjoint);
        EXPECT_LE(error, 1e-5f) << comm::TodTreeLayout(world.size(), r, k).describe() << " on " << s.name << ", display rank "
                                << display;
      }
}

TEST(TodTree, KeepAlphaAndBackgrounds) {
  comm::Communicator world = comm::Communicator::world();
  for (image::Rgba bg : {image::Rgba{0.2f, 0.3f, 0.4f, 1.0f}, image::Rgba{0.1f, 0.05f, 0.0f, 0.5f}, image::Rgba{0, 0, 0, 0}})
    for (bool keep : {false, true}) {
      Scenario s = kScenarios[0];
      s.background = bg;
      composite::Options o;
      o.tod.r = 3;
      o.tod.k = 2;
      o.keep_alpha = keep;
      std::unique_ptr<composite::Compositor> c = composite::make_compositor("tod-tree");
      EXPECT_LE(compose_error(*c, s, o, world), 1e-5f) << "background alpha " << bg.a << " keep-alpha " << keep;
    }
}

TEST(TodTree, WholeRegionsAndThePresetGiveTheSameImage) {
  comm::Communicator world = comm::Communicator::world();
  composite::Options dense;
  dense.tod.r = 4;
  dense.tod.k = 2;
  dense.tod.whole_regions = true;
  composite::Options edison;
  edison.tod.choice = composite::TodTreeOptions::Choice::edison;
  for (const composite::Options& o : {dense, edison})
    for (const Scenario& s : {kScenarios[1], kScenarios[2]}) {
      std::unique_ptr<composite::Compositor> c = composite::make_compositor("tod-tree");
      EXPECT_LE(compose_error(*c, s, o, world), 1e-5f) << s.name << (!o.tod.whole_regions ? " edison preset" : " dense");
    }
}

// The groups of ranks that read each other's pieces in place: the runs of the visibility order
// that share a node, cut at every change of node (their lengths' greatest common divisor). Here
// every rank is on this machine (one group of P); then made-up nodes, as a cluster's.
TEST(TodTree, InPlaceGroupsAreRunsOfTheOrderOnOneNode) {
  comm::Communicator world = comm::Communicator::world();
  const int P = world.size();
  std::vector<int> order(static_cast<std::size_t>(P));
  for (int u = 0; u < P; ++u) order[static_cast<std::size_t>(u)] = P - 1 - u;
  composite::Options options;
  composite::Context ctx = composite::make_context(world, order, Rect{0, 0, 8, 8}, 8, 8, {}, 0, options, 1);
  ASSERT_EQ(static_cast<int>(ctx.nodes.size()), P);
  EXPECT_EQ(composite::tod_in_place_group(ctx), P > 1 ? P : 0);
  if (P < 4) return;
  auto group_of = [&](std::vector<uint64_t> nodes, std::vector<int> o) {
    composite::Context c = ctx;
    c.nodes = std::move(nodes);
    c.order = std::move(o);
    return composite::tod_in_place_group(c);
  };
  std::vector<int> identity(static_cast<std::size_t>(P));
  for (int u = 0; u < P; ++u) identity[static_cast<std::size_t>(u)] = u;
  std::vector<uint64_t> pairs, alternating, quads;
  for (int r = 0; r < P; ++r) {
    pairs.push_back(static_cast<uint64_t>(r / 2) + 1);
    alternating.push_back(static_cast<uint64_t>(r % 2) + 1);
    quads.push_back(static_cast<uint64_t>(r / 4) + 1);
  }
  if (P % 2 == 0) {
    EXPECT_EQ(group_of(pairs, identity), 2);
    EXPECT_EQ(group_of(pairs, order), 2);  // back to front: the pairs stay side by side
    EXPECT_EQ(group_of(alternating, identity), 0);  // every neighbour on the other node
    std::vector<int> split = identity;  // rank 1 moved to the end: node 1's pair is cut
    split.erase(split.begin() + 1);
    split.push_back(1);
    EXPECT_EQ(group_of(pairs, split), 0);
  }
  if (P % 4 == 0) EXPECT_EQ(group_of(quads, identity), 4);
  if (P == 6) EXPECT_EQ(group_of(quads, identity), 2);  // nodes of 4 and 2: runs of 4 and 2
  // A node on its own after two of another: runs 2 and 1, nothing to read in place in blocks.
  std::vector<uint64_t> uneven(static_cast<std::size_t>(P), 1);
  uneven.back() = 2;
  if (P % 2 == 1) EXPECT_EQ(group_of(uneven, identity), 0);
  composite::Options no_window;
  no_window.tod.node_window = false;
  composite::Context off = ctx;
  off.options = no_window;
  EXPECT_EQ(composite::tod_in_place_group(off), 0);
}

// Frames of changing images through one compositor with the node window and one without: the
// first frame makes the window, later ones read the pixels of the other ranks of the node in place.
// Between frames nothing collective runs and ranks reach compose() at different times, so a rank
// whose readers are slow would overwrite its segment with the next frame's image if compose()
// returned before they were done with it. Under the sparse encodings the images have holes and
// come with runs made beforehand, whose slices may still travel (runs_beat_in_place).
TEST(TodTree, NodeWindowGivesTheImageOfPiecesThroughMpi) {
  comm::Communicator world = comm::Communicator::world();
  const int P = world.size(), me = world.rank();
  constexpr int kFrames = 5;
  using composite::Encoding;
  for (Encoding encoding : {Encoding::dense, Encoding::sparse, Encoding::automatic})
  for (const Scenario& base : kScenarios)
    for (int r : {2, 4}) {
      std::vector<std::vector<Image>> images;
      std::vector<std::optional<image::SparseImage>> runs;
      for (int frame = 0; frame < kFrames; ++frame) {
        Scenario s = base;
        s.seed = base.seed + 31u * static_cast<unsigned>(frame);
        images.push_back(testing::make_images(s, P));
        if (encoding == Encoding::dense) continue;
        testing::punch_holes(images.back());
        const Image& mine = images.back()[static_cast<std::size_t>(me)];
        runs.push_back(image::SparseImage::encode(mine, mine.rect(), image::PixelFormat::f32, SIZE_MAX, 1));
      }
      const std::vector<int> order = testing::make_order(base, P);  // the seed's order, every frame
      const int display = base.display < 0 ? P - 1 : base.display;
      Image out[2][kFrames];
      int64_t in_place[2][kFrames] = {};
      for (int which = 0; which < 2; ++which) {
        composite::Options o;
        o.tod.r = r;
        o.tod.k = 2;
        o.tod.node_window = which == 0;
        o.wire.encoding = encoding;
        std::vector<composite::Context> contexts;  // made first: make_context is collective
        for (int frame = 0; frame < kFrames; ++frame) {
          const Image& mine = images[frame][static_cast<std::size_t>(me)];
          contexts.push_back(composite::make_context(world, order, mine.rect(), base.width, base.height, base.background,
                                                     display, o, 1));
          if (encoding != Encoding::dense && runs[frame]) contexts.back().encoded = {&mine, &*runs[frame]};
        }
        std::unique_ptr<composite::Compositor> c = composite::make_compositor("tod-tree");
        for (int frame = 0; frame < kFrames; ++frame) {
          const Image& mine = images[frame][static_cast<std::size_t>(me)];
          composite::Stats stats;
          std::this_thread::sleep_for(std::chrono::milliseconds((me * 7 + frame * 3) % 5));
          c->prepare(mine, contexts[frame]);
          out[which][frame] = c->compose(mine, contexts[frame], stats);
          in_place[which][frame] = stats.bytes_read_in_place;
        }
      }
      for (int frame = 0; frame < kFrames; ++frame) {
        const std::string what = std::string(base.name) + " r " + std::to_string(r) + " frame " + std::to_string(frame) +
                                 " encoding " + std::string(composite::name_of(encoding));
        EXPECT_EQ(world.sum(in_place[1][frame]), 0) << what;
        // Every rank has a rect in the dense scenarios: from the second frame, pieces are read in place.
        if (P > 1 && frame > 0 && base.rects == Scenario::Full && encoding == Encoding::dense) {
          EXPECT_GT(world.sum(in_place[0][frame]), 0) << what;
        }
        float error = 0, difference = 0;
        if (me == display) {
          std::vector<Image> in_order;
          for (int rank : order) in_order.push_back(images[frame][static_cast<std::size_t>(rank)]);
          error = image::max_abs_difference(out[0][frame], composite::serial_reference(in_order, base.background));
          difference = image::max_abs_difference(out[0][frame], out[1][frame]);
        }
        EXPECT_LE(world.max(error), 1e-5f) << what;
        EXPECT_EQ(world.max(difference), 0.0f) << what;
      }
    }
}

// Values wrong whatever the frame are refused on every rank by make_context (Options::check, the
// command line's one check); an r the image cannot hold, by validate().
TEST(TodTree, BadParametersFailOnEveryRank) {
  comm::Communicator world = comm::Communicator::world();
  std::vector<int> order(static_cast<std::size_t>(world.size()));
  for (int i = 0; i < world.size(); ++i) order[static_cast<std::size_t>(i)] = i;
  struct Case {
    int r, k;
    std::string message;
  };
  for (const Case& c : std::vector<Case>{{4, 1, "--k 1"}, {-1, 2, "--r -1"}, {0, 3, "--r 0: give TOD-Tree's regions"}}) {
    composite::Options o;
    o.tod.r = c.r;
    o.tod.k = c.k;
    std::string message;
    try {
      composite::make_context(world, order, Rect{0, 0, 8, 8}, 64, 64, {}, 0, o, 1);
    } catch (const Error& e) {
      message = e.what();
    }
    EXPECT_NE(message.find(c.message), std::string::npos) << "expected '" << c.message << "', got '" << message << "'";
  }
  composite::Options o;
  o.tod.r = 100;
  o.tod.k = 2;
  composite::Context ctx = composite::make_context(world, order, Rect{0, 0, 8, 8}, 64, 64, {}, 0, o, 1);
  std::string message;
  try {
    composite::make_compositor("tod-tree")->validate(ctx);
  } catch (const Error& e) {
    message = e.what();
  }
  EXPECT_NE(message.find("cannot be cut from an image 64 rows high"), std::string::npos) << message;
}

}  // namespace
}  // namespace scrim
