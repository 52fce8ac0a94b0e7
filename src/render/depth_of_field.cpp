#include "scrim/render/depth_of_field.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <optional>

#include "scrim/base/aligned_buffer.hpp"
#include "scrim/base/error.hpp"
#include "scrim/image/blend.hpp"

namespace scrim::render {

double circle_of_confusion_px(const scene::Camera& camera, const Lens& lens, double depth) {
  if (!(lens.aperture > 0)) return 0;
  const double pixel_on_focal_plane =
      camera.orthographic() ? camera.ortho_height() / camera.height()
                            : 2 * lens.focal_depth * std::tan(camera.fov_deg() * std::numbers::pi / 360) / camera.height();
  if (camera.orthographic())
    return lens.aperture * std::fabs(depth - lens.focal_depth) / lens.focal_depth / pixel_on_focal_plane;
  // Points at or behind the eye are not imaged; the nearest slice sits at depth ≥ Δs anyway.
  const double z = std::max(depth, 1e-9 * lens.focal_depth);
  return lens.aperture * std::fabs(z - lens.focal_depth) / z / pixel_on_focal_plane;
}

double blur_variance_px2(const scene::Camera& camera, const Lens& lens, double depth) {
  const double c = circle_of_confusion_px(camera, lens, depth);
  return c * c / 16;
}

std::vector<Slab> plan_slabs(const scene::Camera& camera, const Lens& lens, double spacing, Slices planes,
                             double quantum) {
  std::vector<Slab> out;
  auto sigma = [&](int64_t j) { return std::sqrt(blur_variance_px2(camera, lens, static_cast<double>(j) * spacing)); };
  auto in_front = [&](int64_t j) { return static_cast<double>(j) * spacing < lens.focal_depth; };
  // Consecutive slices from `start` toward the focal plane (step ±1) while σ stays within
  // `quantum` of the start's; `stop` is one past the last slice of the part.
  auto group = [&](int64_t start, int64_t stop, int step, bool front) {
    std::vector<Slab> part;
    for (int64_t j = start; j != stop;) {
      const double s0 = sigma(j);
      double sum = 0;
      int64_t k = j, count = 0;
      for (; k != stop && (count == 0 || s0 - sigma(k) <= quantum); k += step, ++count) sum += sigma(k);
      Slab s;
      s.front = front;
      s.slices = step > 0 ? Slices{j, k} : Slices{k + 1, j + 1};
      s.variance = std::pow(sum / static_cast<double>(count), 2);
      part.push_back(s);
      j = k;
    }
    for (std::size_t i = 0; i < part.size(); ++i)
      part[i].blur_after = std::max(0.0, part[i].variance - (i + 1 < part.size() ? part[i + 1].variance : 0.0));
    out.insert(out.end(), part.begin(), part.end());
  };
  if (planes.first >= planes.last) return out;
  int64_t split = planes.first;  // first plane at or behind the focal plane
  while (split < planes.last && in_front(split)) ++split;
  group(planes.first, split, +1, true);
  group(planes.last - 1, split - 1, -1, false);
  return out;
}

int blur_margin(const std::vector<Slab>& slabs) {
  double v = 0;
  for (const Slab& s : slabs) v = std::max(v, s.variance);
  return v > 0 ? static_cast<int>(std::ceil(3 * std::sqrt(v))) + 1 : 0;
}

std::vector<float> blur_kernel(double variance) {
  if (!(variance > 0)) return {1.0f};
  if (variance <= 0.5)
    return {static_cast<float>(variance / 2), static_cast<float>(1 - variance), static_cast<float>(variance / 2)};
  const int radius = static_cast<int>(std::ceil(3 * std::sqrt(variance)));
  auto kernel_for = [&](double sigma, std::vector<double>& w) {
    w.assign(static_cast<std::size_t>(2 * radius + 1), 0);
    double sum = 0, second = 0;
    for (int k = -radius; k <= radius; ++k) sum += w[static_cast<std::size_t>(k + radius)] = std::exp(-k * k / (2 * sigma * sigma));
    for (int k = -radius; k <= radius; ++k) second += k * k * (w[static_cast<std::size_t>(k + radius)] /= sum);
    return second;  // the kernel's variance
  };
  // The truncated, sampled Gaussian's variance grows monotonically with σ: bisect for it.
  std::vector<double> w;
  double lo = 0.5 * std::sqrt(variance), hi = 2 * std::sqrt(variance);
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (kernel_for(mid, w) < variance ? lo : hi) = mid;
  }
  kernel_for(0.5 * (lo + hi), w);
  return std::vector<float>(w.begin(), w.end());
}

