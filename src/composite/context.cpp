#include <algorithm>
#include <functional>
#include <numeric>
#include <unordered_map>

#include <sched.h>
#include <unistd.h>

#include "scrim/base/error.hpp"
#include "scrim/base/simulation.hpp"
#include "scrim/comm/collective_error.hpp"
#include "scrim/composite/compositor.hpp"
#include "scrim/image/blend.hpp"

namespace scrim::composite {

int Context::position(int r) const {
  return static_cast<int>(std::find(order.begin(), order.end(), r) - order.begin());
}

namespace {

// What every rank must agree on, in one fixed-size value for an all-gather.
struct Agreement {
  int width, height, display_rank, size;
  int counted;  // this rank gave its active pixels by row
  uint64_t order_hash, options_hash;
  float background[4];
  Rect rect;
  uint64_t node;  // this_node()
  int cpus, online;  // this_cpus()
};

// This process's host, as a hash of its name (0: not known). Not collective: what MPI reports
// for the host, which is how its shared-memory groups are formed on the machines we know.
uint64_t this_node(const comm::Communicator& comm) {
  if (comm.is_local() || sim::available()) return 0;
  static const uint64_t node = [] {
    char name[MPI_MAX_PROCESSOR_NAME] = {};
    int length = 0;
    if (MPI_Get_processor_name(name, &length) != MPI_SUCCESS || length <= 0) return uint64_t{0};
    uint64_t h = 1469598103934665603ull;
    for (int i = 0; i < length; ++i) h = (h ^ static_cast<unsigned char>(name[i])) * 1099511628211ull;
    return h | 1;  // never 0
  }();
  return node;
}

// The CPUs this process may run on, and those its host has online (0: not known), as the process
// started: asked once (the online count is a file read).
std::pair<int, int> this_cpus() {
  static const std::pair<int, int> cpus = [] {
    cpu_set_t mask;
    CPU_ZERO(&mask);
    const int allowed = sched_getaffinity(0, sizeof mask, &mask) == 0 ? CPU_COUNT(&mask) : 0;
    const long online = sysconf(_SC_NPROCESSORS_ONLN);
    return std::pair<int, int>{allowed, online > 0 ? static_cast<int>(online) : 0};
  }();
  return cpus;
}

uint64_t hash_ints(const std::vector<int>& v) {
  uint64_t h = 1469598103934665603ull;
  for (int x : v) h = (h ^ static_cast<uint64_t>(static_cast<uint32_t>(x))) * 1099511628211ull;
  return h;
}

// Options::check's message, or nothing: a program may fill Options without the command line.
std::string problem_with(const Options& options) {
  try {
    options.check();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// Prefix sums over the screen's rows of the rects' widths: the area every rank covers, by row.
std::vector<int64_t> rect_rows(const std::vector<Rect>& rects, int height) {
  std::vector<int64_t> change(static_cast<std::size_t>(height) + 1, 0);  // of the covered width, at each row
  for (const Rect& r : rects) {
    if (r.empty()) continue;
    change[static_cast<std::size_t>(r.y0)] += r.width();
    change[static_cast<std::size_t>(r.y1)] -= r.width();
  }
  std::vector<int64_t> work(static_cast<std::size_t>(height) + 1, 0);
  int64_t width = 0;
  for (std::size_t y = 0; y < static_cast<std::size_t>(height); ++y) {
    width += change[y];
    work[y + 1] = work[y] + width;
  }
  return work;
}

// Prefix sums over the screen's rows of every rank's active pixels (one all-reduce).
std::vector<int64_t> summed_active_rows(const comm::Communicator& comm, const Rect& mine, std::span<const int32_t> rows,
                                        int height) {
  std::vector<int64_t> counts(static_cast<std::size_t>(height), 0);
  for (std::size_t i = 0; i < rows.size(); ++i) counts[static_cast<std::size_t>(mine.y0) + i] = rows[i];
  comm.sum_in_place(counts);
  std::vector<int64_t> work(static_cast<std::size_t>(height) + 1, 0);
  for (int y = 0; y < height; ++y) work[static_cast<std::size_t>(y) + 1] = work[static_cast<std::size_t>(y)] + counts[static_cast<std::size_t>(y)];
  return work;
}

}  // namespace

Context make_context(const comm::Communicator& comm, const std::vector<int>& order, const Rect& my_rect, int width,
                     int height, image::Rgba background, int display_rank, const Options& options, int threads,
                     std::span<const int32_t> row_active) {
  Context ctx;
  ctx.comm = &comm;
  ctx.order = order;
  ctx.width = width;
  ctx.height = height;
  ctx.background = background;
  ctx.display_rank = display_rank;
  ctx.options = options;
  ctx.threads = threads;
  const bool counted = !row_active.empty() && static_cast<int>(row_active.size()) == my_rect.height();
  if (counted) ctx.active_pixels = std::accumulate(row_active.begin(), row_active.end(), int64_t{0});
  const Agreement mine{width,
                       height,
                       display_rank,
                       comm.size(),
                       counted,
                       hash_ints(order),
                       hash_ints(options.fingerprint()),
                       {background.r, background.g, background.b, background.a},
                       my_rect,
                       this_node(comm),
                       this_cpus().first,
                       this_cpus().second};
  std::vector<Agreement> all = comm.allgather(mine);
  // Checks on this rank's own inputs first, then agreement with rank 0.
  std::string failure = problem_with(options);
  std::vector<int> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  std::vector<int> expected(static_cast<std::size_t>(comm.size()));
  std::iota(expected.begin(), expected.end(), 0);
  if (!failure.empty())
    ;
  else if (sorted != expected)
    failure = cat("the visibility order lists ", order.size(), " ranks but is not a permutation of the ", comm.size(),
                  " ranks");
  else if (display_rank < 0 || display_rank >= comm.size())
    failure = cat("display rank ", display_rank, " is not one of the ", comm.size(), " ranks");
  else if (width <= 0 || height <= 0)
    failure = cat("image size ", width, "x", height, " is empty");
  else if (!(intersect(my_rect, Rect{0, 0, width, height}) == my_rect))
    failure = cat("active rect ", my_rect, " lies outside the ", width, "x", height, " image");
  const Agreement& first = all[0];
  if (failure.empty() && (first.width != width || first.height != height))
    failure = cat("this rank composites a ", width, "x", height, " image but rank 0 a ", first.width, "x", first.height,
                  " one; every rank must be given the same image size");
  else if (failure.empty() && first.display_rank != display_rank)
    failure = cat("display rank ", display_rank, " differs from rank 0's ", first.display_rank);
  else if (failure.empty() && first.order_hash != mine.order_hash)
    failure = "this rank's visibility order differs from rank 0's; every rank must use the same camera and decomposition";
  else if (failure.empty() && first.options_hash != mine.options_hash)
    failure = "this rank's compositing options (--radix, --r, --k, --encoding, ...) differ from rank 0's; give every rank the same options";
  else if (failure.empty() && !std::equal(first.background, first.background + 4, mine.background))
    failure = "this rank's background differs from rank 0's; give every rank the same --background";
  comm::agree(comm, failure);
  ctx.rects.reserve(all.size());
  for (const Agreement& a : all) ctx.rects.push_back(a.rect);
  if (std::all_of(all.begin(), all.end(), [](const Agreement& a) { return a.node != 0; }))
    for (const Agreement& a : all) ctx.nodes.push_back(a.node);
  if (!ctx.nodes.empty()) {
    std::vector<int> cpus, online;
    for (const Agreement& a : all) {
      cpus.push_back(a.cpus);
      online.push_back(a.online);
    }
    ctx.ranks_per_core = ranks_per_core(ctx.nodes, cpus, online);
  }
  if (options.balance != Balance::rows) {
    const bool everyone_counted =
        options.balance == Balance::active && std::all_of(all.begin(), all.end(), [](const Agreement& a) { return a.counted; });
    ctx.row_work = everyone_counted ? summed_active_rows(comm, my_rect, row_active, height) : rect_rows(ctx.rects, height);
  }
  return ctx;
}

double ranks_per_core(const std::vector<uint64_t>& nodes, const std::vector<int>& cpus, const std::vector<int>& online) {
  SCRIM_CHECK(cpus.size() == nodes.size() && online.size() == nodes.size());
  struct Node {
    int ranks = 0;
    long long masks = 0;  // the ranks' CPUs, summed
    int online = 0;
  };
  std::unordered_map<uint64_t, Node> by_node;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    Node& n = by_node[nodes[i]];
    ++n.ranks;
    n.masks += std::max(0, cpus[i]);
    n.online = std::max(n.online, online[i]);
  }
  double most = 1;
  for (const auto& [node, n] : by_node) {
    const long long cores = n.online > 0 ? std::min<long long>(n.online, n.masks) : n.masks;
    if (cores > 0) most = std::max(most, n.ranks / static_cast<double>(cores));
  }
  return most;
}

image::Image serial_reference(const std::vector<image::Image>& front_to_back, image::Rgba background, int threads) {
  SCRIM_CHECK(!front_to_back.empty());
  image::Image acc(front_to_back.front().width(), front_to_back.front().height());
  for (const image::Image& im : front_to_back) image::accumulate_under(acc, im, threads);
  image::blend_background(acc.floats().data(), acc.pixel_count(), background, threads);
  return acc;
}

}  // namespace scrim::composite
