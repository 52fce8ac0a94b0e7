// The IceT probe: a program that uses only IceT 2.2's public interface and writes down what it
// sees — state after each call, errors, what the draw callback is given, the composited images —
// so that compare_with_icet.py can run it once on ParaView's IceT and once on scrim's drop-in
// (the same binary; LD_LIBRARY_PATH picks the libraries) and check that the two agree.
//
//   mpirun -np P icet_probe OUTDIR     writes OUTDIR/transcript.<rank>.txt and the images
//
// Every rank writes its own transcript (the callback's arguments differ per rank). An image line
// names its files and the tolerance it is compared with: bytes differ by at most that much, floats
// by 1e-5, depths not at all. What the drop-in does differently by design (timers, bytes sent,
// pointers) is not written down.
#include <IceT.h>
#include <IceTMPI.h>
#include <mpi.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

namespace {

int g_rank = 0, g_size = 1;
std::ofstream g_out;
std::string g_dir;

constexpr int kWidth = 64, kHeight = 48;

void line(const std::string& s) { g_out << s << '\n'; }

template <typename T>
std::string join(const T* v, int n) {
  std::ostringstream o;
  o.precision(17);
  for (int i = 0; i < n; ++i) o << (i ? " " : "") << +v[i];
  return o.str();
}

// The values of a parameter, read as integers and as doubles (the count is not part of IceT's
// interface: the buffer is filled with a mark first, and the values end where the mark starts).
void dump(const char* name, IceTEnum pname) {
  constexpr IceTInt kMark = 0x7B5A5A5B;
  std::vector<IceTInt> ints(512, kMark);
  icetGetIntegerv(pname, ints.data());
  int n = 0;
  while (n < 512 && ints[static_cast<std::size_t>(n)] != kMark) ++n;
  std::vector<IceTDouble> d(512, std::nan(""));
  icetGetDoublev(pname, d.data());
  int m = 0;
  while (m < 512 && !std::isnan(d[static_cast<std::size_t>(m)])) ++m;
  line(std::string("state ") + name + " int[" + std::to_string(n) + "] " + join(ints.data(), n) + " double[" +
       std::to_string(m) + "] " + join(d.data(), m) + " error " + std::to_string(icetGetError()));
}

void error_after(const std::string& what, const std::function<void()>& call) {
  icetGetError();
  call();
  line("error " + what + " " + std::to_string(icetGetError()));
}

#define DUMP(p) dump(#p, p)

void dump_defaults() {
  DUMP(ICET_DIAGNOSTIC_LEVEL);
  DUMP(ICET_RANK);
  DUMP(ICET_NUM_PROCESSES);
  DUMP(ICET_BACKGROUND_COLOR);
  DUMP(ICET_BACKGROUND_COLOR_WORD);
  DUMP(ICET_PHYSICAL_RENDER_WIDTH);
  DUMP(ICET_PHYSICAL_RENDER_HEIGHT);
  DUMP(ICET_COLOR_FORMAT);
  DUMP(ICET_DEPTH_FORMAT);
  DUMP(ICET_NUM_TILES);
  DUMP(ICET_TILE_VIEWPORTS);
  DUMP(ICET_GLOBAL_VIEWPORT);
  DUMP(ICET_TILE_MAX_WIDTH);
  DUMP(ICET_TILE_MAX_HEIGHT);
  DUMP(ICET_DISPLAY_NODES);
  DUMP(ICET_TILE_DISPLAYED);
  DUMP(ICET_GEOMETRY_BOUNDS);
  DUMP(ICET_NUM_BOUNDING_VERTS);
  DUMP(ICET_STRATEGY);
  DUMP(ICET_SINGLE_IMAGE_STRATEGY);
  DUMP(ICET_COMPOSITE_MODE);
  DUMP(ICET_COMPOSITE_ORDER);
  DUMP(ICET_PROCESS_ORDERS);
  DUMP(ICET_DATA_REPLICATION_GROUP);
  DUMP(ICET_DATA_REPLICATION_GROUP_SIZE);
  DUMP(ICET_FRAME_COUNT);
  DUMP(ICET_MAGIC_K);
  DUMP(ICET_MAX_IMAGE_SPLIT);
  DUMP(ICET_IS_DRAWING_FRAME);
  DUMP(ICET_VALID_PIXELS_TILE);
  DUMP(ICET_VALID_PIXELS_OFFSET);
  DUMP(ICET_VALID_PIXELS_NUM);
  for (IceTEnum e = ICET_FLOATING_VIEWPORT; e <= ICET_RENDER_EMPTY_IMAGES; ++e)
    line("enabled " + std::to_string(e) + " " + std::to_string(icetIsEnabled(e)));
}

void check_errors() {
  error_after("enable-bad", [] { icetEnable(0x1234); });
  error_after("isenabled-bad", [] { icetIsEnabled(ICET_RANK); });
  error_after("tile-no-pixels", [] { icetAddTile(0, 0, 0, 10, 0); });
  error_after("tile-bad-rank", [] { icetAddTile(0, 0, 10, 10, g_size); });
  error_after("tile-twice", [] {
    icetAddTile(0, 0, 10, 10, 0);
    icetAddTile(10, 0, 10, 10, 0);
  });
  icetResetTiles();
  error_after("order-bad", [] {
    std::vector<IceTInt> order(static_cast<std::size_t>(g_size), 0);
    icetCompositeOrder(order.data());
  });
  DUMP(ICET_COMPOSITE_ORDER);
  error_after("strategy-bad", [] { icetStrategy(0x1234); });
  error_after("mode-bad", [] { icetCompositeMode(0x1234); });
  error_after("color-bad", [] { icetSetColorFormat(0x1234); });
  error_after("depth-bad", [] { icetSetDepthFormat(0x1234); });
  error_after("get-unset", [] {
    IceTInt v[16];
    icetGetIntegerv(ICET_STATE_ENGINE_START | 0x7F, v);
  });
  error_after("pointer-of-int", [] {
    IceTVoid* p[4];
    icetGetPointerv(ICET_RANK, p);
  });
  error_after("enum-of-float", [] {
    IceTEnum e[4];
    icetGetEnumv(ICET_BACKGROUND_COLOR, e);
  });
  error_after("replication-without-me", [] {
    const IceTInt other = (g_rank + 1) % g_size;
    if (g_size > 1) icetDataReplicationGroup(1, &other);
  });
  // (IceT needs a background: it reads the one given without checking.)
  const IceTFloat black[4] = {0, 0, 0, 0};
  icetAddTile(0, 0, 8, 8, 0);
  error_after("no-strategy-draw", [&] { icetDrawFrame(nullptr, nullptr, black); });
  icetStrategy(ICET_STRATEGY_SEQUENTIAL);
  error_after("no-callback-draw", [&] { icetDrawFrame(nullptr, nullptr, black); });
  icetResetTiles();
}

void check_tiles() {
  icetResetTiles();
  icetAddTile(0, 0, 30, 20, 0);
  if (g_size > 1) icetAddTile(30, 5, 40, 10, 1);
  DUMP(ICET_NUM_TILES);
  DUMP(ICET_TILE_VIEWPORTS);
  DUMP(ICET_GLOBAL_VIEWPORT);
  DUMP(ICET_TILE_MAX_WIDTH);
  DUMP(ICET_TILE_MAX_HEIGHT);
  DUMP(ICET_DISPLAY_NODES);
  DUMP(ICET_TILE_DISPLAYED);
  DUMP(ICET_PHYSICAL_RENDER_WIDTH);
  DUMP(ICET_PHYSICAL_RENDER_HEIGHT);
  error_after("physical-too-small", [] { icetPhysicalRenderSize(10, 10); });
  DUMP(ICET_PHYSICAL_RENDER_WIDTH);
  icetResetTiles();
  DUMP(ICET_NUM_TILES);
  DUMP(ICET_GLOBAL_VIEWPORT);
  DUMP(ICET_TILE_DISPLAYED);
  icetBoundingBoxd(-1, 1, -2, 2, -3, 3);
  DUMP(ICET_GEOMETRY_BOUNDS);
  DUMP(ICET_NUM_BOUNDING_VERTS);
  // (Not compared: four coordinates a vertex, where IceT 2.2 divides by the next vertex's x, and
  // strides of other than 4-byte types, which it counts in 4-byte steps.)
  const IceTFloat two[6] = {2, 4, 1, 2, 1, 1};
  icetBoundingVertices(2, ICET_FLOAT, 0, 3, two);
  DUMP(ICET_GEOMETRY_BOUNDS);
  const IceTFloat strided[8] = {1, 2, 3, 99, 4, 5, 6, 99};
  icetBoundingVertices(3, ICET_FLOAT, 4 * sizeof(IceTFloat), 2, strided);
  DUMP(ICET_GEOMETRY_BOUNDS);
  const IceTFloat far = FLT_MAX;
  icetBoundingVertices(1, ICET_FLOAT, 0, 1, &far);
  DUMP(ICET_GEOMETRY_BOUNDS);
  icetBoundingVertices(0, ICET_VOID, 0, 0, nullptr);
  DUMP(ICET_NUM_BOUNDING_VERTS);
}

void check_contexts(IceTCommunicator comm) {
  IceTContext first = icetGetContext();
  icetCompositeMode(ICET_COMPOSITE_MODE_BLEND);
  icetSetColorFormat(ICET_IMAGE_COLOR_RGBA_FLOAT);
  IceTContext second = icetCreateContext(comm);
  line("second-is-current " + std::to_string(icetGetContext() == second));
  DUMP(ICET_COMPOSITE_MODE);
  icetCopyState(second, first);
  DUMP(ICET_COMPOSITE_MODE);
  DUMP(ICET_COLOR_FORMAT);
  icetSetContext(first);
  icetDestroyContext(second);
  line("first-still-current " + std::to_string(icetGetContext() == first));
  icetCompositeMode(ICET_COMPOSITE_MODE_Z_BUFFER);
  icetSetColorFormat(ICET_IMAGE_COLOR_RGBA_UBYTE);
}

// A frame: what the callback is given and what it draws.
struct Scene {
  std::string name;
  IceTEnum color = ICET_IMAGE_COLOR_RGBA_UBYTE, depth = ICET_IMAGE_DEPTH_NONE;
  IceTEnum mode = ICET_COMPOSITE_MODE_BLEND;
  bool ordered = false;       // composite order: ranks back to front (reversed)
  bool empty = false;         // this rank gives bounds that reach nothing (ParaView's FLT_MAX vertex)
  int tolerance = 0;          // bytes (blend: from the layers that meet, after_frame)
  bool distinct_depths = false;  // no two ranks draw the same depth (where ties follow no rule)
  IceTFloat background[4] = {0, 0, 0, 0};
};

Scene g_scene;
// The callback's arguments, one block a call, written sorted at the end of the frame: the order in
// which a strategy draws the tiles is its own business.
std::vector<std::string> g_calls;

// Pseudo-random, the same on every run: a hash of the rank and the pixel.
uint32_t hash(uint32_t a, uint32_t b, uint32_t c) {
  uint32_t h = a * 0x9E3779B1u ^ (b + 0x7F4A7C15u) * 0x85EBCA77u ^ (c + 0x165667B1u) * 0xC2B2AE3Du;
  h ^= h >> 15;
  h *= 0x2C1B3C6Du;
  h ^= h >> 12;
  return h;
}

void draw(const IceTDouble* projection, const IceTDouble* modelview, const IceTFloat* background, const IceTInt* readback,
          IceTImage result) {
  const int w = icetImageGetWidth(result), h = icetImageGetHeight(result);
  g_calls.push_back("callback projection " + join(projection, 16) + "\ncallback modelview " + join(modelview, 16) +
                    "\ncallback background " + join(background, 4) + "\ncallback readback " + join(readback, 4) +
                    "\ncallback image " + std::to_string(w) + "x" + std::to_string(h) + " color " +
                    std::to_string(icetImageGetColorFormat(result)) + " depth " +
                    std::to_string(icetImageGetDepthFormat(result)));
  IceTUByte* ub = icetImageGetColorFormat(result) == ICET_IMAGE_COLOR_RGBA_UBYTE ? icetImageGetColorub(result) : nullptr;
  IceTFloat* fl = icetImageGetColorFormat(result) == ICET_IMAGE_COLOR_RGBA_FLOAT ? icetImageGetColorf(result) : nullptr;
  IceTFloat* dp = icetImageGetDepthFormat(result) == ICET_IMAGE_DEPTH_FLOAT ? icetImageGetDepthf(result) : nullptr;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const bool inside = x >= readback[0] && x < readback[0] + readback[2] && y >= readback[1] && y < readback[1] + readback[3];
      const uint32_t r = hash(static_cast<uint32_t>(g_rank), static_cast<uint32_t>(x), static_cast<uint32_t>(y));
      // Premultiplied colour; some pixels transparent, some with alpha 0 but colour (IceT drops them).
      const int a = (r & 3) == 0 ? 0 : static_cast<int>((r >> 2) & 0xFF);
      const int c[4] = {static_cast<int>((r >> 10) % (a + 1)), static_cast<int>((r >> 14) % (a + 1)),
                        static_cast<int>((r >> 18) % (a + 1)), a};
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      for (int k = 0; k < 4; ++k) {
        const int v = inside ? c[k] : 0xEE;  // outside the readback viewport: garbage IceT must not use
        if (ub) ub[4 * i + k] = static_cast<IceTUByte>(((r & 7) == 1 && k < 3 && inside) ? 9 : v);
        if (fl) fl[4 * i + k] = static_cast<float>(((r & 7) == 1 && k < 3 && inside) ? 9 : v) / 255.0f;
      }
      const float offset = g_scene.distinct_depths ? 0.01f * static_cast<float>(g_rank) : 0.0f;
      if (dp) dp[i] = inside ? ((r >> 24) % 5 == 4 ? 1.0f : static_cast<float>((r >> 24) % 5) * 0.125f + 0.25f + offset) : 0.5f;
    }
}

