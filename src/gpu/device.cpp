#include "scrim/gpu/device.hpp"

#include <cstdlib>

#include "scrim/gpu/host_device.hpp"
#include "scrim/gpu/mpi_cuda_support.hpp"
#include "scrim/base/error.hpp"
#if defined(SCRIM_HAVE_CUDA)
#include "cuda_device.hpp"
#endif

namespace scrim::gpu {

DeviceImage::DeviceImage(Device& d, int width, int height, Rect rect)
    : device_(&d), width_(width), height_(height), rect_(intersect(rect, Rect{0, 0, width, height})) {
  owned_ = DeviceBuffer(d, static_cast<std::size_t>(4 * rect_.area()));
  data_ = owned_.data();
}

DeviceImage DeviceImage::view(Device& d, int width, int height, Rect rect, float* pixels) {
  DeviceImage v;
  v.device_ = &d;
  v.width_ = width;
  v.height_ = height;
  v.rect_ = rect;
  SCRIM_CHECK(intersect(rect, Rect{0, 0, width, height}) == rect);
  v.data_ = pixels;
  return v;
}

DeviceImage DeviceImage::upload(Device& d, const image::Image& host) {
  DeviceImage out(d, host.width(), host.height(), host.rect());
  if (out.pixel_count()) d.copy(out.data(), host.floats().data(), 4 * out.pixel_count(), Device::Copy::HostToDevice);
  return out;
}

image::Image DeviceImage::download() const {
  image::Image out(width_, height_, rect_, image::Image::Uninitialised{});
  if (pixel_count()) {
    device_->copy(out.floats().data(), data_, 4 * pixel_count(), Device::Copy::DeviceToHost);
    device_->synchronize();
  }
  return out;
}

std::vector<std::string> device_kinds() {
#if defined(SCRIM_HAVE_CUDA)
  return {"host", "cuda"};
#else
  return {"host"};
#endif
}

std::unique_ptr<Device> make_device(const std::string& kind) {
  if (kind == "host") return std::make_unique<HostDevice>();
  if (kind == "cuda" || kind == "gpu") {
#if defined(SCRIM_HAVE_CUDA)
    const int count = cuda_device_count();
    if (count == 0) throw Error("--device " + kind + ": the CUDA runtime sees no GPU (no NVIDIA driver, or no device)");
    // One GPU per rank of a node, as mpirun places them (Open MPI, then Slurm's variable).
    int local = 0;
    for (const char* name : {"OMPI_COMM_WORLD_LOCAL_RANK", "SLURM_LOCALID", "MPI_LOCALRANKID"})
      if (const char* v = std::getenv(name)) {
        local = std::atoi(v);
        break;
      }
    return make_cuda_device(local % count, mpi_cuda_support().device_pointers);
#else
    throw Error("--device " + kind + ": this scrim was built without CUDA; configure with -DSCRIM_WITH_CUDA=ON");
#endif
  }
  throw Error("--device '" + kind + "' is not known; the devices of this build are host" +
#if defined(SCRIM_HAVE_CUDA)
              std::string(", cuda (or gpu)")
#else
              std::string()
#endif
  );
}

}  // namespace scrim::gpu
