#include "radix_composite.hpp"

#include <algorithm>
#include <limits>
#include <cstring>

#include "scrim/base/error.hpp"
#include "scrim/comm/schedule.hpp"
#include "timing.hpp"

namespace scrim::icet {

AlignedBuffer<std::byte> BufferPool::take(std::size_t bytes) {
  // The smallest free buffer that holds `bytes` without wasting more than half of it.
  std::size_t best = free_.size();
  for (std::size_t i = 0; i < free_.size(); ++i)
    if (free_[i].size() >= bytes && free_[i].size() <= 2 * bytes + 4096 &&
        (best == free_.size() || free_[i].size() < free_[best].size()))
      best = i;
  if (best == free_.size()) return AlignedBuffer<std::byte>(bytes, AlignedBuffer<std::byte>::Pixels{});
  AlignedBuffer<std::byte> b = std::move(free_[best]);
  free_.erase(free_.begin() + static_cast<std::ptrdiff_t>(best));
  return b;
}

void BufferPool::give(AlignedBuffer<std::byte> buffer) {
  if (buffer.size() == 0) return;
  free_.push_back(std::move(buffer));
  if (free_.size() > 64) free_.erase(free_.begin());  // a bound, should frames change much
}

Part make_part(BufferPool& pool, const Rect& rect, std::size_t pixel_bytes) {
  return {rect, pool.take(static_cast<std::size_t>(rect.area()) * pixel_bytes)};
}

namespace {

// The rows of `r` that lie in the strip `s` (all of r's columns).
Rect rows_in(const Rect& r, const Rect& s) {
  const Rect out{r.x0, std::max(r.y0, s.y0), r.x1, std::min(r.y1, s.y1)};
  return out.empty() ? Rect{} : out;
}

bool holds(const Rect& outer, const Rect& inner) {
  return outer.x0 <= inner.x0 && outer.y0 <= inner.y0 && inner.x1 <= outer.x1 && inner.y1 <= outer.y1;
}

// Pixels of `rect`, rows one after the other at `data` (a part, or some of its rows).
struct View {
  Rect rect;
  std::byte* data = nullptr;
  std::byte* at(int x, int y, std::size_t b) const {
    return data + static_cast<std::size_t>(int64_t{y - rect.y0} * rect.width() + (x - rect.x0)) * b;
  }
};

View rows_of(Part& p, const Rect& rows, std::size_t b) {
  if (rows.empty()) return {};
  return {rows, p.at(rows.x0, rows.y0, b)};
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

// A piece travels as its rect (a header every receiver can post for) and then, when it has any,
// its pixels: no rank needs to know beforehand what the others drew.
void send(MPI_Comm comm, const Rect* header, const View& v, std::size_t b, int to, int tag, Requests& out,
          RadixStats& stats) {
  MPI_Request r;
  MPI_Isend(header, sizeof(Rect), MPI_BYTE, to, tag, comm, &r);
  out.add(r);
  if (v.rect.empty()) return;
  const auto n = static_cast<std::size_t>(v.rect.area()) * b;
  MPI_Isend(v.data, static_cast<int>(n), MPI_BYTE, to, tag + 1, comm, &r);
  out.add(r);
  stats.bytes_sent += static_cast<long long>(n + sizeof(Rect));
}

// Receives one piece from each of `from` (tag and tag + 1 as send() sends them), posting each
// one's pixels as soon as its header says how many there are; parts[i] is from[i]'s. With `out`,
// a piece whose rows are whole rows of the tile lands in place there (its part holds only the
// rect). Only contiguous receives: Open MPI moves those in one copy by the receiver (CMA), where
// a strided one goes in fragments that need the sender scheduled for each, which on a node
// shared with ranks busy rendering cost 100 ms a frame in ParaView.
std::vector<Part> receive(MPI_Comm comm, const std::vector<int>& from, std::size_t b, int tag, BufferPool& pool,
                          TileOut out = {}) {
  const std::size_t n = from.size();
  std::vector<Rect> headers(n);
  std::vector<MPI_Request> header_requests(n, MPI_REQUEST_NULL);
  for (std::size_t i = 0; i < n; ++i)
    MPI_Irecv(&headers[i], sizeof(Rect), MPI_BYTE, from[i], tag, comm, &header_requests[i]);
  std::vector<Part> parts(n);
  Requests pixels;
  for (std::size_t arrived = 0; arrived < n; ++arrived) {
    int i = MPI_UNDEFINED;
    MPI_Waitany(static_cast<int>(n), header_requests.data(), &i, MPI_STATUS_IGNORE);
    const auto at = static_cast<std::size_t>(i);
    const Rect& h = headers[at];
    if (h.empty()) continue;
    MPI_Request r;
    if (out.pixels && h.x0 == 0 && h.width() == out.width) {
      parts[at].rect = h;
      MPI_Irecv(out.pixels + static_cast<std::size_t>(h.y0) * static_cast<std::size_t>(out.width) * b,
                static_cast<int>(static_cast<std::size_t>(h.area()) * b), MPI_BYTE, from[at], tag + 1, comm, &r);
    } else {
      parts[at] = make_part(pool, h, b);
      MPI_Irecv(parts[at].pixels.data(), static_cast<int>(static_cast<std::size_t>(h.area()) * b), MPI_BYTE, from[at],
                tag + 1, comm, &r);
    }
    pixels.add(r);
  }
  return parts;  // pixels' destructor has waited for them
}

// Combines the pieces of one strip, IceT's way; `owned` keeps the buffers of what it makes.
class StripCombiner {
 public:
  StripCombiner(const MergeRule& rule, BufferPool& pool, std::vector<Part>& owned) : rule_(rule), pool_(pool), owned_(owned) {}

  // front ⊕ back: in place where one holds the other, else into a new part that bounds both.
  View combine(View front, View back) {
    const std::size_t b = rule_.pixel_bytes;
    if (back.rect.empty()) return front;
    if (front.rect.empty()) return back;
    if (holds(front.rect, back.rect)) {
      for (int y = back.rect.y0; y < back.rect.y1; ++y)
        rule_.into_front(front.at(back.rect.x0, y, b), back.at(back.rect.x0, y, b), back.rect.width(), b);
      return front;
    }
    if (holds(back.rect, front.rect)) {
      for (int y = front.rect.y0; y < front.rect.y1; ++y)
        rule_.into_back(front.at(front.rect.x0, y, b), back.at(front.rect.x0, y, b), front.rect.width(), b);
      return back;
    }
    owned_.push_back(make_part(pool_, bounding(front.rect, back.rect), b));
    Part& out = owned_.back();
    const Rect& r = out.rect;
    for (int y = r.y0; y < r.y1; ++y) {  // front where it reaches, nobody's pixels elsewhere
      std::byte* row = out.at(r.x0, y, b);
      if (y < front.rect.y0 || y >= front.rect.y1) {
        rule_.clear(row, r.width(), b);
        continue;
      }
      rule_.clear(row, front.rect.x0 - r.x0, b);
      std::memcpy(out.at(front.rect.x0, y, b), front.at(front.rect.x0, y, b), static_cast<std::size_t>(front.rect.width()) * b);
      rule_.clear(out.at(front.rect.x1, y, b), r.x1 - front.rect.x1, b);
    }
    for (int y = back.rect.y0; y < back.rect.y1; ++y)
      rule_.into_front(out.at(back.rect.x0, y, b), back.at(back.rect.x0, y, b), back.rect.width(), b);
    return {r, out.pixels.data()};
  }

  // (0 1) (2 3) …, then (0–1 2–3) …: IceT's radix-k tree over the group's order.
  View tree(std::vector<View> pieces) {
    for (std::size_t step = 1; step < pieces.size(); step *= 2)
      for (std::size_t i = 0; i + step < pieces.size(); i += 2 * step) pieces[i] = combine(pieces[i], pieces[i + step]);
    return pieces.empty() ? View{} : pieces[0];
  }

 private:
  const MergeRule& rule_;
  BufferPool& pool_;
  std::vector<Part>& owned_;
};

}  // namespace

std::vector<Part> radix_composite(MPI_Comm comm, const std::vector<int>& order, Part mine, int height, int display,
                                  const MergeRule& rule, BufferPool& pool, RadixStats& stats, TileOut out) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  SCRIM_CHECK_EQ(static_cast<int>(order.size()), size);
  const std::size_t b = rule.pixel_bytes;
  int me = -1;  // my position in the composite order
  for (int v = 0; v < size; ++v)
    if (order[static_cast<std::size_t>(v)] == rank) me = v;
  SCRIM_CHECK(me >= 0);