void write_result(const std::string& name, IceTImage image) {
  if (icetImageIsNull(image)) {
    line("image " + name + " null");
    return;
  }
  const int n = icetImageGetNumPixels(image);
  const std::string base = g_dir + "/" + name + "." + std::to_string(g_rank);
  const IceTEnum cf = icetImageGetColorFormat(image), df = icetImageGetDepthFormat(image);
  std::vector<IceTUByte> ub(4 * static_cast<std::size_t>(n));
  std::vector<IceTFloat> fl(4 * static_cast<std::size_t>(n)), dp(static_cast<std::size_t>(n));
  if (cf == ICET_IMAGE_COLOR_RGBA_UBYTE) icetImageCopyColorub(image, ub.data(), ICET_IMAGE_COLOR_RGBA_UBYTE);
  if (cf != ICET_IMAGE_COLOR_NONE) icetImageCopyColorf(image, fl.data(), ICET_IMAGE_COLOR_RGBA_FLOAT);
  if (df == ICET_IMAGE_DEPTH_FLOAT) icetImageCopyDepthf(image, dp.data(), ICET_IMAGE_DEPTH_FLOAT);
  std::ofstream(base + ".ubyte", std::ios::binary).write(reinterpret_cast<const char*>(ub.data()), static_cast<std::streamsize>(ub.size()));
  std::ofstream(base + ".float", std::ios::binary).write(reinterpret_cast<const char*>(fl.data()), static_cast<std::streamsize>(4 * fl.size()));
  std::ofstream(base + ".depth", std::ios::binary).write(reinterpret_cast<const char*>(dp.data()), static_cast<std::streamsize>(4 * dp.size()));
  line("image " + name + " " + std::to_string(icetImageGetWidth(image)) + "x" + std::to_string(icetImageGetHeight(image)) +
       " color " + std::to_string(cf) + " depth " + std::to_string(df) + " tolerance " + std::to_string(g_scene.tolerance) +
       " file " + name + "." + std::to_string(g_rank));
  // Asking an image for the wrong type is an error in IceT.
  error_after("wrong-type " + name, [&] {
    if (cf == ICET_IMAGE_COLOR_RGBA_UBYTE) icetImageGetColorf(image);
    else icetImageGetColorub(image);
  });
  error_after("no-depth " + name, [&] {
    if (df == ICET_IMAGE_DEPTH_NONE) icetImageCopyDepthf(image, dp.data(), ICET_IMAGE_DEPTH_FLOAT);
  });
}

