// A GL buffer object mapped into CUDA device memory with no copy (dissertation ch. 5.2.1): the
// ray caster renders into a GL_TEXTURE_BUFFER with imageStore; its buffer object is registered
// with CUDA (cudaGraphicsGLRegisterBuffer, read-only for CUDA) and mapped, and the compositor's
// kernels and CUDA-aware MPI read the pixels where GL wrote them. Texture memory (a framebuffer
// or texture target) would map to a CUDA array instead, which GPU Direct RDMA cannot send.
//
// Built only with CUDA and GL headers (SCRIM_HAVE_CUDA_GL). No CUDA or GL header is needed to
// use it. The GL context that owns the buffer must be current on the calling thread, and GL must
// have finished writing (glFinish, or a fence) before mapping.
//
//   MappedGlBuffer mapped(texture_buffer_object, device.native_stream());
//   DeviceImage image = DeviceImage::view(device, w, h, rect, mapped.data());
#pragma once

#include <cstddef>

struct cudaGraphicsResource;  // CUDA's cudaGraphicsResource_t is a pointer to it

namespace scrim::gpu {

class MappedGlBuffer {
 public:
  // Registers the GL buffer object named `buffer` (a GLuint) and maps it on `stream` (a
  // cudaStream_t; null: the default stream). Throws Error when CUDA refuses (no current GL
  // context, a GL context on another GPU, not a buffer object).
  explicit MappedGlBuffer(unsigned int buffer, void* stream = nullptr);
  // Unmaps and unregisters: GL may write the buffer again.
  ~MappedGlBuffer();
  MappedGlBuffer(MappedGlBuffer&& o) noexcept;
  MappedGlBuffer& operator=(MappedGlBuffer&& o) noexcept;
  MappedGlBuffer(const MappedGlBuffer&) = delete;
  MappedGlBuffer& operator=(const MappedGlBuffer&) = delete;

  // The buffer's memory on the device (the texture buffer's floats: RGBA32F texels).
  float* data() const { return data_; }
  std::size_t bytes() const { return bytes_; }
  unsigned int buffer() const { return buffer_; }

 private:
  void release() noexcept;
  cudaGraphicsResource* resource_ = nullptr;
  void* stream_ = nullptr;
  float* data_ = nullptr;
  std::size_t bytes_ = 0;
  unsigned int buffer_ = 0;
};

}  // namespace scrim::gpu