  // The rows of the tile this rank is responsible for; all of them at first, as in IceT.
  Rect strip{std::numeric_limits<int>::min() / 2, 0, std::numeric_limits<int>::max() / 2, height};
  const comm::RadixSchedule schedule(size, size > 1 ? comm::default_radix_factors(size) : std::vector<int>{});
  for (std::size_t round = 0; round < schedule.rounds().size(); ++round) {
    const int j = static_cast<int>(round);
    const std::vector<int> group = schedule.group(j, me);
    const int k = static_cast<int>(group.size());
    const int mine_at = schedule.digit(j, me);
    const std::vector<Rect> pieces = comm::split_rows(strip, k);
    const Rect& keep = pieces[static_cast<std::size_t>(mine_at)];
    const int tag = 2 * j;

    std::vector<int> peers;
    std::vector<Rect> headers(static_cast<std::size_t>(k));
    Requests sends;
    for (int i = 0; i < k; ++i) {
      const int v = group[static_cast<std::size_t>(i)];
      if (v == me) continue;
      const int peer = order[static_cast<std::size_t>(v)];
      peers.push_back(peer);
      headers[static_cast<std::size_t>(i)] = rows_in(mine.rect, pieces[static_cast<std::size_t>(i)]);
      send(comm, &headers[static_cast<std::size_t>(i)], rows_of(mine, headers[static_cast<std::size_t>(i)], b), b, peer,
           tag, sends, stats);
    }
    std::vector<Part> owned = receive(comm, peers, b, tag, pool);  // what arrives, then what combining makes
    std::vector<View> views(static_cast<std::size_t>(k));
    for (int i = 0, next = 0; i < k; ++i) {
      if (i == mine_at) continue;
      Part& p = owned[static_cast<std::size_t>(next++)];
      views[static_cast<std::size_t>(i)] = {p.rect, p.pixels.data()};
    }
    views[static_cast<std::size_t>(mine_at)] = rows_of(mine, rows_in(mine.rect, keep), b);
    owned.reserve(owned.size() + static_cast<std::size_t>(k));
    const double t0 = wall_seconds();
    const View merged = StripCombiner(rule, pool, owned).tree(views);
    stats.merge_seconds += wall_seconds() - t0;
    sends.wait();  // the rows of `mine` others needed are on their way: it may be reused now

    // The merged strip becomes this rank's part: in place when it is a whole part already.
    Part next;
    if (merged.rect.empty()) {
    } else if (merged.data == mine.pixels.data() && merged.rect == mine.rect) {
      next = std::move(mine);
    } else {
      auto whole = std::find_if(owned.begin(), owned.end(),
                                [&](const Part& p) { return p.pixels.data() == merged.data && p.rect == merged.rect; });
      if (whole != owned.end()) {
        next = std::move(*whole);
      } else {
        next = make_part(pool, merged.rect, b);
        std::memcpy(next.pixels.data(), merged.data, static_cast<std::size_t>(merged.rect.area()) * b);
      }
    }
    for (Part& p : owned) pool.give(std::move(p.pixels));
    pool.give(std::move(mine.pixels));
    mine = std::move(next);
    strip = keep;
  }

