// A restructuring of the compositors changes no bit: every registered compositor (and TOD-Tree on
// the host device, both transports) gives the final image whose hash, bytes and messages were
// recorded (tests/composite/bit_identity_hashes.txt), on generated partial images with and without
// transparent holes and on partial images rendered from a synthetic volume, under the option
// variants each compositor reads. The table was recorded from the code before issue 31's
// restructuring; issue 30 made rendered rects tight (their entries re-recorded then, the images
// equal to the serial reference) and added the variants whose regions are balanced by work;
// later in issue 30, pieces that sparse would encode inside the frame go dense over shared memory
// where the runs do not pay (wire_choice_test.cpp): 242 sparse entries' bytes were re-recorded
// then, with every hash and message count as before. When TOD-Tree's tree came to end in the
// display's locality (issue 30), the 40 TOD-Tree entries whose layout has tree rounds and whose
// display is not in the front locality changed bytes (32 fewer, 8 more) and 24 of them their
// message count; every hash stayed as recorded. When `auto` came to price TOD-Tree's stage 1 as
// read in place on one node, its first choice there became TOD-Tree: its 77 entries' bytes and
// messages were re-recorded (auto records no hash). When TOD-Tree's r came to be chosen knowing
// which localities read their pieces in place (issue 30: the nodes' runs of the visibility order,
// tod_in_place_group; the devices', whose pieces all travel, as before), its r changed on these
// small images at 8 ranks: 14 TOD-Tree entries had their bytes and messages re-recorded, every
// hash as before.
//
// Where arrival order decides how *over* is grouped, the last bits of an image are not the same
// from run to run of the same code: for the compositors built on the ordered accumulator only
// bytes and messages are recorded, and DSRB (whose merges follow readiness) is marked "timing";
// all of them are checked against the serial reference within 1e-5 here too.
//
// SCRIM_WRITE_BIT_HASHES=FILE writes the table of this run (rank 0) instead of checking it; that
// is how the committed table was made, from the code before the change it guards.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "scrim/gpu/device.hpp"
#include "scrim/gpu/device_tod_tree.hpp"
#include "partial_images.hpp"
#include "scrim/base/error.hpp"
#include "scrim/image/sparse_image.hpp"
#include "scrim/partition/kd_tree.hpp"
#include "scrim/render/ray_caster.hpp"
#include "scrim/scene/scene.hpp"
#include "scrim/volume/volume_source.hpp"

