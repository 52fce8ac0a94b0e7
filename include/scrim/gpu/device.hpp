// Device: where the pixels of GPU compositing live and are blended (dissertation ch. 5.2.2:
// "the only changes needed are blending and memory allocation"). Two implementations:
//   - HostDevice (host_device.hpp): plain host memory, the kernels of blend_kernels.hpp run in
//     loops. Always built; the CPU tests run the GPU compositor on it.
//   - CudaDevice (cuda_device.cu): CUDA device memory, the same kernel bodies as CUDA kernels on
//     one stream. Built with -DSCRIM_WITH_CUDA=ON.
//
// Every operation is ordered on the device's one stream: copies and kernels run in the order
// they were issued, and synchronize() waits for all of them. Memory a caller hands to MPI, or
// reads on the host, is ready only after synchronize(). Freed blocks may be reused by later
// allocations only after a synchronize() (the CUDA device caches them until then), so that a
// buffer still read by a queued kernel is never handed out again.
//
// Pointers are float* throughout: pixels are 4 floats (RGBA) or 3 (RGB); pitches count pixels.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "scrim/image/image.hpp"

namespace scrim::gpu {

// What a device is, for reports.
struct DeviceInfo {
  std::string kind;              // "host" or "cuda"
  std::string name;              // the GPU's name ("NVIDIA H100 80GB HBM3"), or "host memory"
  std::string driver_version;    // CUDA driver ("12.4"), empty for the host
  std::string runtime_version;   // CUDA runtime scrim was built with, empty for the host
  double peak_bandwidth_gbs = 0; // memory clock · bus width · 2 (DDR), GB/s; 0 when unknown
  int64_t memory_bytes = 0;
};

class Device {
 public:
  enum class Copy { HostToDevice, DeviceToHost, DeviceToDevice };

  virtual ~Device() = default;
  Device() = default;
  Device(const Device&) = delete;
  Device& operator=(const Device&) = delete;

  virtual DeviceInfo info() const = 0;
  // True when device memory is host memory (HostDevice).
  virtual bool is_host() const = 0;
  // Whether MPI may be handed device pointers to send from and receive into (CUDA-aware MPI, or
  // host memory); otherwise messages are staged through pinned host buffers.
  virtual bool mpi_can_take_device_pointers() const = 0;
  // The native stream (cudaStream_t) for interop with other CUDA code; null for the host.
  virtual void* native_stream() const { return nullptr; }

  // Device memory for `floats` floats, 256-byte aligned, uninitialised.
  virtual float* allocate(std::size_t floats) = 0;
  virtual void free(float* p, std::size_t floats) noexcept = 0;
  // Page-locked host memory (for staging transfers), uninitialised.
  virtual float* allocate_pinned(std::size_t floats) = 0;
  virtual void free_pinned(float* p, std::size_t floats) noexcept = 0;

  // `rows` rows of `width` floats, rows dst_pitch and src_pitch floats apart. Asynchronous.
  virtual void copy_rows(float* dst, int64_t dst_pitch, const float* src, int64_t src_pitch, int64_t width, int64_t rows,
                         Copy kind) = 0;
  void copy(float* dst, const float* src, int64_t floats, Copy kind) { copy_rows(dst, floats, src, floats, floats, 1, kind); }
  // Zeroes `rows` rows of `width` floats, rows `pitch` floats apart. Asynchronous.
  virtual void zero_rows(float* p, int64_t pitch, int64_t width, int64_t rows) = 0;

  // The blend kernels of blend_kernels.hpp over `rows` rows of `width` RGBA pixels, each
  // operand's rows its own pitch (in pixels) apart. Asynchronous.
  // out = front over back (out may alias front or back).
  virtual void over(const float* front, int64_t front_pitch, const float* back, int64_t back_pitch, float* out,
                    int64_t out_pitch, int64_t width, int64_t rows) = 0;
  // acc = acc over back.
  virtual void under(float* acc, int64_t acc_pitch, const float* back, int64_t back_pitch, int64_t width, int64_t rows) = 0;
  // acc = front over acc.
  virtual void in_front(float* acc, int64_t acc_pitch, const float* front, int64_t front_pitch, int64_t width,
                        int64_t rows) = 0;
  // px = px over the background colour, `n` contiguous pixels.
  virtual void background(float* px, int64_t n, image::Rgba bg) = 0;
  // rgb = RGB of (rgba over the opaque background), `n` contiguous pixels: 4 floats in, 3 out.
  virtual void strip_alpha(const float* rgba, float* rgb, int64_t n, image::Rgba bg) = 0;