void gaussian_blur(image::Image& image, Rect& area, double variance, int threads) {
  area = intersect(area, image.full_rect());
  if (!(variance > 0) || area.empty()) return;
  if (image.rect() != image.full_rect()) throw InternalError("gaussian_blur needs a full-screen image");
  const std::vector<float> kernel = blur_kernel(variance);
  const int radius = static_cast<int>(kernel.size() / 2);
  const Rect out = intersect(Rect{area.x0 - radius, area.y0 - radius, area.x1 + radius, area.y1 + radius}, image.full_rect());
  const int64_t ow = out.width();
  AlignedBuffer<float> tmp(static_cast<std::size_t>(4 * ow * area.height()));
  if (threads <= 0) threads = omp_get_max_threads();
  // Horizontal: the rows of `area`, spread over the columns of `out`.
#pragma omp parallel for schedule(static) num_threads(threads)
  for (int y = area.y0; y < area.y1; ++y) {
    float* dst = tmp.data() + 4 * ow * (y - area.y0);
    std::fill(dst, dst + 4 * ow, 0.0f);
    const float* src = image.row(y);
    for (int k = -radius; k <= radius; ++k) {
      const float w = kernel[static_cast<std::size_t>(k + radius)];
      const int x_lo = std::max(out.x0, area.x0 + k), x_hi = std::min(out.x1, area.x1 + k);
      float* d = dst + 4 * (x_lo - out.x0);
      const float* s = src + 4 * (x_lo - k);
      for (int64_t i = 0; i < 4 * int64_t{x_hi - x_lo}; ++i) d[i] = std::fma(w, s[i], d[i]);
    }
  }
  // Vertical: every row of `out` from the rows of `area`.
#pragma omp parallel for schedule(static) num_threads(threads)
  for (int y = out.y0; y < out.y1; ++y) {
    float* dst = image.row(y) + 4 * out.x0;
    std::fill(dst, dst + 4 * ow, 0.0f);
    for (int k = -radius; k <= radius; ++k) {
      const int from = y - k;
      if (from < area.y0 || from >= area.y1) continue;
      const float w = kernel[static_cast<std::size_t>(k + radius)];
      const float* s = tmp.data() + 4 * ow * (from - area.y0);
      for (int64_t i = 0; i < 4 * ow; ++i) dst[i] = std::fma(w, s[i], dst[i]);
    }
  }
  area = out;
}

DepthOfFieldAccumulator::DepthOfFieldAccumulator(int width, int height, int threads)
    : front_(width, height), back_(width, height), threads_(threads) {}

void DepthOfFieldAccumulator::add(const Slab& slab, const image::Image& part) {
  image::Image& acc = slab.front ? front_ : back_;
  Rect& area = slab.front ? front_area_ : back_area_;
  if (!part.rect().empty()) {
    // Front part: what is accumulated lies in front of the new slab; back part: behind it.
    if (slab.front)
      image::accumulate_under(acc, part, threads_);
    else
      image::accumulate_in_front(acc, part, threads_);
    area = area.empty() ? part.rect() : bounding(area, part.rect());
  }
  if (!area.empty()) gaussian_blur(acc, area, slab.blur_after, threads_);
}

