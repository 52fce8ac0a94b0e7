#include "scrim/gpu/mpi_cuda_support.hpp"

#include <mpi.h>
#if defined(OPEN_MPI) && OPEN_MPI
#include <mpi-ext.h>
#endif

#include <cstdlib>
#include <cstring>

namespace scrim::gpu {

MpiCudaSupport mpi_cuda_support() {
  if (const char* forced = std::getenv("SCRIM_CUDA_AWARE_MPI"); forced && *forced)
    return {std::strcmp(forced, "0") != 0, std::string("SCRIM_CUDA_AWARE_MPI=") + forced};
  if (const char* cray = std::getenv("MPICH_RDMA_ENABLED_CUDA"); cray && std::strcmp(cray, "1") == 0)
    return {true, "MPICH_RDMA_ENABLED_CUDA=1"};
#if defined(MPIX_CUDA_AWARE_SUPPORT) && MPIX_CUDA_AWARE_SUPPORT
  int initialised = 0;
  MPI_Initialized(&initialised);
  if (!initialised) return {true, "Open MPI built with CUDA (MPI not initialised: not asked at run time)"};
  return MPIX_Query_cuda_support() == 1 ? MpiCudaSupport{true, "MPIX_Query_cuda_support() = 1"}
                                        : MpiCudaSupport{false, "MPIX_Query_cuda_support() = 0"};
#elif defined(MPIX_CUDA_AWARE_SUPPORT)
  return {false, "Open MPI built without CUDA (MPIX_CUDA_AWARE_SUPPORT = 0)"};
#else
  return {false, "this MPI does not say whether it is CUDA-aware (no MPIX_CUDA_AWARE_SUPPORT)"};
#endif
}

}  // namespace scrim::gpu
