#include "scrim/image/sparse_image.hpp"

#include <omp.h>

#include <algorithm>
#include <cstring>

#include "scrim/base/error.hpp"
#include "scrim/base/simulation.hpp"
#include "scrim/image/blend.hpp"

namespace scrim::image {

Rect active_bounds(const Image& image, const Rect& within, int32_t* row_counts) {
  Rect box;
  for (int y = within.y0; y < within.y1; ++y) {
    const float* px = image.row(y) + 4 * (within.x0 - image.rect().x0);
    int first = -1, last = -1, count = 0;
    for (int x = 0; x < within.width(); ++x)
      if (px[4 * x + 3] > 0) {
        if (first < 0) first = x;
        last = x;
        ++count;
      }
    if (row_counts) row_counts[y - within.y0] = count;
    if (count > 0) box = bounding(box, Rect{within.x0 + first, y, within.x0 + last + 1, y + 1});
  }
  return box;
}

ActivePixels count_active(const Image& image, const Rect& rect, int row_step) {
  ActivePixels n;
  if (rect.empty()) return n;
  if (sim::timing_only()) {  // the pixels are shared garbage; the modelled share is the truth
    n.seen = static_cast<int64_t>((rect.height() + row_step - 1) / row_step) * rect.width();
    n.active = static_cast<int64_t>(sim::active_fraction() * static_cast<double>(n.seen));
    n.modelled = sim::active_fraction();
    return n;
  }
  for (int y = rect.y0; y < rect.y1; y += row_step) {
    const float* row = image.row(y) + 4 * (rect.x0 - image.rect().x0);
    for (int x = 0; x < rect.width(); ++x) n.active += !is_transparent(row + 4 * x);
    n.seen += rect.width();
  }
  return n;
}

namespace {

int pixel_words(PixelFormat f) { return f == PixelFormat::f32 ? 4 : 2; }

// active[x] = 1 where pixel x of the row is not transparent, else 0.
void mark_active(const float* row, int w, uint8_t* active) {
  using Bits = uint32_t __attribute__((may_alias));  // the floats' bits, read in place
  const Bits* bits = reinterpret_cast<const Bits*>(row);
#pragma omp simd
  for (int x = 0; x < w; ++x)
    active[x] = ((bits[4 * x] | bits[4 * x + 1] | bits[4 * x + 2] | bits[4 * x + 3]) << 1) != 0;
}

// The first x' ≥ x (or w) whose mask byte is not `state`.
int next_change(const uint8_t* active, int x, int w, uint8_t state) {
  const uint64_t all = state ? 0x0101010101010101ull : 0;
  while (x + 8 <= w) {
    uint64_t eight;
    std::memcpy(&eight, active + x, 8);
    if (eight != all) break;
    x += 8;
  }
  while (x < w && active[x] == state) ++x;
  return x;
}

void put_pixels(const float* from, int count, PixelFormat format, float* to) {
  if (format == PixelFormat::f32)
    std::copy_n(from, 4 * count, to);
  else
    pack_halves(from, 4 * int64_t{count}, to);
}

void get_pixels(const float* from, int count, PixelFormat format, float* to) {
  if (format == PixelFormat::f32)
    std::copy_n(from, 4 * count, to);
  else
    unpack_halves(from, 4 * int64_t{count}, to);
}

// Whether row parallelism pays for `pixels` pixels (as the dense kernels decide).
int row_threads(int threads, int64_t pixels) {
  const int t = threads > 0 ? threads : omp_get_max_threads();
  return static_cast<int>(std::clamp<int64_t>(pixels >> 15, 1, t));
}

}  // namespace

// Appends runs to a word buffer of fixed capacity, merging neighbouring runs of one kind.
class SparseWriter {
 public:
  SparseWriter(SparseImage& out, std::size_t capacity) : out_(out) {
    out_.words_ = AlignedBuffer<float>(std::max<std::size_t>(capacity, 2));
    capacity_ = capacity;
  }
  bool start_row() {
    out_.row_start_.push_back(used_);
    return open_run();
  }
  // n transparent pixels; false when a new run header does not fit.
  bool transparent(int n) {
    if (count_ > 0) {
      close_run();
      if (!open_run()) return false;
    }
    skip_ += static_cast<uint32_t>(n);
    return true;
  }
  // Room for n more active pixels (false: over capacity); the caller writes them at the pointer.
  float* active(int n) {
    const std::size_t need = static_cast<std::size_t>(n) * pixel_words(out_.format_);
    if (used_ + need > capacity_) return nullptr;
    float* at = out_.words_.data() + used_;
    used_ += need;
    count_ += static_cast<uint32_t>(n);
    out_.active_ += n;
    return at;
  }
  void end_row() { close_run(); }
  void finish() { out_.used_ = used_; }

