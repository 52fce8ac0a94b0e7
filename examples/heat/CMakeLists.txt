# A C++ simulation that renders in situ with an installed scrim:
#   cmake -S examples/heat -B build-heat -DCMAKE_PREFIX_PATH=/scrim/prefix && cmake --build build-heat
#   mpirun -np 4 build-heat/heat_diffusion --movie heat.mp4
# -DHEAT_STATIC=ON links libscrim.a (scrim::scrim_static) instead of libscrim.so.
cmake_minimum_required(VERSION 3.25)
project(heat_diffusion LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
option(HEAT_STATIC "Link scrim statically" OFF)
if(HEAT_STATIC)
  find_package(scrim 0.1 REQUIRED COMPONENTS static)
  set(scrim_library scrim::scrim_static)
else()
  find_package(scrim 0.1 REQUIRED)   # scrim::scrim brings MPI and OpenMP with it
  set(scrim_library scrim::scrim)
endif()
add_executable(heat_diffusion heat_diffusion.cpp)
target_link_libraries(heat_diffusion PRIVATE ${scrim_library})
