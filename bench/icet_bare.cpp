// IceT timed as its own best users run it, with nothing of scrim's around it: every rank loads
// its partial image from a composite-bench --dump DIR into a full-screen float RGBA buffer
// (outside the timed frames), then each frame is a barrier and icetCompositeImage on that buffer
// — ordered, one tile on rank 0, the tight valid-pixel viewport the dump records, the background
// blended by IceT (ICET_CORRECT_COLORED_BACKGROUND) — and ends when it returns, on the slowest
// rank. The image stays in IceT's buffer, as IceT's users read it. bench/icet_check.py compares
// its median with composite-bench's icet:* on the same images.
//
//   mpirun -np P icet_bare --dump DIR --strategy direct --frames 20 [--background r,g,b,a] [--out final.npy]
#include <IceT.h>
#include <IceTMPI.h>
#include <mpi.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>

#include "scrim/image/image_io.hpp"

namespace {

struct Strategy {
  IceTEnum strategy, single;
};

const std::map<std::string, Strategy> kStrategies = {
    {"sequential-automatic", {ICET_STRATEGY_SEQUENTIAL, ICET_SINGLE_IMAGE_STRATEGY_AUTOMATIC}},
    {"sequential-bswap", {ICET_STRATEGY_SEQUENTIAL, ICET_SINGLE_IMAGE_STRATEGY_BSWAP}},
    {"sequential-tree", {ICET_STRATEGY_SEQUENTIAL, ICET_SINGLE_IMAGE_STRATEGY_TREE}},
    {"sequential-radixk", {ICET_STRATEGY_SEQUENTIAL, ICET_SINGLE_IMAGE_STRATEGY_RADIXK}},
    {"sequential-radixkr", {ICET_STRATEGY_SEQUENTIAL, ICET_SINGLE_IMAGE_STRATEGY_RADIXKR}},
    {"sequential-bswap-folding", {ICET_STRATEGY_SEQUENTIAL, ICET_SINGLE_IMAGE_STRATEGY_BSWAP_FOLDING}},
    {"direct", {ICET_STRATEGY_DIRECT, ICET_SINGLE_IMAGE_STRATEGY_AUTOMATIC}},
    {"reduce", {ICET_STRATEGY_REDUCE, ICET_SINGLE_IMAGE_STRATEGY_AUTOMATIC}},
};

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  CLI::App app("IceT's icetCompositeImage alone, on the images of a composite-bench --dump");
  std::string dump, strategy = "direct", background = "0,0,0,0", out;
  int frames = 20, warmup = 1;
  app.add_option("--dump", dump, "A composite-bench --dump DIR")->required();
  app.add_option("--strategy", strategy, "direct, reduce or sequential-automatic|bswap|tree|radixk|radixkr|bswap-folding")
      ->capture_default_str();
  app.add_option("--frames", frames, "Timed frames")->capture_default_str();
  app.add_option("--warmup", warmup, "Untimed frames before them")->capture_default_str();
  app.add_option("--background", background, "r,g,b,a (premultiplied), blended by IceT")->capture_default_str();
  app.add_option("--out", out, "Write rank 0's final image as .npy (after the timed frames)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = rank == 0 ? app.exit(e) : 1;
    MPI_Finalize();
    return code;
  }
  const auto found = kStrategies.find(strategy);
  if (found == kStrategies.end()) {
    if (rank == 0) std::fprintf(stderr, "icet_bare: unknown --strategy '%s'\n", strategy.c_str());
    MPI_Finalize();
    return 2;
  }
  const nlohmann::json layout = nlohmann::json::parse(read_text(dump + "/layout.json"));
  if (layout["ranks"].get<int>() != size) {
    if (rank == 0) std::fprintf(stderr, "icet_bare: the dump holds %d ranks' images; run with -np %d\n", layout["ranks"].get<int>(), layout["ranks"].get<int>());
    MPI_Finalize();
    return 2;
  }
  const int w = layout["width"].get<int>(), h = layout["height"].get<int>();
  const std::vector<int> order = layout["order"].get<std::vector<int>>();
  const auto& r = layout["rects"][static_cast<std::size_t>(rank)];
  const int x0 = r[0].get<int>(), y0 = r[1].get<int>(), x1 = r[2].get<int>(), y1 = r[3].get<int>();
  // The rank's image in a full-screen buffer, transparent outside its rect.
  const scrim::image::Image full = scrim::image::read_npy(dump + "/rank_" + std::to_string(rank) + ".npy");
  std::vector<float> buffer(static_cast<std::size_t>(4) * w * h, 0.0f);
  for (int y = y0; y < y1; ++y)
    std::copy_n(full.row(y) + 4 * x0, 4 * (x1 - x0), buffer.data() + 4 * (static_cast<std::size_t>(y) * w + x0));
  float bg[4] = {0, 0, 0, 0};
  std::sscanf(background.c_str(), "%f,%f,%f,%f", &bg[0], &bg[1], &bg[2], &bg[3]);

  IceTCommunicator communicator = icetCreateMPICommunicator(MPI_COMM_WORLD);
  IceTContext context = icetCreateContext(communicator);
  icetResetTiles();
  icetAddTile(0, 0, w, h, 0);
  icetSetColorFormat(ICET_IMAGE_COLOR_RGBA_FLOAT);
  icetSetDepthFormat(ICET_IMAGE_DEPTH_NONE);
  icetCompositeMode(ICET_COMPOSITE_MODE_BLEND);
  icetEnable(ICET_ORDERED_COMPOSITE);
  icetCompositeOrder(order.data());
  icetStrategy(found->second.strategy);
  icetSingleImageStrategy(found->second.single);
  icetEnable(ICET_CORRECT_COLORED_BACKGROUND);
  const IceTInt viewport[4] = {x0, y0, x1 - x0, y1 - y0};
  const IceTDouble identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

  std::vector<double> times;
  IceTImage result = icetImageNull();
  for (int frame = 0; frame < warmup + frames; ++frame) {
    MPI_Barrier(MPI_COMM_WORLD);
    const double t0 = MPI_Wtime();
    result = icetCompositeImage(buffer.data(), nullptr, viewport, identity, identity, bg);
    double took = MPI_Wtime() - t0, slowest = 0;
    MPI_Allreduce(&took, &slowest, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
    if (frame >= warmup) times.push_back(slowest);
  }
  IceTInt sent = 0;
  icetGetIntegerv(ICET_BYTES_SENT, &sent);
  double sent_max = sent, sent_here = sent;
  MPI_Allreduce(&sent_here, &sent_max, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  if (rank == 0) {
    if (!out.empty()) {
      scrim::image::Image image(w, h);
      icetImageCopyColorf(result, image.floats().data(), ICET_IMAGE_COLOR_RGBA_FLOAT);
      scrim::image::write_npy(out, image);
    }
    std::vector<double> sorted = times;
    std::sort(sorted.begin(), sorted.end());
    const double median = sorted.size() % 2 ? sorted[sorted.size() / 2] : 0.5 * (sorted[sorted.size() / 2 - 1] + sorted[sorted.size() / 2]);
    std::printf("%s\n", nlohmann::json{{"strategy", strategy},
                                       {"ranks", size},
                                       {"width", w},
                                       {"height", h},
                                       {"median_s", median},
                                       {"min_s", sorted.front()},
                                       {"max_s", sorted.back()},
                                       {"times_s", times},
                                       {"bytes_sent_max", sent_max}}
                            .dump()
                            .c_str());
  }
  icetDestroyContext(context);
  icetDestroyMPICommunicator(communicator);
  MPI_Finalize();
  return 0;
}