namespace scrim {
namespace {

using image::Image;
using testing::Scenario;

// FNV-1a over the bit patterns of every float of the full-screen image.
uint64_t image_hash(const Image& im) {
  uint64_t h = 1469598103934665603ull;
  for (float f : im.floats()) {
    uint32_t bits;
    std::memcpy(&bits, &f, 4);
    for (int b = 0; b < 4; ++b) {
      h ^= (bits >> (8 * b)) & 0xffu;
      h *= 1099511628211ull;
    }
  }
  return h;
}

// One scene: every rank's partial image, the order, display and background.
struct Scene {
  std::string name;
  std::vector<Image> images;
  std::vector<int> order;
  int display = 0;
  image::Rgba background;
  int width = 0, height = 0;
  std::vector<std::vector<int32_t>> row_active = {};  // by rank: active pixels in each row of its rect
};

Scene generated(const Scenario& s, int P, bool holes) {
  Scene scene{cat(s.name, holes ? "+holes" : ""), testing::make_images(s, P), testing::make_order(s, P),
              s.display < 0 ? P - 1 : s.display, s.background, s.width, s.height};
  if (holes) testing::punch_holes(scene.images);
  for (const Image& im : scene.images) {
    std::vector<int32_t>& rows = scene.row_active.emplace_back(static_cast<std::size_t>(im.rect().height()));
    image::active_bounds(im, im.rect(), rows.data());
  }
  return scene;
}

// Each rank's brick of a synthetic volume rendered as scrim render would (k-d bricks, the
// default camera and transfer function), made on every rank for every rank.
Scene rendered(const std::string& volume, int width, int height, image::Rgba background, int P) {
  std::unique_ptr<volume::VolumeSource> source = volume::open_volume(volume);
  const volume::Grid& grid = source->info().grid;
  const volume::Volume whole = source->read();
  scene::Scene settings;
  partition::KdTree tree(grid, P);
  const volume::ValueRange range = whole.range();
  const scene::TransferFunction tf = scene::make_transfer_function(settings.transfer_function, range.lo, range.hi);
  const scene::Camera camera = scene::make_camera(settings.camera, grid.world_bounds(), width, height);
  Scene scene{cat(volume, "@", width, "x", height, background.a == 1 ? "+opaque" : ""), {}, tree.visibility_order(camera),
              0, background, width, height};
  for (int r = 0; r < P; ++r) {
    render::PartialImage part = render::RayCaster(whole, tree.brick(r), tf, settings.render).render(camera);
    scene.images.push_back(std::move(part.image));
    scene.row_active.push_back(std::move(part.row_active));
  }
  return scene;
}

struct Outcome {
  uint64_t hash = 0;
  int64_t bytes = 0, messages = 0;  // summed over the ranks
  float error = 0;                  // against the serial reference
};

Outcome compose(composite::Compositor& c, const Scene& scene, const composite::Options& options,
                const comm::Communicator& world) {
  const int me = world.rank();
  std::vector<Image> images = scene.images;
  const int reserved = c.reserved_rank(world.size(), options);
  if (reserved >= 0) images[static_cast<std::size_t>(reserved)] = Image(scene.width, scene.height, Rect{});
  const Image& mine = images[static_cast<std::size_t>(me)];
  const std::span<const int32_t> rows =
      reserved == me ? std::span<const int32_t>() : std::span<const int32_t>(scene.row_active[static_cast<std::size_t>(me)]);
  composite::Context ctx = composite::make_context(world, scene.order, mine.rect(), scene.width, scene.height,
                                                   scene.background, scene.display, options, 1, rows);
  c.validate(ctx);
  composite::Stats stats;
  c.prepare(mine, ctx);
  const Image result = c.compose(mine, ctx, stats);
  Outcome o;
  o.bytes = world.sum(stats.bytes_sent);
  o.messages = world.sum(stats.messages_sent);
  if (me == scene.display) {
    std::vector<Image> in_order;
    for (int r : scene.order) in_order.push_back(images[static_cast<std::size_t>(r)]);
    const Image reference = composite::serial_reference(in_order, scene.background);
    o.error = result.rect() == result.full_rect() ? image::max_abs_difference(result, reference) : 1.0f;
    o.hash = image_hash(result);
  }
  o.error = static_cast<float>(world.max(o.error));
  o.hash = std::stoull(world.broadcast(std::to_string(o.hash), scene.display));
  return o;
}

// The option variants, each with the compositors whose behaviour it changes.
struct Variant {
  std::string name;
  composite::Options options;
  bool (*applies)(const std::string& compositor);
};

std::vector<Variant> variants() {
  auto all = [](const std::string&) { return true; };
  auto scrims = [](const std::string& c) { return !c.starts_with("icet:"); };
  auto tod = [](const std::string& c) { return c == "tod-tree" || c == "tod-tree-device" || c == "tod-tree-staged"; };
  auto dsrb = [](const std::string& c) { return c == "dsrb" || c == "dsrb-tod"; };
  // Regions cut by rows, as before issue 30 balanced them by work (the variants that name no
  // balance keep the table recorded before issue 31's restructuring).
  composite::Options rows;
  rows.balance = composite::Balance::rows;
  std::vector<Variant> v;
  v.push_back({"default", rows, all});
  composite::Options o = rows;
  o.wire.encoding = composite::Encoding::sparse;
  v.push_back({"sparse", o, scrims});
  o.wire.encoding = composite::Encoding::automatic;
  v.push_back({"auto-encoding", o, scrims});
  o = rows;
  o.keep_alpha = true;
  v.push_back({"keep-alpha", o, all});
  o = rows;
  o.tod.whole_regions = true;
  v.push_back({"tod-dense", o, tod});
  o = rows;
  o.tod.r = 2, o.tod.k = 2;
  v.push_back({"r2k2", o, tod});
  o.wire.encoding = composite::Encoding::sparse;
  v.push_back({"r2k2-sparse", o, [](const std::string& c) { return c == "tod-tree"; }});
  o = rows;
  o.dsrb.scheduler = composite::DsrbScheduler::colocated;
  v.push_back({"colocated", o, dsrb});
  o = rows;
  o.dsrb.collectors = composite::DsrbCollectors::published;
  o.dsrb.regions = 5;
  v.push_back({"published-5", o, dsrb});
  // Regions balanced by work (issue 30): by the rects' area, by the active pixels.
  o = {};
  o.balance = composite::Balance::rects;
  v.push_back({"balance-rects", o, all});
  o.balance = composite::Balance::active;
  v.push_back({"balance-active", o, all});
  o.wire.encoding = composite::Encoding::sparse;
  v.push_back({"balance-active-sparse", o, scrims});
  return v;
}

std::vector<Scene> scenes(int P) {
  std::vector<Scene> out;
  for (const Scenario& s : testing::kScenarios)
    for (bool holes : {false, true}) out.push_back(generated(s, P, holes));
  out.push_back(rendered("synthetic:combustion:20", 45, 37, {0.1f, 0.2f, 0.3f, 1.0f}, P));
  out.push_back(rendered("synthetic:marschner-lobb:17", 40, 31, {0, 0, 0, 0}, P));
  return out;
}

// Compositors by name: the registry's, and TOD-Tree on the host device over both transports.
std::unique_ptr<composite::Compositor> make(const std::string& name, gpu::Device& device) {
  if (name == "tod-tree-device") return std::make_unique<gpu::DeviceTodTree>(device, false);
  if (name == "tod-tree-staged") return std::make_unique<gpu::DeviceTodTree>(device, true);
  return composite::make_compositor(name);
}

std::vector<std::string> compositor_names() {
  std::vector<std::string> names;
  for (const composite::CompositorInfo& info : composite::registry())
    if (info.ordered) names.push_back(info.name);
  names.push_back("tod-tree-device");
  names.push_back("tod-tree-staged");
  return names;
}

// What arrival order may change. DSRB's merges follow readiness: its bytes and messages too.
bool timing_dependent(const std::string& compositor) { return compositor == "dsrb" || compositor == "dsrb-tod"; }
// The ordered accumulator (exchange.hpp) blends a group's pieces as they arrive, growing the
// blended run on whichever side a piece lands: the grouping of *over*, and so the last bits of
// the image, follow arrival order; bytes and messages do not.
bool blend_order_follows_arrival(const std::string& compositor) {
  return compositor == "serial-direct-send" || compositor == "direct-send" || compositor == "radix-k" ||
         compositor == "auto";
}

TEST(BitIdentity, EveryCompositorGivesTheRecordedImageBytesAndMessages) {
  comm::Communicator world = comm::Communicator::world();
  const int P = world.size();
  const char* write_to = std::getenv("SCRIM_WRITE_BIT_HASHES");
  const bool writing = write_to && *write_to;
  std::map<std::string, std::string> recorded;
  if (!writing) {
    std::ifstream in(SCRIM_BIT_HASHES);
    ASSERT_TRUE(in) << "cannot read " << SCRIM_BIT_HASHES;
    std::string line;
    while (std::getline(in, line)) {
      const std::size_t cut = line.rfind(' ');
      const std::size_t cut2 = line.rfind(' ', cut - 1);
      const std::size_t cut3 = line.rfind(' ', cut2 - 1);
      if (cut3 != std::string::npos) recorded[line.substr(0, cut3)] = line.substr(cut3 + 1);
    }
  }
  std::unique_ptr<gpu::Device> device = gpu::make_device("host");
  std::ostringstream table;
  int checked = 0;
  for (const Scene& scene : scenes(P))
    for (const Variant& variant : variants())
      for (const std::string& name : compositor_names()) {
        if (!variant.applies(name)) continue;
        std::unique_ptr<composite::Compositor> c = make(name, *device);
        const Outcome o = compose(*c, scene, variant.options, world);
        EXPECT_LE(o.error, 1e-5f) << name << " on " << scene.name << " (" << variant.name << ")";
        const std::string key = cat("np", P, " ", scene.name, " ", variant.name, " ", name);
        // Timing-dependent compositors: their bytes and messages may differ too (DSRB's merges).
        std::ostringstream value_text;
        if (blend_order_follows_arrival(name))
          value_text << "-";
        else
          value_text << std::hex << o.hash << std::dec;
        value_text << " " << o.bytes << " " << o.messages;
        const std::string value = timing_dependent(name) ? std::string("timing - -") : value_text.str();
        table << key << " " << value << "\n";
        if (writing) continue;
        const auto it = recorded.find(key);
        EXPECT_TRUE(it != recorded.end()) << "no recorded entry for '" << key << "'";
        if (it != recorded.end()) {
          EXPECT_EQ(value, it->second) << key << " (hash, bytes, messages)";
          ++checked;
        }
      }
  if (writing && world.rank() == 0) {
    std::ofstream out(write_to, std::ios::app);
    out << table.str();
  }
  if (!writing) {
    EXPECT_GT(checked, 0);
  }
}

}  // namespace
}  // namespace scrim
