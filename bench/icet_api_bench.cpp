// icet_api_bench: IceT's compositing alone, through IceT's interface, as ParaView drives it —
// one tile on rank 0, icetDrawFrame with a draw callback that copies a prepared image into the
// buffer IceT gives it (ParaView's glReadPixels), each rank's bounding box, then IceT's own
// ICET_COMPOSITE_TIME. The same binary runs on ParaView's IceT or on scrim's drop-in
// (LD_LIBRARY_PATH picks; bench/icet_api_ab.py alternates them).
//
//   mpirun -np P icet_api_bench --size 1024 --frames 20 [--mode blend|z] [--float]
//
// The images: a volume's footprint (the middle 80 % of the screen) cut into P slabs along x, each
// rank's slab widened by a third into its neighbours' (bricks seen at an angle overlap on screen),
// premultiplied colour with alpha 0.2–0.8. Prints one JSON line on rank 0: the median over frames
// of COMPOSITE on the display rank and of the largest COMPOSITE over the ranks, in ms.
#include <IceT.h>
#include <IceTMPI.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

int g_rank = 0, g_size = 1, g_width = 1024;
bool g_float = false, g_depth = false;
std::vector<unsigned char> g_bytes;
std::vector<float> g_floats, g_z;
double g_x0 = 0, g_x1 = 0;  // this rank's footprint, in normalised device x

void prepare(int size) {
  const double slab = 1.6 / g_size;
  g_x0 = std::max(-0.8, -0.8 + slab * g_rank - slab / 3);
  g_x1 = std::min(0.8, -0.8 + slab * (g_rank + 1) + slab / 3);
  const int n = size * size;
  g_bytes.assign(4 * static_cast<std::size_t>(n), 0);
  g_floats.assign(4 * static_cast<std::size_t>(n), 0.0f);
  g_z.assign(static_cast<std::size_t>(n), 1.0f);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const double nx = 2.0 * (x + 0.5) / size - 1, ny = 2.0 * (y + 0.5) / size - 1;
      if (nx < g_x0 || nx > g_x1 || std::fabs(ny) > 0.8) continue;
      const double a = 0.5 + 0.3 * std::sin(7 * nx + 3 * g_rank) * std::cos(5 * ny);
      const double c[4] = {a * (0.5 + 0.5 * nx), a * (0.5 + 0.5 * ny), a * 0.6, a};
      const std::size_t i = static_cast<std::size_t>(y) * size + x;
      for (int k = 0; k < 4; ++k) {
        g_floats[4 * i + k] = static_cast<float>(c[k]);
        g_bytes[4 * i + k] = static_cast<unsigned char>(std::lround(255 * c[k]));
      }
      g_z[i] = static_cast<float>(0.3 + 0.4 * a + 0.01 * g_rank);
    }
}

void draw(const IceTDouble*, const IceTDouble*, const IceTFloat*, const IceTInt*, IceTImage result) {
  if (g_float)
    std::memcpy(icetImageGetColorf(result), g_floats.data(), sizeof(float) * g_floats.size());
  else
    std::memcpy(icetImageGetColorub(result), g_bytes.data(), g_bytes.size());
  if (g_depth) std::memcpy(icetImageGetDepthf(result), g_z.data(), sizeof(float) * g_z.size());
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_size);
  int frames = 20;
  std::string mode = "blend";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--size" && i + 1 < argc) g_width = std::atoi(argv[++i]);
    else if (a == "--frames" && i + 1 < argc) frames = std::atoi(argv[++i]);
    else if (a == "--mode" && i + 1 < argc) mode = argv[++i];
    else if (a == "--float") g_float = true;
    else {
      if (g_rank == 0) std::fprintf(stderr, "usage: icet_api_bench [--size N] [--frames F] [--mode blend|z] [--float]\n");
      MPI_Finalize();
      return 2;
    }
  }
  g_depth = mode == "z";
  prepare(g_width);

  IceTCommunicator comm = icetCreateMPICommunicator(MPI_COMM_WORLD);
  IceTContext context = icetCreateContext(comm);
  icetDestroyMPICommunicator(comm);
  icetResetTiles();
  icetAddTile(0, 0, g_width, g_width, 0);
  icetPhysicalRenderSize(g_width, g_width);
  icetStrategy(ICET_STRATEGY_SEQUENTIAL);
  icetSetColorFormat(g_float ? ICET_IMAGE_COLOR_RGBA_FLOAT : ICET_IMAGE_COLOR_RGBA_UBYTE);
  icetEnable(ICET_FLOATING_VIEWPORT);
  if (g_depth) {
    icetSetDepthFormat(ICET_IMAGE_DEPTH_FLOAT);
    icetDisable(ICET_COMPOSITE_ONE_BUFFER);
    icetCompositeMode(ICET_COMPOSITE_MODE_Z_BUFFER);
    icetDisable(ICET_ORDERED_COMPOSITE);
  } else {
    icetSetDepthFormat(ICET_IMAGE_DEPTH_NONE);
    icetCompositeMode(ICET_COMPOSITE_MODE_BLEND);
    icetEnable(ICET_ORDERED_COMPOSITE);
    std::vector<IceTInt> order(static_cast<std::size_t>(g_size));
    for (int i = 0; i < g_size; ++i) order[static_cast<std::size_t>(i)] = i;  // slabs front to back
    icetCompositeOrder(order.data());
  }
  icetBoundingBoxd(g_x0, g_x1, -0.8, 0.8, -0.5, 0.5);
  icetDataReplicationGroupColor(g_rank);
  icetDrawCallback(draw);
  const IceTDouble id[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  const IceTFloat black[4] = {0, 0, 0, 0};

  std::vector<double> display, slowest, compress, blend, collect;
  for (int f = 0; f < frames + 2; ++f) {
    MPI_Barrier(MPI_COMM_WORLD);  // every rank starts the frame together: no render to wait for
    icetDrawFrame(id, id, black);
    double composite = 0;
    icetGetDoublev(ICET_COMPOSITE_TIME, &composite);
    double most = 0;
    MPI_Reduce(&composite, &most, 1, MPI_DOUBLE, MPI_MAX, 0, MPI_COMM_WORLD);
    if (f < 2) continue;  // warm-up: buffers, the first choices
    display.push_back(1e3 * composite);
    slowest.push_back(1e3 * most);
    double t = 0;
    icetGetDoublev(ICET_COMPRESS_TIME, &t);
    compress.push_back(1e3 * t);
    icetGetDoublev(ICET_BLEND_TIME, &t);
    blend.push_back(1e3 * t);
    icetGetDoublev(ICET_COLLECT_TIME, &t);
    collect.push_back(1e3 * t);
  }
  if (g_rank == 0)
    std::printf("{\"ranks\": %d, \"size\": %d, \"mode\": \"%s\", \"color\": \"%s\", \"frames\": %d, "
                "\"composite_display_ms\": %.3f, \"composite_max_ms\": %.3f, \"compress_ms\": %.3f, \"blend_ms\": %.3f, "
                "\"collect_ms\": %.3f}\n",
                g_size, g_width, mode.c_str(), g_float ? "float" : "ubyte", frames, median(display), median(slowest),
                median(compress), median(blend), median(collect));
  icetDestroyContext(context);
  MPI_Finalize();
  return 0;
}
