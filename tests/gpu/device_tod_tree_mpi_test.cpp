// TOD-Tree on device memory (src/gpu/device_tod_tree.cpp) gives bit for bit the final image of
// the CPU TOD-Tree, with the same messages and bytes, on the same partial images, over both
// transports (MPI on device memory, and staged through pinned host buffers) — for every r and k
// on the number of ranks this program runs on, with empty ranks, single pixels, disjoint and
// dense images, opaque, translucent and transparent backgrounds, --keep-alpha, whole regions
// and the Edison preset; it reports its transport and fails on bad parameters as the CPU one.
//
// The devices are the host device (the kernel bodies CUDA runs, in loops) and a deferred one that
// runs every operation only when synchronised, as a stream may, so that a send, download or reuse
// of device memory before a synchronisation shows; or SCRIM_TEST_DEVICE alone (scripts/gpu-check
// runs this program with SCRIM_TEST_DEVICE=cuda). SCRIM_TEST_TOLERANCE, when
// set, replaces exact equality by that bound.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "../composite/partial_images.hpp"
#include "deferred_device.hpp"
#include "scrim/gpu/device.hpp"
#include "scrim/gpu/device_tod_tree.hpp"
#include "scrim/gpu/mpi_cuda_support.hpp"
#include "scrim/base/error.hpp"
#include "scrim/comm/tod_tree_layout.hpp"

