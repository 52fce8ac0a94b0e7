#include "scrim/gpu/host_device.hpp"

#include <cstdlib>
#include <cstring>
#include <new>

#include "blend_kernels.hpp"

namespace scrim::gpu {

namespace {

Pixel load(const float* p) { return {p[0], p[1], p[2], p[3]}; }
void store(float* p, Pixel v) { p[0] = v.r, p[1] = v.g, p[2] = v.b, p[3] = v.a; }
Pixel colour(image::Rgba c) { return {c.r, c.g, c.b, c.a}; }

}  // namespace

DeviceInfo HostDevice::info() const { return DeviceInfo{"host", "host memory", "", "", 0, 0}; }

float* HostDevice::allocate(std::size_t floats) {
  // 256-byte aligned like cudaMalloc; aligned_alloc wants a multiple of the alignment.
  const std::size_t bytes = (floats * sizeof(float) + 255) / 256 * 256;
  void* p = std::aligned_alloc(256, bytes ? bytes : 256);
  if (!p) throw std::bad_alloc();
  return static_cast<float*>(p);
}

void HostDevice::free(float* p, std::size_t) noexcept { std::free(p); }

void HostDevice::copy_rows(float* dst, int64_t dst_pitch, const float* src, int64_t src_pitch, int64_t width,
                           int64_t rows, Copy) {
  for (int64_t y = 0; y < rows; ++y)
    std::memcpy(dst + y * dst_pitch, src + y * src_pitch, static_cast<std::size_t>(width) * sizeof(float));
}

void HostDevice::zero_rows(float* p, int64_t pitch, int64_t width, int64_t rows) {
  for (int64_t y = 0; y < rows; ++y) std::memset(p + y * pitch, 0, static_cast<std::size_t>(width) * sizeof(float));
}

void HostDevice::over(const float* front, int64_t front_pitch, const float* back, int64_t back_pitch, float* out,
                      int64_t out_pitch, int64_t width, int64_t rows) {
  for (int64_t y = 0; y < rows; ++y) {
    const float* f = front + 4 * y * front_pitch;
    const float* b = back + 4 * y * back_pitch;
    float* o = out + 4 * y * out_pitch;
    for (int64_t x = 0; x < width; ++x) store(o + 4 * x, gpu::over(load(f + 4 * x), load(b + 4 * x)));
  }
}

void HostDevice::under(float* acc, int64_t acc_pitch, const float* back, int64_t back_pitch, int64_t width,
                       int64_t rows) {
  for (int64_t y = 0; y < rows; ++y) {
    float* a = acc + 4 * y * acc_pitch;
    const float* b = back + 4 * y * back_pitch;
    for (int64_t x = 0; x < width; ++x) store(a + 4 * x, gpu::under(load(a + 4 * x), load(b + 4 * x)));
  }
}

void HostDevice::in_front(float* acc, int64_t acc_pitch, const float* front, int64_t front_pitch, int64_t width,
                          int64_t rows) {
  for (int64_t y = 0; y < rows; ++y) {
    float* a = acc + 4 * y * acc_pitch;
    const float* f = front + 4 * y * front_pitch;
    for (int64_t x = 0; x < width; ++x) store(a + 4 * x, gpu::in_front(load(a + 4 * x), load(f + 4 * x)));
  }
}

void HostDevice::background(float* px, int64_t n, image::Rgba bg) {
  const Pixel c = colour(bg);
  for (int64_t i = 0; i < n; ++i) store(px + 4 * i, gpu::background(load(px + 4 * i), c));
}

void HostDevice::strip_alpha(const float* rgba, float* rgb, int64_t n, image::Rgba bg) {
  const Pixel c = colour(bg);
  for (int64_t i = 0; i < n; ++i) {
    const Rgb v = gpu::strip_alpha(load(rgba + 4 * i), c);
    rgb[3 * i + 0] = v.r, rgb[3 * i + 1] = v.g, rgb[3 * i + 2] = v.b;
  }
}

}  // namespace scrim::gpu
