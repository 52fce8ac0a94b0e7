# The CUDA code (src/gpu/*.cu) compiles with nvcc: a fresh configure of the project with
# -DSCRIM_WITH_CUDA=ON for one architecture (sm_90, the H100's), building only scrim_gpu_cuda,
# and the GL pass's GL-to-CUDA hand-over (its SCRIM_HAVE_CUDA_GL branch) where GL is found.
# Fails when no nvcc is found (scripts/setup installs one with scripts/install-cuda-toolkit).
#   cmake -DSOURCE=<repo> -DBINARY=<scratch dir> [-DNVCC=<nvcc>] -P cuda_compile.cmake
cmake_minimum_required(VERSION 3.25)
file(REMOVE_RECURSE ${BINARY})
set(args -S ${SOURCE} -B ${BINARY} -G Ninja -DCMAKE_BUILD_TYPE=Release -DSCRIM_WITH_CUDA=ON
         -DSCRIM_CUDA_ARCHITECTURES=90 -DSCRIM_BUILD_TESTS=OFF -DSCRIM_BUILD_BENCH=OFF -DSCRIM_BUILD_PYTHON=OFF
         -DSCRIM_WITH_ICET=OFF -DSCRIM_WITH_HDF5=OFF)
if(NVCC)
  list(APPEND args -DCMAKE_CUDA_COMPILER=${NVCC})
endif()
execute_process(COMMAND ${CMAKE_COMMAND} ${args} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "configuring with -DSCRIM_WITH_CUDA=ON failed (is nvcc installed? scripts/install-cuda-toolkit):\n${out}")
endif()
string(REGEX MATCH "scrim: CUDA [^\n]*" found "${out}")
message(STATUS "${found}")
set(targets scrim_gpu_cuda)
if(found MATCHES "GL interop ON")
  list(APPEND targets src/app/CMakeFiles/scrim_app.dir/gl_pass.cpp.o)
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${BINARY} --target ${targets} -j 2
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
message(STATUS "${out}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "nvcc failed on the CUDA sources")
endif()
if(out MATCHES "warning")
  message(FATAL_ERROR "the CUDA sources compile with warnings")
endif()
file(REMOVE_RECURSE ${BINARY})
