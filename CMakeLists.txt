cmake_minimum_required(VERSION 3.25)
project(scrim VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Distributed direct volume renderer and image-compositing library")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

option(SCRIM_NATIVE "Compile for the SIMD extensions of the build machine (-march=native)" ON)
option(SCRIM_WERROR "Treat warnings as errors" OFF)
option(SCRIM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SCRIM_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(SCRIM_BUILD_PYTHON "Build the Python module (import scrim; needs pybind11)" ON)
option(SCRIM_SMPI "Build for SimGrid SMPI (compile with smpicxx; the smpi preset)" OFF)
set(SCRIM_WITH_HDF5 AUTO CACHE STRING "Read HDF5 datasets (parallel HDF5 preferred): ON, OFF, or AUTO (when found)")
set(SCRIM_WITH_ICET AUTO CACHE STRING "Build the IceT adapter: ON, OFF, or AUTO (when IceT is found)")
set(SCRIM_WITH_ICET_DROPIN AUTO CACHE STRING
    "Build the drop-in IceT libraries for ParaView and VisIt (build/icet-dropin): ON, OFF, or AUTO (when IceT's headers are found)")

# Debian's Python (with its numpy, mpi4py and h5py) for the module and the Python tests, unless
# another is named: a Python earlier on PATH (pyenv, conda) may lack them.
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
endif()
find_package(OpenMP REQUIRED COMPONENTS CXX)
# MPI's C API only, without its MPI-2 C++ bindings (deprecated, unused): their inline code would
# tie libscrim.a to libmpi_cxx, which a C or Fortran program linking it statically does not link.
# (SimGrid's mpi.h has none; the smpi build's commands stay as they were, for ccache.)
if(NOT SCRIM_SMPI)
  add_compile_definitions(OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)
endif()
find_package(PNG REQUIRED)
find_package(ZLIB REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 QUIET CONFIG)
if(NOT CLI11_FOUND)
  find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
  add_library(CLI11::CLI11 INTERFACE IMPORTED)
  target_include_directories(CLI11::CLI11 INTERFACE ${CLI11_INCLUDE_DIR})
endif()

# HDF5: Debian's libhdf5-openmpi-dev (parallel: every rank reads its brick through MPI-IO).
set(SCRIM_HAVE_HDF5 OFF)
if(NOT SCRIM_WITH_HDF5 STREQUAL "OFF" AND NOT SCRIM_SMPI)
  enable_language(C)  # FindHDF5 test-compiles a C program
  set(HDF5_PREFER_PARALLEL ON)
  if(SCRIM_WITH_HDF5 STREQUAL "ON")
    find_package(HDF5 REQUIRED COMPONENTS C)
  else()
    find_package(HDF5 QUIET COMPONENTS C)
  endif()
  set(SCRIM_HAVE_HDF5 ${HDF5_FOUND})
endif()
message(STATUS "scrim: HDF5 reader ${SCRIM_HAVE_HDF5} (parallel: ${HDF5_IS_PARALLEL})")

# NetCDF: Debian's libnetcdf-dev (NetCDF-3 and NetCDF-4), for run.nc:VARIABLE and its time steps.
set(SCRIM_WITH_NETCDF AUTO CACHE STRING "Read NetCDF variables (and their time steps): ON, OFF, or AUTO (when found)")
set(SCRIM_HAVE_NETCDF OFF)
if(NOT SCRIM_WITH_NETCDF STREQUAL "OFF" AND NOT SCRIM_SMPI)
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    if(SCRIM_WITH_NETCDF STREQUAL "ON")
      pkg_check_modules(NETCDF REQUIRED IMPORTED_TARGET netcdf)
    else()
      pkg_check_modules(NETCDF QUIET IMPORTED_TARGET netcdf)
    endif()
  elseif(SCRIM_WITH_NETCDF STREQUAL "ON")
    message(FATAL_ERROR "SCRIM_WITH_NETCDF=ON needs pkg-config to find libnetcdf")
  endif()
  set(SCRIM_HAVE_NETCDF ${NETCDF_FOUND})
endif()
message(STATUS "scrim: NetCDF reader ${SCRIM_HAVE_NETCDF}")

# Flags shared by every scrim target.
add_library(scrim_flags INTERFACE)
target_compile_options(scrim_flags INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                       $<$<BOOL:${SCRIM_WERROR}>:-Werror>
                       $<$<BOOL:${SCRIM_NATIVE}>:-march=native>)
target_include_directories(scrim_flags INTERFACE ${PROJECT_SOURCE_DIR}/include)
if(SCRIM_SMPI)
  target_compile_definitions(scrim_flags INTERFACE SCRIM_SMPI)
  target_compile_options(scrim_flags INTERFACE -include ${PROJECT_SOURCE_DIR}/cmake/smpi_fixups.h)
endif()

# One library per part; target_link_libraries spells out the dependency direction of DESIGN.md:
# app -> render -> scene/volume/image -> base.
function(scrim_part name)
  cmake_parse_arguments(P "" "" "SOURCES;DEPS" ${ARGN})
  add_library(scrim_${name} STATIC ${P_SOURCES})
  target_link_libraries(scrim_${name} PUBLIC scrim_flags ${P_DEPS})
endfunction()

if(SCRIM_BUILD_PYTHON AND NOT SCRIM_SMPI)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)  # the static parts link into the module
endif()
set(SCRIM_DROPIN OFF)
if(NOT SCRIM_WITH_ICET_DROPIN STREQUAL "OFF" AND NOT SCRIM_SMPI)
  set(SCRIM_DROPIN ON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)  # the static parts link into the drop-in's shared libraries
endif()
if(NOT SCRIM_SMPI)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)  # the static parts link into libscrim.so (src/embed)
endif()
add_subdirectory(src)
add_subdirectory(src/gpu)
if(SCRIM_DROPIN)
  add_subdirectory(src/icet_dropin)
endif()
# The C API, libscrim.so / libscrim.a, the Fortran module and the install rules (issue 38).
add_subdirectory(src/embed)
option(SCRIM_BUILD_FUZZ "Build the libFuzzer targets in fuzz/ (clang; the fuzz preset, scripts/fuzz)" OFF)
if(SCRIM_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
if(SCRIM_BUILD_PYTHON AND NOT SCRIM_SMPI)
  add_subdirectory(python)
endif()
if(SCRIM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SCRIM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