std::vector<uint8_t> DepthOfFieldAccumulator::hidden(bool front, double threshold, int reach) const {
  if (!(threshold < 1)) return {};
  const int w = front_.width(), h = front_.height();
  std::vector<uint8_t> mask(static_cast<std::size_t>(w) * h, 0);
  bool any = false;
  for (int y = front_area_.y0; y < front_area_.y1; ++y) {
    const float* p = front_.row(y);
    for (int x = front_area_.x0; x < front_area_.x1; ++x)
      if (p[4 * x + 3] >= threshold) mask[static_cast<std::size_t>(y) * w + x] = 1, any = true;
  }
  if (!any) return {};
  if (front || reach <= 0) return mask;
  // Erode by `reach` (a square): hidden only where every pixel within reach is. Separable: the
  // distance along the row to the nearest open pixel, then the same over the column.
  auto erode_line = [&](std::vector<uint8_t>& m, int n, int64_t stride, int64_t start) {
    std::vector<int> open_before(static_cast<std::size_t>(n)), open_after(static_cast<std::size_t>(n));
    int last = -1000000;
    for (int i = 0; i < n; ++i) open_before[static_cast<std::size_t>(i)] = (m[static_cast<std::size_t>(start + i * stride)] ? last : (last = i));
    last = 1000000;
    for (int i = n - 1; i >= 0; --i) open_after[static_cast<std::size_t>(i)] = (m[static_cast<std::size_t>(start + i * stride)] ? last : (last = i));
    for (int i = 0; i < n; ++i)
      m[static_cast<std::size_t>(start + i * stride)] =
          i - open_before[static_cast<std::size_t>(i)] > reach && open_after[static_cast<std::size_t>(i)] - i > reach;
  };
  // Beyond the canvas nothing is rendered, so the edge counts as hidden.
  for (int y = 0; y < h; ++y) erode_line(mask, w, 1, int64_t{y} * w);
  for (int x = 0; x < w; ++x) erode_line(mask, h, w, x);
  return mask;
}

image::Image DepthOfFieldAccumulator::finish() {
  image::accumulate_under(front_, back_, threads_);
  return std::move(front_);
}

image::Image render_depth_of_field(const scene::Camera& camera, const Lens& lens, double spacing, Slices planes,
                                   double quantum, const DofLayer& layer, double threshold, bool accumulate, int threads,
                                   int* slabs_used) {
  if (!camera.orthographic()) planes.first = std::max<int64_t>(planes.first, 1);  // nothing at the eye
  const std::vector<Slab> slabs = plan_slabs(camera, lens, spacing, planes, quantum);
  if (slabs_used) *slabs_used = static_cast<int>(slabs.size());
  // A canvas wider than the image by the blur's reach, so that material just outside the view
  // blurs into it as it would through a real lens.
  const int margin = blur_margin(slabs);
  const scene::Camera canvas = camera.expanded(margin);
  std::optional<DepthOfFieldAccumulator> acc;
  if (accumulate) acc.emplace(canvas.width(), canvas.height(), threads);
  std::vector<uint8_t> hidden;
  bool back_started = false;
  for (const Slab& slab : slabs) {
    // The front part's mask changes with every slab; the back part's is made once, from the
    // finished front, eroded by the largest blur reach of the back.
    if (acc && (slab.front || !back_started)) hidden = acc->hidden(slab.front, threshold, margin);
    back_started = back_started || !slab.front;
    const image::Image part = layer(slab, canvas, hidden);
    if (acc) acc->add(slab, part);
  }
  if (!acc) return {};
  const image::Image whole = acc->finish();
  image::Image out(camera.width(), camera.height());
  for (int y = 0; y < camera.height(); ++y)
    std::memcpy(out.row(y), whole.row(y + margin) + 4 * margin, sizeof(float) * 4 * static_cast<std::size_t>(camera.width()));
  return out;
}

image::Image render_thin_lens(const scene::Camera& camera, const Lens& lens, int samples,
                              const std::function<image::Image(const scene::Camera&)>& view, bool accumulate) {
  image::Image sum;
  if (accumulate) sum = image::Image(camera.width(), camera.height());
  for (int i = 0; i < samples; ++i) {
    const auto [lx, ly] = lens_point(i, samples, lens.aperture);
    const image::Image one = view(camera.through_lens(lx, ly, lens.focal_depth));
    if (!accumulate) continue;
    const image::Image full = one.rect() == one.full_rect() ? one : one.expanded();
    std::span<float> s = sum.floats();
    std::span<const float> o = full.floats();
    for (std::size_t k = 0; k < s.size(); ++k) s[k] += o[k];
  }
  if (accumulate)
    for (float& v : sum.floats()) v /= static_cast<float>(samples);
  return sum;
}

std::pair<double, double> lens_point(int i, int n, double aperture) {
  const double golden = std::numbers::pi * (3 - std::sqrt(5.0));
  const double r = 0.5 * aperture * std::sqrt((i + 0.5) / n), theta = i * golden;
  return {r * std::cos(theta), r * std::sin(theta)};
}

}  // namespace scrim::render
