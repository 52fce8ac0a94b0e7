#include "scrim/image/blend.hpp"

#include "scrim/base/simulation.hpp"

#include <omp.h>

#include <algorithm>
#include <cstring>

#include "scrim/base/error.hpp"

namespace scrim::image {

namespace {

// Below this many pixels a parallel region costs more than it saves.
constexpr int64_t kMinPixelsPerThread = 1 << 15;

int thread_count(int threads, int64_t n) {
  int t = threads > 0 ? threads : omp_get_max_threads();
  return static_cast<int>(std::clamp<int64_t>(n / kMinPixelsPerThread, 1, t));
}

// Four pixels at a time, as one vector of 16 floats (GCC's and Clang's vector extensions:
// AVX-512 holds it in one register, AVX2 in two, SSE in four), each pixel's alpha spread over its
// four lanes by one shuffle. Written plainly, as `a[c] += t * b[c]` over the channels, GCC
// vectorised these loops by splitting the pixels into channels and back, at about ten cycles a
// pixel: slower than memory, so that blending in cache gained nothing (BENCHMARKS.md, issue 30).
// The arithmetic is the scalar loop's, lane by lane (one multiply-add a channel, contracted or
// not as the scalar one is), so the pixels are the same to the bit.
// (The vectors never cross a call that is not inlined, so how they are passed does not matter.)
#pragma GCC diagnostic ignored "-Wpsabi"
typedef float Pixels4 __attribute__((vector_size(64)));
constexpr int64_t kVectorPixels = 4;

inline Pixels4 load4(const float* p) {
  Pixels4 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void store4(float* p, Pixels4 v) { std::memcpy(p, &v, sizeof v); }
// 1 − alpha of each pixel, in all four of its lanes.
inline Pixels4 transparency(Pixels4 v) {
  return 1.0f - __builtin_shufflevector(v, v, 3, 3, 3, 3, 7, 7, 7, 7, 11, 11, 11, 11, 15, 15, 15, 15);
}

// out = front over back, n pixels; out may be front or back (each vector of pixels, and in the
// tail each pixel, is read before it is written).
inline void over_span(const float* front, const float* back, float* out, int64_t n) {
  int64_t i = 0;
  for (; i + kVectorPixels <= n; i += kVectorPixels) {
    const Pixels4 f = load4(front + 4 * i);
    store4(out + 4 * i, f + transparency(f) * load4(back + 4 * i));
  }
  for (; i < n; ++i) {
    const float t = 1.0f - front[4 * i + 3];
    for (int c = 0; c < 4; ++c) out[4 * i + c] = front[4 * i + c] + t * back[4 * i + c];
  }
}

template <typename Kernel>
void parallel_spans(int64_t n, int threads, Kernel kernel) {
  int t = thread_count(threads, n);
  if (t == 1) {
    kernel(int64_t{0}, n);
    return;
  }
#pragma omp parallel num_threads(t)
  {
    int id = omp_get_thread_num(), count = omp_get_num_threads();
    // Chunks on 16-pixel (256-byte) boundaries keep every thread on its own cache lines.
    int64_t chunk = (n + count - 1) / count;
    chunk = (chunk + 15) / 16 * 16;
    int64_t begin = std::min(n, id * chunk), end = std::min(n, begin + chunk);
    if (begin < end) kernel(begin, end - begin);
  }
}

}  // namespace

void blend_over(const float* front, const float* back, float* out, int64_t n, int threads) {
  if (sim::timing_only()) return sim::charge_blend(n);  // simulation: the cost, not the pixels
  parallel_spans(n, threads, [=](int64_t begin, int64_t count) {
    over_span(front + 4 * begin, back + 4 * begin, out + 4 * begin, count);
  });
}

// Accumulating is over with the output on one of its inputs.
void blend_under(float* acc, const float* back, int64_t n, int threads) {
  if (sim::timing_only()) return sim::charge_blend(n);  // simulation: the cost, not the pixels
  parallel_spans(n, threads, [=](int64_t begin, int64_t count) {
    over_span(acc + 4 * begin, back + 4 * begin, acc + 4 * begin, count);
  });
}

void blend_in_front(float* acc, const float* front, int64_t n, int threads) {
  if (sim::timing_only()) return sim::charge_blend(n);  // simulation: the cost, not the pixels
  parallel_spans(n, threads, [=](int64_t begin, int64_t count) {
    over_span(front + 4 * begin, acc + 4 * begin, acc + 4 * begin, count);
  });
}

void blend_background(float* px, int64_t n, Rgba bg, int threads) {
  if (sim::timing_only()) return sim::charge_blend(n);  // simulation: the cost, not the pixels
  const float colour[4] = {bg.r, bg.g, bg.b, bg.a};
  const Pixels4 background = {bg.r, bg.g, bg.b, bg.a, bg.r, bg.g, bg.b, bg.a, bg.r, bg.g, bg.b, bg.a, bg.r, bg.g, bg.b, bg.a};
  parallel_spans(n, threads, [=](int64_t begin, int64_t count) {
    float* p = px + 4 * begin;
    int64_t i = 0;
    for (; i + kVectorPixels <= count; i += kVectorPixels) {
      const Pixels4 v = load4(p + 4 * i);
      store4(p + 4 * i, v + transparency(v) * background);
    }
    for (; i < count; ++i) {
      const float t = 1.0f - p[4 * i + 3];
      for (int c = 0; c < 4; ++c) p[4 * i + c] += t * colour[c];
    }
  });
}

void strip_alpha(const float* rgba, float* rgb, int64_t n, Rgba bg, int threads) {
  if (sim::timing_only()) return sim::charge_blend(n);  // simulation: the cost, not the pixels
  const float colour[3] = {bg.r, bg.g, bg.b};
  const Pixels4 background = {bg.r, bg.g, bg.b, 0, bg.r, bg.g, bg.b, 0, bg.r, bg.g, bg.b, 0, bg.r, bg.g, bg.b, 0};
  parallel_spans(n, threads, [=](int64_t begin, int64_t count) {
    const float* c = rgba + 4 * begin;
    float* o = rgb + 3 * begin;
    int64_t i = 0;
    for (; i + kVectorPixels <= count; i += kVectorPixels) {
      const Pixels4 v = load4(c + 4 * i);
      const Pixels4 out = v + transparency(v) * background;
      const Pixels4 packed = __builtin_shufflevector(out, out, 0, 1, 2, 4, 5, 6, 8, 9, 10, 12, 13, 14, 0, 0, 0, 0);
      std::memcpy(o + 3 * i, &packed, 12 * sizeof(float));  // the three colours of four pixels
    }
    for (; i < count; ++i) {
      const float t = 1 - c[4 * i + 3];
      for (int ch = 0; ch < 3; ++ch) o[3 * i + ch] = c[4 * i + ch] + t * colour[ch];
    }
  });
}

namespace {

// Runs row(y, 1) for every row of `rect`, on up to `threads` threads when the rect is large
// enough: the row kernels then run single-threaded, one row per call.
template <typename Row>
void parallel_rows(const Rect& rect, int threads, Row row) {
  const int t = thread_count(threads, rect.area());
  if (t == 1) {
    for (int y = rect.y0; y < rect.y1; ++y) row(y, threads);
    return;
  }
#pragma omp parallel for num_threads(t) schedule(static)
  for (int y = rect.y0; y < rect.y1; ++y) row(y, 1);
}

}  // namespace

void accumulate_under(Image& acc, const Image& back, int threads) {
  if (sim::timing_only()) return sim::charge_blend(back.rect().area());  // simulation: the cost, not the pixels
  SCRIM_CHECK_EQ(acc.width(), back.width());
  SCRIM_CHECK_EQ(acc.height(), back.height());
  const Rect& b = back.rect();
  SCRIM_CHECK(b.empty() || intersect(acc.rect(), b) == b);
  parallel_rows(b, threads, [&](int y, int t) {
    blend_under(acc.row(y) + 4 * (b.x0 - acc.rect().x0), back.row(y), b.width(), t);
  });
}

void accumulate_in_front(Image& acc, const Image& front, int threads) {
  if (sim::timing_only()) return sim::charge_blend(front.rect().area());  // simulation: the cost, not the pixels
  SCRIM_CHECK_EQ(acc.width(), front.width());
  SCRIM_CHECK_EQ(acc.height(), front.height());
  const Rect& f = front.rect();
  SCRIM_CHECK(f.empty() || intersect(acc.rect(), f) == f);
  parallel_rows(f, threads, [&](int y, int t) {
    blend_in_front(acc.row(y) + 4 * (f.x0 - acc.rect().x0), front.row(y), f.width(), t);
  });
}

Image over_parts(const Image& front, const Rect& front_rect, const Image& back, const Rect& back_rect, int threads) {
  SCRIM_CHECK_EQ(front.width(), back.width());
  SCRIM_CHECK_EQ(front.height(), back.height());
  SCRIM_CHECK(front_rect.empty() || intersect(front.rect(), front_rect) == front_rect);
  SCRIM_CHECK(back_rect.empty() || intersect(back.rect(), back_rect) == back_rect);
  const Rect u = bounding(front_rect, back_rect);
  Image out(front.width(), front.height(), u, Image::Uninitialised{});
  if (sim::timing_only()) {  // simulation: the cost, not the pixels
    sim::charge_blend(intersect(front_rect, back_rect).area());
    return out;
  }
  parallel_rows(u, threads, [&](int y, int t) {
    float* o = out.row(y);
    const bool f_row = y >= front_rect.y0 && y < front_rect.y1, b_row = y >= back_rect.y0 && y < back_rect.y1;
    const int fx0 = f_row ? front_rect.x0 : u.x1, fx1 = f_row ? front_rect.x1 : u.x1;
    const int bx0 = b_row ? back_rect.x0 : u.x1, bx1 = b_row ? back_rect.x1 : u.x1;
    // The row splits where either part starts or ends; each segment is both, one or neither.
    int cuts[6] = {u.x0, fx0, fx1, bx0, bx1, u.x1};
    std::sort(cuts, cuts + 6);
    for (int c = 0; c < 5; ++c) {
      const int a = std::max(cuts[c], u.x0), b = std::min(cuts[c + 1], u.x1);
      if (a >= b) continue;
      const bool in_f = a >= fx0 && a < fx1, in_b = a >= bx0 && a < bx1;
      float* dst = o + 4 * (a - u.x0);
      const float* fp = in_f ? front.row(y) + 4 * (a - front.rect().x0) : nullptr;
      const float* bp = in_b ? back.row(y) + 4 * (a - back.rect().x0) : nullptr;
      if (in_f && in_b)
        blend_over(fp, bp, dst, b - a, t);
      else if (in_f || in_b)
        std::copy_n(in_f ? fp : bp, 4 * (b - a), dst);
      else
        std::fill_n(dst, 4 * (b - a), 0.0f);
    }
  });
  return out;
}

void copy_into(Image& dst, const Image& src) {
  if (sim::timing_only()) return;  // simulation: shared garbage pixels, nothing to copy
  const Rect& r = src.rect();
  SCRIM_CHECK(r.empty() || intersect(dst.rect(), r) == r);
  for (int y = r.y0; y < r.y1; ++y) std::copy_n(src.row(y), 4 * r.width(), dst.row(y) + 4 * (r.x0 - dst.rect().x0));
}

Image over(const Image& front, const Image& back, int threads) {
  return over_parts(front, front.rect(), back, back.rect(), threads);
}

}  // namespace scrim::image
