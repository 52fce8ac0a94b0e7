// The CUDA device (cuda_device.cu), built with -DSCRIM_WITH_CUDA=ON (SCRIM_HAVE_CUDA). The
// declarations need no CUDA header, so that host code can name them.
#pragma once

#include <memory>

#include "scrim/gpu/device.hpp"

namespace scrim::gpu {

// GPUs the CUDA runtime sees (0 without a driver or a GPU; never throws).
int cuda_device_count();
// The GPU at `index` (cudaSetDevice), its own stream and a cache of freed blocks.
// `mpi_device_pointers`: whether MPI may be handed its memory (mpi_cuda_support()).
std::unique_ptr<Device> make_cuda_device(int index, bool mpi_device_pointers);

}  // namespace scrim::gpu
