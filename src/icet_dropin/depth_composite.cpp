#include "depth_composite.hpp"

#include <algorithm>
#include <cstring>

#include "scrim/base/error.hpp"
#include "scrim/comm/schedule.hpp"
#include "timing.hpp"

namespace scrim::icet {

namespace {

constexpr int kGatherTag = 1000;  // rounds use their index as the tag (the communicator is this code's own)

// The rows of `r` that lie in the strip `s` (all of r's columns).
Rect rows_in(const Rect& r, const Rect& s) {
  const Rect out{r.x0, std::max(r.y0, s.y0), r.x1, std::min(r.y1, s.y1)};
  return out.empty() ? Rect{} : out;
}

// MPI requests that are completed when they go out of scope.
class Requests {
 public:
  ~Requests() { wait(); }
  void add(MPI_Request r) { requests_.push_back(r); }
  void wait() {
    if (!requests_.empty()) MPI_Waitall(static_cast<int>(requests_.size()), requests_.data(), MPI_STATUSES_IGNORE);
    requests_.clear();
  }

 private:
  std::vector<MPI_Request> requests_;
};

// The rows `rows` (inside part.rect) of a part: depth and colour, contiguous in its buffers.
struct RowsView {
  float* depth;
  std::byte* color;
  int count;  // pixels
};
RowsView rows_of(DepthPart& p, const Rect& rows) {
  const auto first = static_cast<std::size_t>(int64_t{rows.y0 - p.rect.y0} * p.rect.width());
  return {p.depth.data() + first, p.color_bytes ? p.color.data() + first * p.color_bytes : nullptr,
          static_cast<int>(rows.area())};
}

void send_rows(MPI_Comm comm, DepthPart& p, const Rect& rows, int to, int tag, Requests& out, DepthStats& stats) {
  if (rows.empty()) return;
  const RowsView v = rows_of(p, rows);
  MPI_Request r;
  MPI_Isend(v.depth, v.count, MPI_FLOAT, to, tag, comm, &r);
  out.add(r);
  if (p.color_bytes) {
    MPI_Isend(v.color, static_cast<int>(v.count * p.color_bytes), MPI_BYTE, to, tag, comm, &r);
    out.add(r);
  }
  stats.bytes_sent += static_cast<long long>(v.count) * static_cast<long long>(4 + p.color_bytes);
}

DepthPart receive_rows(MPI_Comm comm, const Rect& rows, std::size_t color_bytes, int from, int tag, Requests& out) {
  DepthPart p;
  p.rect = rows;
  p.color_bytes = color_bytes;
  p.depth.resize(static_cast<std::size_t>(rows.area()));
  p.color.resize(static_cast<std::size_t>(rows.area()) * color_bytes);
  if (rows.empty()) return p;
  MPI_Request r;
  MPI_Irecv(p.depth.data(), static_cast<int>(rows.area()), MPI_FLOAT, from, tag, comm, &r);
  out.add(r);
  if (color_bytes) {
    MPI_Irecv(p.color.data(), static_cast<int>(p.color.size()), MPI_BYTE, from, tag, comm, &r);
    out.add(r);
  }
  return p;
}

// acc keeps, pixel by pixel, the closest of itself and the rows `rows` of `p` (later wins ties:
// pieces are merged in composite order).
template <std::size_t kBytes>
void merge_rows(DepthPart& acc, DepthPart& p, const Rect& rows) {
  const std::size_t bytes = kBytes ? kBytes : acc.color_bytes;
  for (int y = rows.y0; y < rows.y1; ++y) {
    const auto src = static_cast<std::size_t>(int64_t{y - p.rect.y0} * p.rect.width() + (rows.x0 - p.rect.x0));
    const auto dst = static_cast<std::size_t>(int64_t{y - acc.rect.y0} * acc.rect.width() + (rows.x0 - acc.rect.x0));
    const float* d_in = p.depth.data() + src;
    float* d_out = acc.depth.data() + dst;
    const std::byte* c_in = p.color.data() + src * bytes;
    std::byte* c_out = acc.color.data() + dst * bytes;
    for (int x = 0; x < rows.width(); ++x) {
      const float d = d_in[x];
      if (d < 1.0f && d <= d_out[x]) {
        d_out[x] = d;
        if (bytes) std::memcpy(c_out + static_cast<std::size_t>(x) * bytes, c_in + static_cast<std::size_t>(x) * bytes, bytes);
      }
    }
  }
}

void merge(DepthPart& acc, DepthPart& p, const Rect& rows) {
  if (rows.empty()) return;
  switch (acc.color_bytes) {
    case 0: merge_rows<0>(acc, p, rows); break;
    case 4: merge_rows<4>(acc, p, rows); break;
    case 16: merge_rows<16>(acc, p, rows); break;
    default: merge_rows<0>(acc, p, rows);  // 12 (RGB float) and anything else: copied by its size
  }
}

DepthPart empty_part(const Rect& rect, std::size_t color_bytes) {
  DepthPart p;
  p.rect = rect;
  p.color_bytes = color_bytes;
  p.depth.assign(static_cast<std::size_t>(rect.area()), 1.0f);
  p.color.assign(static_cast<std::size_t>(rect.area()) * color_bytes, std::byte{0});
  return p;
}

}  // namespace

void depth_composite(MPI_Comm comm, const std::vector<int>& order, DepthPart mine, int width, int height, int display,
                     std::span<const std::byte> background, ImageBuffer* out, DepthStats& stats) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  SCRIM_CHECK_EQ(static_cast<int>(order.size()), size);
  const std::size_t cb = mine.color_bytes;
  int me = -1;  // my position in the composite order
  for (int v = 0; v < size; ++v)
    if (order[static_cast<std::size_t>(v)] == rank) me = v;
  SCRIM_CHECK(me >= 0);