 private:
  bool open_run() {
    if (used_ + 2 > capacity_) return false;
    header_ = used_;
    used_ += 2;
    skip_ = count_ = 0;
    return true;
  }
  void close_run() {
    out_.words_[header_] = std::bit_cast<float>(skip_);
    out_.words_[header_ + 1] = std::bit_cast<float>(count_);
  }
  SparseImage& out_;
  std::size_t capacity_ = 0, used_ = 0, header_ = 0;
  uint32_t skip_ = 0, count_ = 0;
};

std::optional<SparseImage> SparseImage::encode(const Image& image, const Rect& piece, PixelFormat format,
                                               std::size_t max_words) {
  SCRIM_CHECK(piece.empty() || intersect(image.rect(), piece) == piece);
  SparseImage out;
  out.width_ = image.width();
  out.height_ = image.height();
  out.rect_ = piece.empty() ? Rect{} : piece;
  out.format_ = format;
  // The most words any encoding of the piece can take: a run header for every other pixel.
  const std::size_t bound = static_cast<std::size_t>(piece.height()) *
                            (2 * (static_cast<std::size_t>(piece.width()) / 2 + 1) +
                             static_cast<std::size_t>(piece.width()) * pixel_words(format));
  SparseWriter writer(out, std::min(bound, max_words));
  out.row_start_.reserve(static_cast<std::size_t>(piece.height()));
  const int w = piece.width();
  // Per row, first which pixels are active (a loop the compiler vectorises), then the runs, found
  // eight mask bytes at a time.
  std::vector<uint8_t> active(static_cast<std::size_t>(w) + 8);
  for (int y = out.rect_.y0; y < out.rect_.y1; ++y) {
    if (!writer.start_row()) return std::nullopt;
    const float* row = image.row(y) + 4 * (piece.x0 - image.rect().x0);
    mark_active(row, w, active.data());
    for (int x = 0; x < w;) {
      const int s = x;
      x = next_change(active.data(), x, w, 0);
      if (x > s && !writer.transparent(x - s)) return std::nullopt;
      const int a = x;
      x = next_change(active.data(), x, w, 1);
      if (x == a) continue;
      float* to = writer.active(x - a);
      if (!to) return std::nullopt;
      put_pixels(row + 4 * a, x - a, format, to);
    }
    writer.end_row();
  }
  writer.finish();
  return out;
}

SparseImage SparseImage::from_words(int width, int height, Rect rect, PixelFormat format, AlignedBuffer<float> words,
                                    std::size_t used) {
  SCRIM_CHECK_LE(used, words.size());
  SparseImage out;
  out.width_ = width;
  out.height_ = height;
  out.rect_ = rect;
  out.format_ = format;
  out.words_ = std::move(words);
  out.used_ = used;
  out.row_start_.reserve(static_cast<std::size_t>(rect.height()));
  const std::size_t pw = static_cast<std::size_t>(pixel_words(format));
  std::size_t i = 0;
  for (int y = rect.y0; y < rect.y1; ++y) {
    out.row_start_.push_back(i);
    int64_t x = 0;
    do {
      if (i + 2 > used) throw InternalError(cat("sparse image for ", rect, " ends inside row ", y));
      const uint32_t skip = std::bit_cast<uint32_t>(out.words_[i]), count = std::bit_cast<uint32_t>(out.words_[i + 1]);
      x += int64_t{skip} + count;
      i += 2 + count * pw;
      out.active_ += count;
      if (x > rect.width() || i > used)
        throw InternalError(cat("sparse image for ", rect, ": row ", y, "'s runs overrun the row or the message"));
    } while (x < rect.width());
  }
  if (i != used) throw InternalError(cat("sparse image for ", rect, ": ", used - i, " words after the last row"));
  return out;
}

SparseImage SparseImage::to_f32() const {
  if (format_ == PixelFormat::f32) {
    SparseImage copy = *this;
    return copy;
  }
  SparseImage out;
  out.width_ = width_;
  out.height_ = height_;
  out.rect_ = rect_;
  out.format_ = PixelFormat::f32;
  out.active_ = active_;
  out.used_ = used_ + 2 * static_cast<std::size_t>(active_);
  out.words_ = AlignedBuffer<float>(std::max<std::size_t>(out.used_, 1));
  out.row_start_.resize(row_start_.size());
  std::size_t i = 0, o = 0;
  for (int y = rect_.y0; y < rect_.y1; ++y) {
    out.row_start_[static_cast<std::size_t>(y - rect_.y0)] = o;
    for (int64_t x = 0; x < rect_.width();) {
      const uint32_t count = std::bit_cast<uint32_t>(words_[i + 1]);
      x += int64_t{std::bit_cast<uint32_t>(words_[i])} + count;
      out.words_[o] = words_[i];
      out.words_[o + 1] = words_[i + 1];
      get_pixels(words_.data() + i + 2, static_cast<int>(count), format_, out.words_.data() + o + 2);
      i += 2 + 2 * std::size_t{count};
      o += 2 + 4 * std::size_t{count};
    }
  }
  return out;
}

Image SparseImage::to_dense() const {
  Image out(width_, height_, rect_);
  copy_into(out, *this);
  return out;
}

namespace {

template <typename Kernel>
void blend_runs(Image& acc, const SparseImage& sparse, int threads, Kernel kernel) {
  SCRIM_CHECK(sparse.format() == PixelFormat::f32);
  SCRIM_CHECK_EQ(acc.width(), sparse.width());
  const Rect& r = sparse.rect();
  SCRIM_CHECK(r.empty() || intersect(acc.rect(), r) == r);
  auto row = [&](int y) {
    float* base = acc.row(y) - 4 * acc.rect().x0;
    sparse.for_each_run(y, [&](int, int x0, int count, const float* pixels) { kernel(base + 4 * x0, pixels, count); });
  };
  const int t = row_threads(threads, sparse.active_pixels());
  if (t == 1) {
    for (int y = r.y0; y < r.y1; ++y) row(y);
    return;
  }
#pragma omp parallel for num_threads(t) schedule(static)
  for (int y = r.y0; y < r.y1; ++y) row(y);
}

}  // namespace

void accumulate_under(Image& acc, const SparseImage& back, int threads) {
  blend_runs(acc, back, threads, [](float* a, const float* p, int n) { blend_under(a, p, n, 1); });
}

void accumulate_in_front(Image& acc, const SparseImage& front, int threads) {
  blend_runs(acc, front, threads, [](float* a, const float* p, int n) { blend_in_front(a, p, n, 1); });
}

void copy_into(Image& dst, const SparseImage& src) {
  SCRIM_CHECK_EQ(dst.width(), src.width());
  const Rect& r = src.rect();
  SCRIM_CHECK(r.empty() || intersect(dst.rect(), r) == r);
  for (int y = r.y0; y < r.y1; ++y) {
    float* base = dst.row(y) - 4 * dst.rect().x0;
    std::fill_n(base + 4 * r.x0, 4 * r.width(), 0.0f);
    src.for_each_run(y, [&](int, int x0, int count, const float* pixels) {
      get_pixels(pixels, count, src.format(), base + 4 * x0);
    });
  }
}

namespace {

// One row of a sparse image seen over a wider x range: segments of active or transparent pixels,
// transparent outside the image's rect.
struct RowCursor {
  struct Run {
    int x0, x1;
    const float* pixels;
  };
  std::vector<Run> runs;  // active runs of the row, left to right
  std::size_t next = 0;
  RowCursor(const SparseImage& image, int y) {
    if (y < image.rect().y0 || y >= image.rect().y1) return;
    image.for_each_run(y, [&](int, int x0, int count, const float* p) { runs.push_back({x0, x0 + count, p}); });
  }
  // At x: whether x is active, and where this state ends (≤ limit).
  bool at(int x, int limit, int& end, const float*& pixels) {
    while (next < runs.size() && runs[next].x1 <= x) ++next;
    if (next < runs.size() && runs[next].x0 <= x) {
      end = std::min(limit, runs[next].x1);
      pixels = runs[next].pixels + 4 * (x - runs[next].x0);
      return true;
    }
    end = next < runs.size() ? std::min(limit, runs[next].x0) : limit;
    return false;
  }
};

}  // namespace

SparseImage over(const SparseImage& front, const SparseImage& back) {
  SCRIM_CHECK(front.format() == PixelFormat::f32 && back.format() == PixelFormat::f32);
  SCRIM_CHECK(front.width() == back.width() && front.height() == back.height());
  const Rect u = bounding(front.rect(), back.rect());
  SparseImage out;
  out.width_ = front.width();
  out.height_ = front.height();
  out.rect_ = u;
  out.format_ = PixelFormat::f32;
  const std::size_t bound = static_cast<std::size_t>(u.height()) *
                            (2 * (static_cast<std::size_t>(u.width()) / 2 + 1) + 4 * static_cast<std::size_t>(u.width()));
  SparseWriter writer(out, bound);
  out.row_start_.reserve(static_cast<std::size_t>(u.height()));
  for (int y = u.y0; y < u.y1; ++y) {
    SCRIM_CHECK(writer.start_row());
    RowCursor f(front, y), b(back, y);
    for (int x = u.x0; x < u.x1;) {
      int fe = 0, be = 0;
      const float *fp = nullptr, *bp = nullptr;
      const bool fa = f.at(x, u.x1, fe, fp), ba = b.at(x, u.x1, be, bp);
      const int end = std::min(fe, be), n = end - x;
      if (!fa && !ba) {
        SCRIM_CHECK(writer.transparent(n));
      } else {
        float* to = writer.active(n);
        SCRIM_CHECK(to != nullptr);
        if (fa && ba)
          blend_over(fp, bp, to, n, 1);
        else
          std::copy_n(fa ? fp : bp, 4 * n, to);
      }
      x = end;
    }
    writer.end_row();
  }
  writer.finish();
  return out;
}

}  // namespace scrim::image
