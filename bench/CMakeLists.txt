# Benchmarks are not tests: they print medians and ratios measured in one run; BENCHMARKS.md
# records them with the command line and the machine.
add_executable(raycast_bench raycast_bench.cpp)
target_link_libraries(raycast_bench PRIVATE scrim_render CLI11::CLI11)
add_executable(lane_reads_bench lane_reads_bench.cpp)
target_link_libraries(lane_reads_bench PRIVATE scrim_flags)
add_executable(blend_bench blend_bench.cpp)
target_link_libraries(blend_bench PRIVATE scrim_image CLI11::CLI11 nlohmann_json::nlohmann_json)
add_executable(sparse_encode_bench sparse_encode_bench.cpp)
target_link_libraries(sparse_encode_bench PRIVATE scrim_image CLI11::CLI11)
add_executable(dsrb_scheduler_bench dsrb_scheduler_bench.cpp)
target_link_libraries(dsrb_scheduler_bench PRIVATE scrim_schedule scrim_partition scrim_scene CLI11::CLI11)
add_executable(choice_bench choice_bench.cpp)
target_link_libraries(choice_bench PRIVATE scrim_model CLI11::CLI11)
# The bare icetCompositeImage loop (IceT timed as its own users run it), which the icet:*
# adapter's figures are checked against (bench/icet_check.py).
if(TARGET scrim_icet)
  add_executable(icet_bare icet_bare.cpp)
  target_link_libraries(icet_bare PRIVATE scrim_icet scrim_image nlohmann_json::nlohmann_json CLI11::CLI11)
endif()
# IceT's compositing through IceT's interface, on ParaView's IceT or on scrim's drop-in
# (LD_LIBRARY_PATH picks; bench/icet_api_ab.py alternates them).
if(TARGET scrim_icet_core)
  find_package(MPI REQUIRED COMPONENTS CXX)
  add_executable(icet_api_bench icet_api_bench.cpp)
  target_link_libraries(icet_api_bench PRIVATE scrim_icet_mpi scrim_icet_core scrim_icet_headers MPI::MPI_CXX)
  set_target_properties(icet_api_bench PROPERTIES SKIP_BUILD_RPATH TRUE)
endif()