  // Every participant's rect, by position.
  std::vector<Rect> by_rank(static_cast<std::size_t>(size));
  MPI_Allgather(&mine.rect, sizeof(Rect), MPI_BYTE, by_rank.data(), sizeof(Rect), MPI_BYTE, comm);
  std::vector<Rect> rects(static_cast<std::size_t>(size)), strips(static_cast<std::size_t>(size));
  Rect bound;
  for (int v = 0; v < size; ++v) {
    rects[static_cast<std::size_t>(v)] = by_rank[static_cast<std::size_t>(order[static_cast<std::size_t>(v)])];
    bound = bounding(bound, rects[static_cast<std::size_t>(v)]);
  }
  std::fill(strips.begin(), strips.end(), bound);

  const comm::RadixSchedule schedule(size, size > 1 ? comm::default_radix_factors(size) : std::vector<int>{});
  for (std::size_t round = 0; round < schedule.rounds().size(); ++round) {
    const int j = static_cast<int>(round);
    const std::vector<int> group = schedule.group(j, me);
    const int k = static_cast<int>(group.size());
    const int mine_at = schedule.digit(j, me);
    const std::vector<Rect> pieces = comm::split_rows(strips[static_cast<std::size_t>(me)], k);
    const Rect& keep = pieces[static_cast<std::size_t>(mine_at)];

    Requests sends, receives;
    std::vector<DepthPart> arrived(static_cast<std::size_t>(k));
    Rect merged;
    for (int i = 0; i < k; ++i) {
      const int v = group[static_cast<std::size_t>(i)];
      merged = bounding(merged, rows_in(rects[static_cast<std::size_t>(v)], keep));
      if (v == me) continue;
      const int peer = order[static_cast<std::size_t>(v)];
      arrived[static_cast<std::size_t>(i)] = receive_rows(comm, rows_in(rects[static_cast<std::size_t>(v)], keep), cb, peer, j, receives);
      send_rows(comm, mine, rows_in(mine.rect, pieces[static_cast<std::size_t>(i)]), peer, j, sends, stats);
    }
    receives.wait();
    const double t0 = wall_seconds();
    DepthPart acc = empty_part(merged, cb);
    for (int i = 0; i < k; ++i) {
      DepthPart& p = i == mine_at ? mine : arrived[static_cast<std::size_t>(i)];
      merge(acc, p, rows_in(p.rect, keep));
    }
    stats.merge_seconds += wall_seconds() - t0;
    sends.wait();
    mine = std::move(acc);

    // Where every participant stands after the round (computed alike on every rank).
    std::vector<Rect> next_rects(rects.size()), next_strips(strips.size());
    for (int v = 0; v < size; ++v) {
      const std::vector<int> g = schedule.group(j, v);
      const Rect s = comm::split_rows(strips[static_cast<std::size_t>(v)], k)[static_cast<std::size_t>(schedule.digit(j, v))];
      Rect r;
      for (int w : g) r = bounding(r, rows_in(rects[static_cast<std::size_t>(w)], s));
      next_strips[static_cast<std::size_t>(v)] = s;
      next_rects[static_cast<std::size_t>(v)] = r;
    }
    rects = std::move(next_rects);
    strips = std::move(next_strips);
  }

  // Every participant's strip to the display.
  Requests sends;
  if (rank != display) {
    send_rows(comm, mine, mine.rect, display, kGatherTag, sends, stats);
    return;
  }
  Requests receives;
  std::vector<DepthPart> parts(static_cast<std::size_t>(size));
  for (int v = 0; v < size; ++v) {
    if (v == me) continue;
    parts[static_cast<std::size_t>(v)] =
        receive_rows(comm, rects[static_cast<std::size_t>(v)], cb, order[static_cast<std::size_t>(v)], kGatherTag, receives);
  }
  parts[static_cast<std::size_t>(me)] = std::move(mine);
  receives.wait();

  // Nobody drew: the background at depth 1.
  const int64_t n = int64_t{width} * height;
  const std::size_t out_cb = color_bytes(out->color_format());
  std::byte* color = out->color();
  float* depth = out->depth();
  SCRIM_CHECK(out_cb == cb || out_cb == 0);
  for (int64_t i = 0; i < n; ++i) {
    if (out_cb) std::memcpy(color + static_cast<std::size_t>(i) * cb, background.data(), cb);
    if (depth) depth[i] = 1.0f;
  }
  for (const DepthPart& p : parts) {
    for (int y = p.rect.y0; y < p.rect.y1; ++y)
      for (int x = p.rect.x0; x < p.rect.x1; ++x) {
        const auto src = static_cast<std::size_t>(int64_t{y - p.rect.y0} * p.rect.width() + (x - p.rect.x0));
        const float d = p.depth[src];
        if (!(d < 1.0f)) continue;
        const auto dst = static_cast<std::size_t>(int64_t{y} * width + x);
        if (out_cb) std::memcpy(color + dst * cb, p.color.data() + src * cb, cb);
        if (depth) depth[dst] = d;
      }
  }
}

}  // namespace scrim::icet
