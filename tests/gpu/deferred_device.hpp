// DeferredDevice: a host device with a stream's timing, for testing on the CPU what a GPU's
// asynchrony demands. Every copy, fill and kernel is queued and runs only at synchronize(), as
// it may on a CUDA stream; freed memory is given back only then; fresh memory is NaN. A caller
// that sends, downloads or reuses device memory without synchronising first sees NaNs or stale
// pixels instead of its image — the bug CudaDevice would have on a GPU, found without one.
#pragma once

#include <cmath>
#include <functional>
#include <limits>
#include <vector>

#include "scrim/gpu/host_device.hpp"

namespace scrim::testing {

class DeferredDevice final : public gpu::Device {
 public:
  ~DeferredDevice() override { synchronize(); }

  gpu::DeviceInfo info() const override {
    gpu::DeviceInfo i = now_.info();
    i.kind = "deferred";
    i.name = "host memory, operations deferred to synchronize()";
    return i;
  }
  bool is_host() const override { return true; }
  bool mpi_can_take_device_pointers() const override { return true; }

  float* allocate(std::size_t floats) override {
    float* p = now_.allocate(floats);
    std::fill_n(p, floats, std::numeric_limits<float>::quiet_NaN());
    return p;
  }
  void free(float* p, std::size_t floats) noexcept override { freed_.push_back({p, floats}); }
  float* allocate_pinned(std::size_t floats) override { return allocate(floats); }
  void free_pinned(float* p, std::size_t floats) noexcept override { free(p, floats); }

  void copy_rows(float* dst, int64_t dp, const float* src, int64_t sp, int64_t w, int64_t rows, Copy kind) override {
    later([=, this] { now_.copy_rows(dst, dp, src, sp, w, rows, kind); });
  }
  void zero_rows(float* p, int64_t pitch, int64_t w, int64_t rows) override {
    later([=, this] { now_.zero_rows(p, pitch, w, rows); });
  }
  using Device::in_front;
  using Device::over;
  using Device::under;
  void over(const float* f, int64_t fp, const float* b, int64_t bp, float* o, int64_t op, int64_t w, int64_t rows) override {
    later([=, this] { now_.over(f, fp, b, bp, o, op, w, rows); });
  }
  void under(float* a, int64_t ap, const float* b, int64_t bp, int64_t w, int64_t rows) override {
    later([=, this] { now_.under(a, ap, b, bp, w, rows); });
  }
  void in_front(float* a, int64_t ap, const float* f, int64_t fp, int64_t w, int64_t rows) override {
    later([=, this] { now_.in_front(a, ap, f, fp, w, rows); });
  }
  void background(float* px, int64_t n, image::Rgba bg) override {
    later([=, this] { now_.background(px, n, bg); });
  }
  void strip_alpha(const float* rgba, float* rgb, int64_t n, image::Rgba bg) override {
    later([=, this] { now_.strip_alpha(rgba, rgb, n, bg); });
  }

  void synchronize() override {
    for (auto& op : queue_) op();
    queue_.clear();
    for (auto& [p, n] : freed_) {
      std::fill_n(p, n, std::numeric_limits<float>::quiet_NaN());  // a reader after the free sees it
      now_.free(p, n);
    }
    freed_.clear();
  }

 private:
  void later(std::function<void()> op) { queue_.push_back(std::move(op)); }
  gpu::HostDevice now_;
  std::vector<std::function<void()>> queue_;
  std::vector<std::pair<float*, std::size_t>> freed_;
};

}  // namespace scrim::testing
