// DeviceTodTree: TOD-Tree (dissertation sec. 4.2.1) on images whose pixels live in a Device's
// memory (dissertation ch. 5.2.2): the stages of composite/tod_tree_driver.hpp, which the CPU
// compositor runs too — the same layout, regions, messages and blend order, and so the same final
// image, bit for bit where both sides fuse multiply-adds alike (blend_kernels.hpp) — over a
// backend whose buffers are device memory and whose blends are the Device's kernels. Pieces
// travel dense float32: the wire's encodings (--encoding, --pixel-format, --compress) run on the
// host and are refused for --device.
//
// Transport, decided at construction and reported by transport():
//   "device-direct": MPI sends from and receives into device memory (CUDA-aware MPI, GPU Direct
//                    RDMA where the network has it); the stream is synchronised before every
//                    send of device memory.
//   "host-staged":   messages go through pinned host buffers: device → pinned copy, stream
//                    synchronisation, send; receive into pinned memory, then a copy to the device
//                    before the blend (on the stream, so no wait in between).
//   "host":          HostDevice, whose device memory is host memory, sent and received in place.
// The final image arrives in host memory on the display rank (where it is written out).
#pragma once

#include <string>

#include "scrim/gpu/device.hpp"
#include "scrim/composite/compositor.hpp"

namespace scrim::gpu {

class DeviceTodTree final : public composite::Compositor {
 public:
  // `device` must outlive the compositor. `force_staging`: stage through pinned host buffers
  // even where MPI takes device pointers (so that the CPU tests run both paths).
  explicit DeviceTodTree(Device& device, bool force_staging = false);

  std::string name() const override { return "tod-tree-device"; }
  // The CPU compositor's checks of r, k and the preset, with its messages.
  void validate(const composite::Context& ctx) const override;
  // "r=4 k=2 (cost model; 1 tree rounds)": the r and k it runs with, chosen as the CPU compositor
  // chooses them and said the same way.
  std::string parameters(const composite::Context& ctx) const override;
  // Copies this rank's host image to the device (outside a timed frame, as composite-bench does).
  void prepare(const image::Image& mine, const composite::Context& ctx) override;
  // Composes a host image: the one prepare() uploaded, or an upload of `mine` now.
  image::Image compose(const image::Image& mine, const composite::Context& ctx, composite::Stats& stats) override;
  // Collective; validate() must have accepted ctx. The GPU pipeline's entry: `mine` already in
  // device memory (a rendered image, or a view of a GL buffer mapped into CUDA); its rect is
  // ctx.rects[rank]. Returns the full-screen final image (host memory) on the display rank, an
  // empty image elsewhere.
  image::Image compose_device(const DeviceImage& mine, const composite::Context& ctx, composite::Stats& stats);

  // "device-direct", "host-staged" or "host" (see above), for --timings.
  std::string transport() const;
  bool staged() const { return staged_; }
  Device& device() const { return device_; }

 private:
  image::Image final_image(const DeviceImage& mine, const composite::Context& ctx);

  Device& device_;
  bool staged_;
  DeviceImage uploaded_;                        // prepare()'s copy of
  const image::Image* uploaded_from_ = nullptr;  // this host image
};

}  // namespace scrim::gpu
