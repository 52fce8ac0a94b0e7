# A C++ simulation that renders in situ with an installed scrim:
#   cmake -S examples/heat -B build-heat -DCMAKE_PREFIX_PATH=/scrim/prefix && cmake --build build-heat
#   mpirun -np 4 build-heat/heat_diffusion --out frames
cmake_minimum_required(VERSION 3.25)
project(heat_diffusion LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(scrim 0.1 REQUIRED)   # scrim::scrim brings MPI and OpenMP with it
add_executable(heat_diffusion heat_diffusion.cpp)
target_link_libraries(heat_diffusion PRIVATE scrim::scrim)