// Identity matrices: the bounds are in normalised device coordinates. Rank r's box spans
// x ∈ [−1 + 0.4r, −0.2 + 0.4r] (up to five ranks, at most three meet at a pixel) and a band of y.
void bounds_for(int rank, bool empty) {
  if (empty) {
    const IceTFloat far = FLT_MAX;
    icetBoundingVertices(1, ICET_FLOAT, 0, 1, &far);
    return;
  }
  const double x0 = -1.0 + 0.4 * (rank % 5), y0 = -0.9 + 0.3 * (rank % 3);
  icetBoundingBoxd(x0, x0 + 0.8, y0, y0 + 1.1, -0.5 + 0.1 * rank, 0.5);
}

void set_scene(const Scene& s) {
  g_scene = s;
  icetSetColorFormat(s.color);
  icetSetDepthFormat(s.depth);
  icetCompositeMode(s.mode);
  if (s.ordered) {
    std::vector<IceTInt> order(static_cast<std::size_t>(g_size));
    for (int i = 0; i < g_size; ++i) order[static_cast<std::size_t>(i)] = g_size - 1 - i;
    icetEnable(ICET_ORDERED_COMPOSITE);
    icetCompositeOrder(order.data());
  } else {
    icetDisable(ICET_ORDERED_COMPOSITE);
  }
}