namespace scrim {
namespace {

using image::Image;
using testing::kScenarios;
using testing::Scenario;

float tolerance() {
  const char* t = std::getenv("SCRIM_TEST_TOLERANCE");
  return t && *t ? std::strtof(t, nullptr) : 0.0f;
}

// Largest difference between the device compositor's and the CPU compositor's final images
// (0 when bit-identical, 1 when a shape is wrong), agreed by every rank; the counters of both
// must match too.
float difference_from_cpu(gpu::DeviceTodTree& device, const Scenario& s, const composite::Options& options,
                          const comm::Communicator& world, bool on_device = false) {
  const int P = world.size(), me = world.rank();
  std::vector<Image> images = testing::make_images(s, P);
  std::vector<int> order = testing::make_order(s, P);
  const int display = s.display < 0 ? P - 1 : s.display;
  const Image& mine = images[static_cast<std::size_t>(me)];
  composite::Context ctx =
      composite::make_context(world, order, mine.rect(), s.width, s.height, s.background, display, options, 1);
  std::unique_ptr<composite::Compositor> cpu = composite::make_compositor("tod-tree");
  cpu->validate(ctx);
  device.validate(ctx);
  EXPECT_EQ(device.parameters(ctx), cpu->parameters(ctx));
  composite::Stats cpu_stats, dev_stats;
  cpu->prepare(mine, ctx);
  Image expected = cpu->compose(mine, ctx, cpu_stats);
  Image got;
  if (on_device) {
    gpu::DeviceImage uploaded = gpu::DeviceImage::upload(device.device(), mine);
    got = device.compose_device(uploaded, ctx, dev_stats);
  } else {
    device.prepare(mine, ctx);
    got = device.compose(mine, ctx, dev_stats);
  }
  EXPECT_EQ(dev_stats.bytes_sent, cpu_stats.bytes_sent);
  EXPECT_EQ(dev_stats.messages_sent, cpu_stats.messages_sent);
  EXPECT_EQ(dev_stats.bytes_received, cpu_stats.bytes_received);
  EXPECT_EQ(dev_stats.messages_received, cpu_stats.messages_received);
  float error = 0;
  if (me == display) {
    if (got.rect() != got.full_rect() || expected.rect() != expected.full_rect()) {
      error = 1;
    } else {
      error = image::max_abs_difference(got, expected);
      const bool identical = std::memcmp(got.floats().data(), expected.floats().data(), got.floats().size_bytes()) == 0;
      if (error == 0 && !identical) error = 1e-30f;  // e.g. a NaN or −0 where the CPU has a number
    }
  } else {
    EXPECT_TRUE(got.rect().empty()) << "only the display rank gets the image";
  }
  return static_cast<float>(world.max(error));
}

// The devices: SCRIM_TEST_DEVICE when set (scripts/gpu-check: cuda); else the host device and
// the deferred one (deferred_device.hpp), which runs every operation only at synchronize().
std::vector<std::string> devices() {
  if (const char* k = std::getenv("SCRIM_TEST_DEVICE"); k && *k) return {k};
  return {"host", "deferred"};
}

// The parameter: the device, and whether staging is forced.
class DeviceTodTreeTest : public ::testing::TestWithParam<std::tuple<std::string, bool>> {
 protected:
  void SetUp() override {
    const auto& [kind, staged] = GetParam();
    if (kind == "deferred")
      device_ = std::make_unique<testing::DeferredDevice>();
    else
      device_ = gpu::make_device(kind);
    staged_ = staged;
    compositor_ = std::make_unique<gpu::DeviceTodTree>(*device_, staged);
  }
  std::unique_ptr<gpu::Device> device_;
  std::unique_ptr<gpu::DeviceTodTree> compositor_;
  bool staged_ = false;
};

TEST_P(DeviceTodTreeTest, ReportsItsTransport) {
  const std::string t = compositor_->transport();
  if (staged_)
    EXPECT_EQ(t, "host-staged");
  else if (device_->is_host())
    EXPECT_EQ(t, "host");
  else
    EXPECT_EQ(t, device_->mpi_can_take_device_pointers() ? "device-direct" : "host-staged");
  EXPECT_EQ(compositor_->staged(), t == "host-staged");
  // For scripts/gpu-check's report: which path ran, and why MPI may (not) take device memory.
  if (comm::Communicator::world().rank() == 0)
    std::printf("transport: %s (%s)\nMPI and CUDA: %s\n", t.c_str(), device_->info().name.c_str(),
                gpu::mpi_cuda_support().why.c_str());
}

TEST_P(DeviceTodTreeTest, EveryRAndKEqualsTheCpuTodTree) {
  comm::Communicator world = comm::Communicator::world();
  for (int r : {1, 2, 3, 4, 8})
    for (int k : {2, 3, 8})
      for (const Scenario& s : {kScenarios[0], kScenarios[1], kScenarios[2], kScenarios[3]}) {
        composite::Options o;
        o.tod.r = r;
        o.tod.k = k;
        EXPECT_LE(difference_from_cpu(*compositor_, s, o, world), tolerance())
            << comm::TodTreeLayout(world.size(), r, k).describe() << " on " << s.name << " (" << compositor_->transport()
            << ")";
      }
}

TEST_P(DeviceTodTreeTest, BackgroundsKeepAlphaDenseAndPreset) {
  comm::Communicator world = comm::Communicator::world();
  for (image::Rgba bg : {image::Rgba{0.2f, 0.3f, 0.4f, 1.0f}, image::Rgba{0.1f, 0.05f, 0.0f, 0.5f}, image::Rgba{0, 0, 0, 0}})
    for (bool keep : {false, true}) {
      Scenario s = kScenarios[0];
      s.background = bg;
      composite::Options o;
      o.tod.r = 3;
      o.tod.k = 2;
      o.keep_alpha = keep;
      EXPECT_LE(difference_from_cpu(*compositor_, s, o, world), tolerance())
          << "background alpha " << bg.a << " keep-alpha " << keep;
    }
  composite::Options dense;
  dense.tod.r = 4;
  dense.tod.k = 2;
  dense.tod.whole_regions = true;
  composite::Options edison;
  edison.tod.choice = composite::TodTreeOptions::Choice::edison;
  composite::Options automatic;  // the cost model's r and k
  for (const composite::Options& o : {dense, edison, automatic})
    for (const Scenario& s : {kScenarios[4], kScenarios[5]})
      EXPECT_LE(difference_from_cpu(*compositor_, s, o, world), tolerance())
          << s.name << (!o.tod.whole_regions ? (o.tod.choice == composite::TodTreeOptions::Choice::cost_model ? " cost model" : " edison preset") : " dense");
}

TEST_P(DeviceTodTreeTest, ImagesAlreadyOnTheDevice) {
  comm::Communicator world = comm::Communicator::world();
  composite::Options o;
  o.tod.r = 2;
  o.tod.k = 2;
  for (const Scenario& s : {kScenarios[0], kScenarios[1]})
    EXPECT_LE(difference_from_cpu(*compositor_, s, o, world, true), tolerance()) << s.name;
}

TEST_P(DeviceTodTreeTest, BadParametersFailOnEveryRankAsOnTheCpu) {
  comm::Communicator world = comm::Communicator::world();
  std::vector<int> order(static_cast<std::size_t>(world.size()));
  for (int i = 0; i < world.size(); ++i) order[static_cast<std::size_t>(i)] = i;
  composite::Options o;
  o.tod.r = 100;
  o.tod.k = 2;
  composite::Context ctx = composite::make_context(world, order, Rect{0, 0, 8, 8}, 64, 64, {}, 0, o, 1);
  std::string message;
  try {
    compositor_->validate(ctx);
  } catch (const Error& e) {
    message = e.what();
  }
  EXPECT_NE(message.find("cannot be cut from an image 64 rows high"), std::string::npos) << message;
}

INSTANTIATE_TEST_SUITE_P(Transports, DeviceTodTreeTest, ::testing::Combine(::testing::ValuesIn(devices()), ::testing::Bool()),
                         [](const auto& p) {
                           return std::get<0>(p.param) + (std::get<1>(p.param) ? "_staged" : "_direct");
                         });

}  // namespace
}  // namespace scrim
