scrim_part(composite SOURCES options.cpp context.cpp exchange.cpp wire.cpp compression.cpp serial_direct_send.cpp direct_send.cpp binary_tree.cpp
           binary_swap.cpp radix_k.cpp blend_sweep.cpp tod_tree.cpp tod_tree_plan.cpp tod_tree_gather.cpp dsrb.cpp dsrb_plan.cpp dsrb_messages.cpp dsrb_scheduler_rank.cpp dsrb_display.cpp dsrb_rank.cpp dsrb_tod.cpp auto_compositor.cpp registry.cpp
           DEPS scrim_comm scrim_image scrim_model)
# Several partial images per rank (blocks in place, issue 37).
target_sources(scrim_composite PRIVATE fragments.cpp fragment_direct_send.cpp)

# The IceT adapter (compositors icet:*), from an installed paraview-dev or the copy scripts/setup
# unpacks into .deps/icet.
if(NOT SCRIM_WITH_ICET STREQUAL "OFF")
  find_path(ICET_INCLUDE_DIR IceT.h HINTS ${PROJECT_SOURCE_DIR}/.deps/icet/include
            /usr/include/paraview-5.11/vtkicet/src/include NO_CACHE)
  # ParaView's names, or IceT's own (a standalone IceT, e.g. Spack's icet package).
  find_library(ICET_CORE_LIBRARY NAMES vtkIceTCore-pv5.11 IceTCore HINTS ${PROJECT_SOURCE_DIR}/.deps/icet/lib NO_CACHE)
  find_library(ICET_MPI_LIBRARY NAMES vtkIceTMPI-pv5.11 IceTMPI HINTS ${PROJECT_SOURCE_DIR}/.deps/icet/lib NO_CACHE)
  if(ICET_INCLUDE_DIR AND ICET_CORE_LIBRARY AND ICET_MPI_LIBRARY)
    message(STATUS "IceT adapter: ${ICET_INCLUDE_DIR}, ${ICET_CORE_LIBRARY}")
    # IceT as one target, for the adapter and for the bare icetCompositeImage loop it is checked against.
    add_library(scrim_icet INTERFACE)
    target_include_directories(scrim_icet SYSTEM INTERFACE ${ICET_INCLUDE_DIR})
    target_link_libraries(scrim_icet INTERFACE ${ICET_MPI_LIBRARY} ${ICET_CORE_LIBRARY} scrim_comm)
    target_sources(scrim_composite PRIVATE icet_compositor.cpp)
    target_link_libraries(scrim_composite PRIVATE scrim_icet)
    target_compile_definitions(scrim_composite PUBLIC SCRIM_HAVE_ICET)
  elseif(SCRIM_WITH_ICET STREQUAL "ON")
    message(FATAL_ERROR "SCRIM_WITH_ICET=ON but IceT was not found: run scripts/setup --install-only (it unpacks "
                        "IceT into .deps/icet), install paraview-dev, or configure with -DSCRIM_WITH_ICET=OFF")
  else()
    message(STATUS "IceT adapter: IceT not found, the icet:* compositors are left out")
  endif()
endif()

# --compress lz4|zstd (Debian liblz4-dev, libzstd-dev; scripts/setup installs them). Without
# them scrim builds and says so when --compress asks for one.
find_path(LZ4_INCLUDE_DIR lz4.h NO_CACHE)
find_library(LZ4_LIBRARY lz4 NO_CACHE)
if(LZ4_INCLUDE_DIR AND LZ4_LIBRARY)
  target_link_libraries(scrim_composite PRIVATE ${LZ4_LIBRARY})
  target_compile_definitions(scrim_composite PRIVATE SCRIM_HAVE_LZ4)
else()
  message(STATUS "lz4 not found: --compress lz4 is left out (install liblz4-dev)")
endif()
find_path(ZSTD_INCLUDE_DIR zstd.h NO_CACHE)
find_library(ZSTD_LIBRARY zstd NO_CACHE)
if(ZSTD_INCLUDE_DIR AND ZSTD_LIBRARY)
  target_link_libraries(scrim_composite PRIVATE ${ZSTD_LIBRARY})
  target_compile_definitions(scrim_composite PRIVATE SCRIM_HAVE_ZSTD)
else()
  message(STATUS "zstd not found: --compress zstd is left out (install libzstd-dev)")
endif()
