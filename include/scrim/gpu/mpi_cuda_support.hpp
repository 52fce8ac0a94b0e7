// Whether the MPI library takes CUDA device pointers (CUDA-aware MPI, GPU Direct RDMA where the
// network has it), as Open MPI tells through its extension MPIX_Query_cuda_support (<mpi-ext.h>).
#pragma once

#include <string>

namespace scrim::gpu {

struct MpiCudaSupport {
  bool device_pointers = false;  // MPI may be handed device memory
  std::string why;               // how that was decided, for reports
};

// Open MPI built with CUDA (MPIX_CUDA_AWARE_SUPPORT) and saying so at run time
// (MPIX_Query_cuda_support() == 1); other MPIs: no. SCRIM_CUDA_AWARE_MPI=1 or 0 overrides both
// (for an MPI that cannot be asked, e.g. Cray MPICH with MPICH_RDMA_ENABLED_CUDA=1, which is
// also taken as a yes, as in the dissertation's ch. 5.2.2). Call after MPI_Init for the run-time
// answer; before it, or without MPI, only the compile-time one is known.
MpiCudaSupport mpi_cuda_support();

}  // namespace scrim::gpu
