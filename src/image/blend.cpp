#include "scrim/image/blend.hpp"

#include "scrim/base/simulation.hpp"

#include <omp.h>

#include <algorithm>

#include "scrim/base/error.hpp"

namespace scrim::image {

namespace {

// Below this many pixels a parallel region costs more than it saves.
constexpr int64_t kMinPixelsPerThread = 1 << 15;

int thread_count(int threads, int64_t n) {
  int t = threads > 0 ? threads : omp_get_max_threads();
  return static_cast<int>(std::clamp<int64_t>(n / kMinPixelsPerThread, 1, t));
}

// The loops below are written so that GCC vectorises them (one pixel = 4 lanes; alpha is
// broadcast within each pixel); see bench/blend_bench.cpp for their bandwidth.
inline void over_span(const float* __restrict front, const float* __restrict back,
                      float* __restrict out, int64_t n) {
#pragma omp simd
  for (int64_t i = 0; i < n; ++i) {
    float t = 1.0f - front[4 * i + 3];
    out[4 * i + 0] = front[4 * i + 0] + t * back[4 * i + 0];
    out[4 * i + 1] = front[4 * i + 1] + t * back[4 * i + 1];
    out[4 * i + 2] = front[4 * i + 2] + t * back[4 * i + 2];
    out[4 * i + 3] = front[4 * i + 3] + t * back[4 * i + 3];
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
    // Aliasing out with an input is allowed: each pixel reads its inputs before writing.
    const float* f = front + 4 * begin;
    const float* b = back + 4 * begin;
    float* o = out + 4 * begin;
    if (o == f || o == b) {
      for (int64_t i = 0; i < count; ++i) {
        float t = 1.0f - f[4 * i + 3];
        for (int c = 0; c < 4; ++c) o[4 * i + c] = f[4 * i + c] + t * b[4 * i + c];
      }
    } else {
      over_span(f, b, o, count);
    }
  });
}

void blend_under(float* acc, const float* back, int64_t n, int threads) {
  if (sim::timing_only()) return sim::charge_blend(n);  // simulation: the cost, not the pixels
  parallel_spans(n, threads, [=](int64_t begin, int64_t count) {
    float* __restrict a = acc + 4 * begin;
    const float* __restrict b = back + 4 * begin;
#pragma omp simd
    for (int64_t i = 0; i < count; ++i) {
      float t = 1.0f - a[4 * i + 3];
      a[4 * i + 0] += t * b[4 * i + 0];
      a[4 * i + 1] += t * b[4 * i + 1];
      a[4 * i + 2] += t * b[4 * i + 2];
      a[4 * i + 3] += t * b[4 * i + 3];
    }
  });
}

void blend_in_front(float* acc, const float* front, int64_t n, int threads) {
  if (sim::timing_only()) return sim::charge_blend(n);  // simulation: the cost, not the pixels
  parallel_spans(n, threads, [=](int64_t begin, int64_t count) {
    float* __restrict a = acc + 4 * begin;
    const float* __restrict f = front + 4 * begin;
#pragma omp simd
    for (int64_t i = 0; i < count; ++i) {
      float t = 1.0f - f[4 * i + 3];
      a[4 * i + 0] = f[4 * i + 0] + t * a[4 * i + 0];
      a[4 * i + 1] = f[4 * i + 1] + t * a[4 * i + 1];
      a[4 * i + 2] = f[4 * i + 2] + t * a[4 * i + 2];
      a[4 * i + 3] = f[4 * i + 3] + t * a[4 * i + 3];
    }
  });
}

void blend_background(float* px, int64_t n, Rgba bg, int threads) {
  if (sim::timing_only()) return sim::charge_blend(n);  // simulation: the cost, not the pixels
  parallel_spans(n, threads, [=](int64_t begin, int64_t count) {
    float* __restrict p = px + 4 * begin;
#pragma omp simd
    for (int64_t i = 0; i < count; ++i) {
      float t = 1.0f - p[4 * i + 3];
      p[4 * i + 0] += t * bg.r;
      p[4 * i + 1] += t * bg.g;
      p[4 * i + 2] += t * bg.b;
      p[4 * i + 3] += t * bg.a;
    }
  });
}

void strip_alpha(const float* rgba, float* rgb, int64_t n, Rgba bg, int threads) {
  if (sim::timing_only()) return sim::charge_blend(n);  // simulation: the cost, not the pixels
  parallel_spans(n, threads, [=](int64_t begin, int64_t count) {
    const float* __restrict c = rgba + 4 * begin;
    float* __restrict o = rgb + 3 * begin;
    for (int64_t i = 0; i < count; ++i) {
      const float t = 1 - c[4 * i + 3];
      o[3 * i + 0] = c[4 * i + 0] + t * bg.r;
      o[3 * i + 1] = c[4 * i + 1] + t * bg.g;
      o[3 * i + 2] = c[4 * i + 2] + t * bg.b;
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
