#include "scrim/image/blend.hpp"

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

void accumulate_under(Image& acc, const Image& back, int threads) {
  SCRIM_CHECK_EQ(acc.width(), back.width());
  SCRIM_CHECK_EQ(acc.height(), back.height());
  const Rect& b = back.rect();
  SCRIM_CHECK(b.empty() || intersect(acc.rect(), b) == b);
  for (int y = b.y0; y < b.y1; ++y)
    blend_under(acc.row(y) + 4 * (b.x0 - acc.rect().x0), back.row(y), b.width(), threads);
}

void accumulate_in_front(Image& acc, const Image& front, int threads) {
  SCRIM_CHECK_EQ(acc.width(), front.width());
  SCRIM_CHECK_EQ(acc.height(), front.height());
  const Rect& f = front.rect();
  SCRIM_CHECK(f.empty() || intersect(acc.rect(), f) == f);
  for (int y = f.y0; y < f.y1; ++y)
    blend_in_front(acc.row(y) + 4 * (f.x0 - acc.rect().x0), front.row(y), f.width(), threads);
}

void copy_into(Image& dst, const Image& src) {
  const Rect& r = src.rect();
  SCRIM_CHECK(r.empty() || intersect(dst.rect(), r) == r);
  for (int y = r.y0; y < r.y1; ++y) std::copy_n(src.row(y), 4 * r.width(), dst.row(y) + 4 * (r.x0 - dst.rect().x0));
}

Image over(const Image& front, const Image& back, int threads) {
  SCRIM_CHECK_EQ(front.width(), back.width());
  SCRIM_CHECK_EQ(front.height(), back.height());
  Image out(front.width(), front.height(), bounding(front.rect(), back.rect()));
  copy_into(out, front);
  accumulate_under(out, back, threads);
  return out;
}

}  // namespace scrim::image
