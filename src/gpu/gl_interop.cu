#include "scrim/gpu/gl_interop.hpp"

// cuda_gl_interop.h needs GL's types first.
#include <GL/gl.h>
#include <cuda_gl_interop.h>
#include <cuda_runtime.h>

#include "scrim/base/error.hpp"

namespace scrim::gpu {

namespace {

void check(cudaError_t rc, const char* what, unsigned int buffer) {
  if (rc != cudaSuccess)
    throw Error(cat(what, " of GL buffer ", buffer, " failed: ", cudaGetErrorName(rc), " (", cudaGetErrorString(rc),
                    "); is its GL context current on this thread, and on the GPU CUDA uses?"));
}

}  // namespace

MappedGlBuffer::MappedGlBuffer(unsigned int buffer, void* stream) : stream_(stream), buffer_(buffer) {
  cudaGraphicsResource_t resource = nullptr;
  check(cudaGraphicsGLRegisterBuffer(&resource, static_cast<GLuint>(buffer), cudaGraphicsRegisterFlagsReadOnly),
        "cudaGraphicsGLRegisterBuffer", buffer);
  resource_ = resource;
  const cudaError_t mapped = cudaGraphicsMapResources(1, &resource, static_cast<cudaStream_t>(stream));
  if (mapped != cudaSuccess) {
    cudaGraphicsUnregisterResource(resource);
    resource_ = nullptr;
    check(mapped, "cudaGraphicsMapResources", buffer);
  }
  void* p = nullptr;
  const cudaError_t got = cudaGraphicsResourceGetMappedPointer(&p, &bytes_, resource);
  if (got != cudaSuccess) {
    release();
    check(got, "cudaGraphicsResourceGetMappedPointer", buffer);
  }
  data_ = static_cast<float*>(p);
}

MappedGlBuffer::~MappedGlBuffer() { release(); }

MappedGlBuffer::MappedGlBuffer(MappedGlBuffer&& o) noexcept
    : resource_(o.resource_), stream_(o.stream_), data_(o.data_), bytes_(o.bytes_), buffer_(o.buffer_) {
  o.resource_ = nullptr;
  o.data_ = nullptr;
  o.bytes_ = 0;
}

MappedGlBuffer& MappedGlBuffer::operator=(MappedGlBuffer&& o) noexcept {
  if (this != &o) {
    release();
    resource_ = o.resource_, stream_ = o.stream_, data_ = o.data_, bytes_ = o.bytes_, buffer_ = o.buffer_;
    o.resource_ = nullptr;
    o.data_ = nullptr;
    o.bytes_ = 0;
  }
  return *this;
}

void MappedGlBuffer::release() noexcept {
  if (!resource_) return;
  cudaGraphicsResource_t resource = resource_;
  // Unmapping orders CUDA's work on the stream before GL's next use of the buffer.
  cudaGraphicsUnmapResources(1, &resource, static_cast<cudaStream_t>(stream_));
  cudaGraphicsUnregisterResource(resource);
  resource_ = nullptr;
  data_ = nullptr;
  bytes_ = 0;
}

}  // namespace scrim::gpu