// The most ranks whose contained viewports meet at one pixel of the global viewport.
int most_layers() {
  IceTInt mine[4];
  icetGetIntegerv(ICET_CONTAINED_VIEWPORT, mine);
  std::vector<IceTInt> all(4 * static_cast<std::size_t>(g_size));
  MPI_Allgather(mine, 4, MPI_INT, all.data(), 4, MPI_INT, MPI_COMM_WORLD);
  int most = 0;
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) {
      int n = 0;
      for (int r = 0; r < g_size; ++r) {
        const IceTInt* v = &all[4 * static_cast<std::size_t>(r)];
        n += x >= v[0] && x < v[0] + v[2] && y >= v[1] && y < v[1] + v[3];
      }
      most = std::max(most, n);
    }
  return most;
}

void after_frame(const std::string& name, IceTImage image) {
  // IceT truncates 8-bit colour at every blend, scrim once (src/icet_dropin/pixels.hpp): exact
  // where two layers meet, then at most one unit for each layer beyond two.
  if (g_scene.mode == ICET_COMPOSITE_MODE_BLEND) g_scene.tolerance = std::max(0, most_layers() - 2);
  line("frame " + name + " callbacks " + std::to_string(g_calls.size()));
  std::sort(g_calls.begin(), g_calls.end());
  for (const std::string& c : g_calls) line(c);
  g_calls.clear();
  DUMP(ICET_CONTAINED_VIEWPORT);
  DUMP(ICET_NEAR_DEPTH);
  DUMP(ICET_FAR_DEPTH);
  DUMP(ICET_NUM_CONTAINED_TILES);
  DUMP(ICET_CONTAINED_TILES_LIST);
  DUMP(ICET_VALID_PIXELS_TILE);
  DUMP(ICET_VALID_PIXELS_OFFSET);
  DUMP(ICET_VALID_PIXELS_NUM);
  DUMP(ICET_FRAME_COUNT);
  DUMP(ICET_TRUE_BACKGROUND_COLOR);
  DUMP(ICET_BACKGROUND_COLOR);
  DUMP(ICET_NEED_BACKGROUND_CORRECTION);
  double composite = 0, total = 0, render = 0, read = 0;
  icetGetDoublev(ICET_COMPOSITE_TIME, &composite);
  icetGetDoublev(ICET_TOTAL_DRAW_TIME, &total);
  icetGetDoublev(ICET_RENDER_TIME, &render);
  icetGetDoublev(ICET_BUFFER_READ_TIME, &read);
  line("timers consistent " + std::to_string(composite >= 0 && render >= 0 && std::fabs(total - render - read - composite) < 1e-6));
  write_result(name, image);
}

