// HostDevice: the Device whose memory is host memory and whose kernels are the bodies of
// blend_kernels.hpp in plain loops. Everything runs at once (there is no stream), so
// synchronize() has nothing to wait for. The CPU tests run the GPU compositor on it; it is not
// meant to be fast (image/blend.cpp is the CPU's fast path).
#pragma once

#include "scrim/gpu/device.hpp"

namespace scrim::gpu {

class HostDevice final : public Device {
 public:
  DeviceInfo info() const override;
  bool is_host() const override { return true; }
  bool mpi_can_take_device_pointers() const override { return true; }

  float* allocate(std::size_t floats) override;
  void free(float* p, std::size_t floats) noexcept override;
  float* allocate_pinned(std::size_t floats) override { return allocate(floats); }
  void free_pinned(float* p, std::size_t floats) noexcept override { free(p, floats); }

  void copy_rows(float* dst, int64_t dst_pitch, const float* src, int64_t src_pitch, int64_t width, int64_t rows,
                 Copy kind) override;
  void zero_rows(float* p, int64_t pitch, int64_t width, int64_t rows) override;

  using Device::in_front;
  using Device::over;
  using Device::under;
  void over(const float* front, int64_t front_pitch, const float* back, int64_t back_pitch, float* out,
            int64_t out_pitch, int64_t width, int64_t rows) override;
  void under(float* acc, int64_t acc_pitch, const float* back, int64_t back_pitch, int64_t width, int64_t rows) override;
  void in_front(float* acc, int64_t acc_pitch, const float* front, int64_t front_pitch, int64_t width,
                int64_t rows) override;
  void background(float* px, int64_t n, image::Rgba bg) override;
  void strip_alpha(const float* rgba, float* rgb, int64_t n, image::Rgba bg) override;

  void synchronize() override {}
};

}  // namespace scrim::gpu
