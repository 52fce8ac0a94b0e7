# GPU compositing (dissertation ch. 5): the Device abstraction, TOD-Tree on device buffers, and
# with -DSCRIM_WITH_CUDA=ON the CUDA device, kernels and GL interop. docs/gpu.md describes it.
#
#   scrim_gpu       always: HostDevice, DeviceTodTree, the kernel bodies (blend_kernels.hpp), the
#                   MPI CUDA-awareness query. The CPU tests run it.
#   scrim_gpu_cuda  SCRIM_WITH_CUDA only: cuda_blend.cu, cuda_device.cu and, where GL headers
#                   exist, gl_interop.cu. scrim_gpu links it and defines SCRIM_HAVE_CUDA.
#
# nvcc: CMAKE_CUDA_COMPILER (or CUDACXX) when given; else the one scripts/install-cuda-toolkit
# put in .deps/cuda; else /usr/local/cuda/bin/nvcc; else CMake's own search (PATH).
option(SCRIM_WITH_CUDA "Build the CUDA blend kernels, CudaDevice and GL interop (needs nvcc)" OFF)
set(SCRIM_CUDA_ARCHITECTURES "80;90" CACHE STRING "CUDA architectures for scrim_gpu_cuda (H100 is 90)")

scrim_part(gpu SOURCES device.cpp host_device.cpp device_tod_tree.cpp mpi_cuda_support.cpp DEPS scrim_composite)
target_include_directories(scrim_gpu PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})  # the kernels and the CUDA device

set(SCRIM_HAVE_CUDA OFF)
set(SCRIM_HAVE_CUDA_GL OFF)
if(SCRIM_WITH_CUDA)
  if(NOT CMAKE_CUDA_COMPILER AND NOT DEFINED ENV{CUDACXX})
    file(GLOB _scrim_nvcc ${PROJECT_SOURCE_DIR}/.deps/cuda/nvidia/cu*/bin/nvcc)
    if(_scrim_nvcc)
      list(GET _scrim_nvcc -1 _scrim_nvcc)
      set(CMAKE_CUDA_COMPILER ${_scrim_nvcc} CACHE FILEPATH "nvcc (from scripts/install-cuda-toolkit)")
    elseif(EXISTS /usr/local/cuda/bin/nvcc)
      set(CMAKE_CUDA_COMPILER /usr/local/cuda/bin/nvcc CACHE FILEPATH "nvcc")
    endif()
  endif()
  if(NOT DEFINED CMAKE_CUDA_ARCHITECTURES)
    set(CMAKE_CUDA_ARCHITECTURES ${SCRIM_CUDA_ARCHITECTURES})
  endif()
  include(CheckLanguage)
  check_language(CUDA)
  if(NOT CMAKE_CUDA_COMPILER)
    message(FATAL_ERROR "SCRIM_WITH_CUDA=ON but no CUDA compiler was found: run scripts/install-cuda-toolkit "
                        "(nvcc from PyPI into .deps/cuda), give -DCMAKE_CUDA_COMPILER=/path/to/nvcc, or configure with "
                        "-DSCRIM_WITH_CUDA=OFF")
  endif()
  enable_language(CUDA)
  # CMake 3.25 knows no C++20 flag for CUDA 13's nvcc (the CXX_STANDARD of 20 asks for one).
  if(NOT CMAKE_CUDA20_STANDARD_COMPILE_OPTION)
    set(CMAKE_CUDA20_STANDARD_COMPILE_OPTION -std=c++20)
    set(CMAKE_CUDA20_EXTENSION_COMPILE_OPTION -std=c++20)
  endif()
  set(CMAKE_CUDA_STANDARD 20)
  set(CMAKE_CUDA_STANDARD_REQUIRED ON)
  set(SCRIM_HAVE_CUDA ON)

  set(_scrim_cuda_sources cuda_blend.cu cuda_device.cu)
  find_path(SCRIM_GL_INCLUDE_DIR GL/gl.h)
  if(SCRIM_GL_INCLUDE_DIR)
    list(APPEND _scrim_cuda_sources gl_interop.cu)
    set(SCRIM_HAVE_CUDA_GL ON)
  endif()
  # Not a scrim_part: scrim_flags' options (-Wpedantic, -Wnon-virtual-dtor) would reach the host
  # compiler through nvcc and warn about CUDA's own generated code. The static CUDA runtime
  # (libcudart_static) goes into every program that links it: only the driver is needed to run.
  add_library(scrim_gpu_cuda STATIC ${_scrim_cuda_sources})
  target_include_directories(scrim_gpu_cuda PUBLIC ${PROJECT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(scrim_gpu_cuda PRIVATE $<$<COMPILE_LANGUAGE:CUDA>:-Xcompiler=-Wall,-Wextra,-Wshadow>)
  # The CUDA runtime, linked explicitly: CMake adds it only to programs in directories that
  # enabled CUDA, and the tests and the scrim program live elsewhere.
  find_library(SCRIM_CUDART_STATIC cudart_static
               HINTS ${CMAKE_CUDA_IMPLICIT_LINK_DIRECTORIES} ${CMAKE_CUDA_COMPILER_TOOLKIT_ROOT}/lib64
                     ${CMAKE_CUDA_COMPILER_TOOLKIT_ROOT}/lib)
  if(NOT SCRIM_CUDART_STATIC)
    message(FATAL_ERROR "libcudart_static.a not found beside ${CMAKE_CUDA_COMPILER}")
  endif()
  find_package(Threads REQUIRED)
  set_target_properties(scrim_gpu_cuda PROPERTIES CUDA_RUNTIME_LIBRARY None)
  target_link_libraries(scrim_gpu_cuda PUBLIC ${SCRIM_CUDART_STATIC} Threads::Threads ${CMAKE_DL_LIBS} rt)
  if(SCRIM_HAVE_CUDA_GL)
    target_include_directories(scrim_gpu_cuda SYSTEM PRIVATE ${SCRIM_GL_INCLUDE_DIR})
    target_compile_definitions(scrim_gpu_cuda PUBLIC SCRIM_HAVE_CUDA_GL)
  endif()
  target_link_libraries(scrim_gpu PUBLIC scrim_gpu_cuda)
  target_compile_definitions(scrim_gpu PUBLIC SCRIM_HAVE_CUDA)
  message(STATUS "scrim: CUDA ${CMAKE_CUDA_COMPILER_VERSION} (${CMAKE_CUDA_COMPILER}), architectures "
                 "${CMAKE_CUDA_ARCHITECTURES}, GL interop ${SCRIM_HAVE_CUDA_GL}")
endif()
set(SCRIM_HAVE_CUDA ${SCRIM_HAVE_CUDA} PARENT_SCOPE)

# The blend bandwidth benchmark (bench/gpu_blend_bench.cpp, any Device): built for the benchmarks
# and for scripts/gpu-check, which runs it on the GPU.
if(SCRIM_BUILD_BENCH OR SCRIM_WITH_CUDA)
  add_executable(gpu_blend_bench ${PROJECT_SOURCE_DIR}/bench/gpu_blend_bench.cpp)
  target_link_libraries(gpu_blend_bench PRIVATE scrim_gpu)
endif()