void frame(const Scene& s) {
  set_scene(s);
  bounds_for(g_rank, s.empty);
  const IceTDouble id[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  const IceTImage image = icetDrawFrame(id, id, s.background);
  after_frame(s.name, image);
}

void check_frames() {
  icetStrategy(ICET_STRATEGY_SEQUENTIAL);
  icetDrawCallback(draw);
  icetResetTiles();
  icetAddTile(0, 0, kWidth, kHeight, 0);
  Scene s;
  s = Scene{};
  s.name = "blend-ubyte";
  frame(s);
  s.name = "blend-ubyte-ordered";
  s.ordered = true;
  frame(s);
  s = Scene{};
  s.name = "blend-float-ordered";
  s.color = ICET_IMAGE_COLOR_RGBA_FLOAT;
  s.ordered = true;
  frame(s);
  s = Scene{};
  s.name = "blend-ubyte-background";
  s.background[0] = 0.2f;
  s.background[1] = 0.4f;
  s.background[2] = 0.6f;
  s.background[3] = 1.0f;
  icetEnable(ICET_CORRECT_COLORED_BACKGROUND);
  frame(s);
  icetDisable(ICET_CORRECT_COLORED_BACKGROUND);
  s.name = "blend-ubyte-background-uncorrected";
  frame(s);
  s = Scene{};
  s.name = "z-ubyte";
  s.mode = ICET_COMPOSITE_MODE_Z_BUFFER;
  s.depth = ICET_IMAGE_DEPTH_FLOAT;
  s.background[1] = 0.5f;
  s.background[3] = 1.0f;
  frame(s);
  icetDisable(ICET_COMPOSITE_ONE_BUFFER);
  s.name = "z-ubyte-with-depth";
  frame(s);
  s.name = "z-float-ordered-with-depth";
  s.color = ICET_IMAGE_COLOR_RGBA_FLOAT;
  s.ordered = true;
  frame(s);
  s.name = "z-depth-only";
  s.color = ICET_IMAGE_COLOR_NONE;
  s.ordered = false;
  frame(s);
  icetEnable(ICET_COMPOSITE_ONE_BUFFER);
  if (g_size > 1) {
    s = Scene{};
    s.name = "blend-empty-rank";
    s.empty = g_rank == 1;
    frame(s);
    icetEnable(ICET_RENDER_EMPTY_IMAGES);
    s.name = "blend-empty-rank-rendered";
    frame(s);
    icetDisable(ICET_RENDER_EMPTY_IMAGES);
    s = Scene{};
    s.name = "z-empty-rank";
    s.mode = ICET_COMPOSITE_MODE_Z_BUFFER;
    s.depth = ICET_IMAGE_DEPTH_FLOAT;
    s.empty = g_rank == 1;
    frame(s);
  }
  // Ranks in pairs hold the same data: each draws its share of the pair's viewport.
  icetDataReplicationGroupColor(g_rank / 2);
  DUMP(ICET_DATA_REPLICATION_GROUP);
  DUMP(ICET_DATA_REPLICATION_GROUP_SIZE);
  s = Scene{};
  s.name = "z-replicated";
  s.mode = ICET_COMPOSITE_MODE_Z_BUFFER;
  s.depth = ICET_IMAGE_DEPTH_FLOAT;
  frame(s);
  icetDataReplicationGroupColor(g_rank);
}

// Two tiles side by side on ranks 0 and 1, a physical render size of one tile: geometry that
// spans both is drawn once, in a floating viewport, and split between them.
void check_tiles_frames() {
  if (g_size < 2) return;
  icetResetTiles();
  icetAddTile(0, 0, kWidth / 2, kHeight, 0);
  icetAddTile(kWidth / 2, 0, kWidth / 2, kHeight, 1);
  icetStrategy(ICET_STRATEGY_REDUCE);
  Scene s;
  s.name = "tiles-z";
  s.mode = ICET_COMPOSITE_MODE_Z_BUFFER;
  s.depth = ICET_IMAGE_DEPTH_FLOAT;
  s.distinct_depths = true;
  frame(s);
  DUMP(ICET_ALL_CONTAINED_TILES_MASKS);
  DUMP(ICET_TILE_CONTRIB_COUNTS);
  DUMP(ICET_TOTAL_IMAGE_COUNT);
  icetDisable(ICET_FLOATING_VIEWPORT);
  s.name = "tiles-z-not-floating";
  frame(s);
  icetEnable(ICET_FLOATING_VIEWPORT);
  s = Scene{};
  s.name = "tiles-blend-ordered";
  s.ordered = true;
  frame(s);
  icetStrategy(ICET_STRATEGY_SEQUENTIAL);
}

// icetCompositeImage: every rank hands in a whole image and the viewport of its valid pixels.
void check_composite_image() {
  icetResetTiles();
  icetAddTile(0, 0, kWidth, kHeight, g_size - 1);
  const int n = kWidth * kHeight;
  std::vector<IceTUByte> ub(4 * static_cast<std::size_t>(n));
  std::vector<IceTFloat> fl(4 * static_cast<std::size_t>(n)), dp(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const uint32_t r = hash(static_cast<uint32_t>(g_rank + 17), static_cast<uint32_t>(i), 3);
    const int a = static_cast<int>(r & 0xFF);
    for (int k = 0; k < 3; ++k) ub[4 * static_cast<std::size_t>(i) + k] = static_cast<IceTUByte>((r >> (8 + 6 * k)) % (a + 1));
    ub[4 * static_cast<std::size_t>(i) + 3] = static_cast<IceTUByte>(a);
    for (int k = 0; k < 4; ++k) fl[4 * static_cast<std::size_t>(i) + k] = ub[4 * static_cast<std::size_t>(i) + k] / 255.0f;
    dp[static_cast<std::size_t>(i)] = static_cast<float>((r >> 20) % 7) / 8.0f;
  }
  const IceTInt valid[4] = {3 * g_rank, 2 + g_rank, kWidth - 10, kHeight - 9};
  const IceTDouble id[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  const IceTFloat black[4] = {0, 0, 0, 0};
  Scene s;
  s.name = "composite-image-float-ordered";
  s.color = ICET_IMAGE_COLOR_RGBA_FLOAT;
  s.ordered = true;
  set_scene(s);
  icetBoundingVertices(0, ICET_VOID, 0, 0, nullptr);
  after_frame(s.name, icetCompositeImage(fl.data(), nullptr, valid, id, id, black));
  s = Scene{};
  s.name = "composite-image-z-ubyte";
  s.mode = ICET_COMPOSITE_MODE_Z_BUFFER;
  s.depth = ICET_IMAGE_DEPTH_FLOAT;
  set_scene(s);
  icetDisable(ICET_COMPOSITE_ONE_BUFFER);
  after_frame(s.name, icetCompositeImage(ub.data(), dp.data(), valid, id, id, black));
  icetEnable(ICET_COMPOSITE_ONE_BUFFER);
  s = Scene{};
  s.name = "composite-image-ubyte-no-viewport";
  set_scene(s);
  after_frame(s.name, icetCompositeImage(ub.data(), nullptr, nullptr, id, id, black));
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_size);
  if (argc != 2) {
    if (g_rank == 0) std::fprintf(stderr, "usage: icet_probe OUTDIR\n");
    MPI_Finalize();
    return 2;
  }
  g_dir = argv[1];
  g_out.open(g_dir + "/transcript." + std::to_string(g_rank) + ".txt");
  IceTCommunicator comm = icetCreateMPICommunicator(MPI_COMM_WORLD);
  IceTContext context = icetCreateContext(comm);
  icetDestroyMPICommunicator(comm);  // the context keeps its own duplicate, as ParaView relies on
  line("created " + std::to_string(context != nullptr) + " current " + std::to_string(icetGetContext() == context));
  icetDiagnostics(ICET_DIAG_OFF);
  dump_defaults();
  check_errors();
  check_tiles();
  IceTCommunicator again = icetCreateMPICommunicator(MPI_COMM_WORLD);
  check_contexts(again);
  icetDestroyMPICommunicator(again);
  check_frames();
  check_tiles_frames();
  check_composite_image();
  icetDestroyContext(context);
  line("destroyed current " + std::to_string(icetGetContext() == nullptr));
  g_out.close();
  MPI_Finalize();
  return 0;
}