  // Every participant's strip to the display.
  const double collect_start = wall_seconds();
  const int tag = 2 * static_cast<int>(schedule.rounds().size());
  if (rank != display) {
    {
      Requests sends;
      send(comm, &mine.rect, View{mine.rect, mine.pixels.data()}, b, display, tag, sends, stats);
    }
    pool.give(std::move(mine.pixels));
    stats.collect_seconds += wall_seconds() - collect_start;
    return {};
  }
  std::vector<int> others;
  for (int r = 0; r < size; ++r)
    if (r != rank) others.push_back(r);
  std::vector<Part> parts = receive(comm, others, b, tag, pool, out);
  parts.erase(std::remove_if(parts.begin(), parts.end(), [](const Part& p) { return p.rect.empty(); }), parts.end());
  if (!mine.rect.empty()) parts.push_back(std::move(mine));
  if (out.pixels)  // the rest into place too
    for (Part& p : parts) {
      if (p.pixels.size() == 0) continue;
      for (int y = p.rect.y0; y < p.rect.y1; ++y)
        std::memcpy(out.pixels + (static_cast<std::size_t>(y) * static_cast<std::size_t>(out.width) + static_cast<std::size_t>(p.rect.x0)) * b,
                    p.at(p.rect.x0, y, b), static_cast<std::size_t>(p.rect.width()) * b);
      pool.give(std::move(p.pixels));
    }
  stats.collect_seconds += wall_seconds() - collect_start;
  return parts;
}

}  // namespace scrim::icet