  // Waits until everything issued so far has finished.
  virtual void synchronize() = 0;

  // Contiguous forms.
  void over(const float* front, const float* back, float* out, int64_t n) { over(front, n, back, n, out, n, n, 1); }
  void under(float* acc, const float* back, int64_t n) { under(acc, n, back, n, n, 1); }
  void in_front(float* acc, const float* front, int64_t n) { in_front(acc, n, front, n, n, 1); }
};

// Floats from a Device — its own memory, or page-locked host memory (Pinned) — freed on
// destruction; movable, not copyable.
template <bool Pinned>
class DeviceAllocation {
 public:
  DeviceAllocation() = default;
  DeviceAllocation(Device& d, std::size_t floats)
      : device_(&d), data_(floats ? (Pinned ? d.allocate_pinned(floats) : d.allocate(floats)) : nullptr), size_(floats) {}
  ~DeviceAllocation() { reset(); }
  DeviceAllocation(DeviceAllocation&& o) noexcept : device_(o.device_), data_(o.data_), size_(o.size_) { o.release(); }
  DeviceAllocation& operator=(DeviceAllocation&& o) noexcept {
    if (this != &o) {
      reset();
      device_ = o.device_, data_ = o.data_, size_ = o.size_;
      o.release();
    }
    return *this;
  }
  float* data() const { return data_; }
  std::size_t size() const { return size_; }
  void reset() noexcept {
    if (data_) Pinned ? device_->free_pinned(data_, size_) : device_->free(data_, size_);
    release();
  }

 private:
  void release() { data_ = nullptr, size_ = 0; }
  Device* device_ = nullptr;
  float* data_ = nullptr;
  std::size_t size_ = 0;
};
using DeviceBuffer = DeviceAllocation<false>;  // device memory
using PinnedBuffer = DeviceAllocation<true>;   // page-locked host memory, for staged messages

// An image (premultiplied RGBA float32, stored inside its active rect, rows contiguous) whose
// pixels are in device memory: image::Image's layout, so that pieces are rows of it. Either owns
// its pixels or views memory it does not own (a GL buffer mapped into CUDA, gl_interop.hpp).
class DeviceImage {
 public:
  DeviceImage() = default;
  // Uninitialised pixels for `rect` (clipped to the screen).
  DeviceImage(Device& d, int width, int height, Rect rect);
  // A view of rect.area() RGBA pixels at `pixels`, which must outlive it.
  static DeviceImage view(Device& d, int width, int height, Rect rect, float* pixels);
  // Copies a host image to the device (asynchronous: `host` must live until a synchronize()).
  static DeviceImage upload(Device& d, const image::Image& host);
  // The pixels, copied to the host (synchronises).
  image::Image download() const;

  Device* device() const { return device_; }
  int width() const { return width_; }
  int height() const { return height_; }
  const Rect& rect() const { return rect_; }
  int64_t pixel_count() const { return rect_.area(); }
  float* data() const { return data_; }
  // Row y of the rect (4 floats a pixel, from x0); y must lie in the rect.
  float* row(int y) const { return data_ + 4 * int64_t{y - rect_.y0} * rect_.width(); }
  // The pixel at (x, y) of the rect.
  float* at(int x, int y) const { return row(y) + 4 * int64_t{x - rect_.x0}; }

 private:
  Device* device_ = nullptr;
  int width_ = 0, height_ = 0;
  Rect rect_;
  DeviceBuffer owned_;
  float* data_ = nullptr;
};

// "host", and "cuda" in builds with SCRIM_HAVE_CUDA.
std::vector<std::string> device_kinds();
// The device of a kind: "host", or "cuda"/"gpu" (the GPU at index local rank mod GPU count).
// Throws Error for an unknown kind, a build without CUDA, or a machine without a usable GPU.
std::unique_ptr<Device> make_device(const std::string& kind);

}  // namespace scrim::gpu
