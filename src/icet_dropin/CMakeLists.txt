# The drop-in IceT (issue 40): libvtkIceTCore-pv5.11.so.1, libvtkIceTMPI-pv5.11.so.1 and
# libvtkIceTGL-pv5.11.so.1 with IceT 2.2's SONAMEs and C interface, compositing with scrim's
# compositors. Built into build/icet-dropin/; an unchanged ParaView 5.11 (or any program built
# against IceT 2.2) uses them when LD_LIBRARY_PATH names that folder first. Compiled against
# IceT's own headers (paraview-dev, or the copy scripts/setup unpacks into .deps/icet), so that
# the types and enum values are IceT's.
find_path(ICET_DROPIN_INCLUDE_DIR IceT.h HINTS ${PROJECT_SOURCE_DIR}/.deps/icet/include
          /usr/include/paraview-5.11/vtkicet/src/include NO_CACHE)
find_file(ICET_DROPIN_GL_HEADER IceTGL.h HINTS ${ICET_DROPIN_INCLUDE_DIR} NO_CACHE)
find_path(ICET_DROPIN_GL_INCLUDE_DIR GL/gl.h NO_CACHE)
if(NOT ICET_DROPIN_INCLUDE_DIR OR NOT ICET_DROPIN_GL_HEADER OR NOT ICET_DROPIN_GL_INCLUDE_DIR)
  if(SCRIM_WITH_ICET_DROPIN STREQUAL "ON")
    message(FATAL_ERROR "SCRIM_WITH_ICET_DROPIN=ON but IceT 2.2's headers (IceT.h, IceTGL.h) or GL/gl.h were not found: "
                        "run scripts/setup --install-only (it unpacks them into .deps/icet), or configure with "
                        "-DSCRIM_WITH_ICET_DROPIN=OFF")
  endif()
  message(STATUS "IceT drop-in: IceT's headers not found, left out")
  return()
endif()
message(STATUS "IceT drop-in: build/icet-dropin (headers ${ICET_DROPIN_INCLUDE_DIR})")
set(SCRIM_ICET_HEADERS_DIR ${ICET_DROPIN_INCLUDE_DIR} PARENT_SCOPE)  # for tests/
add_library(scrim_icet_headers INTERFACE)  # IceT's own headers, for the drop-in and its tests
target_include_directories(scrim_icet_headers SYSTEM INTERFACE ${ICET_DROPIN_INCLUDE_DIR} ${ICET_DROPIN_GL_INCLUDE_DIR})

# scrim's compositors without the IceT adapter (icet_compositor.cpp calls IceT, and these
# libraries are IceT): scrim_composite's own sources, definitions and links, less the adapter's.
if(TARGET scrim_composite)
  get_target_property(composite_defs scrim_composite COMPILE_DEFINITIONS)
endif()
if(composite_defs AND "SCRIM_HAVE_ICET" IN_LIST composite_defs)
  get_target_property(composite_sources scrim_composite SOURCES)
  get_target_property(composite_dir scrim_composite SOURCE_DIR)
  get_target_property(composite_links scrim_composite LINK_LIBRARIES)
  get_target_property(composite_includes scrim_composite INCLUDE_DIRECTORIES)
  list(FILTER composite_sources EXCLUDE REGEX "icet_compositor\\.cpp$")
  list(TRANSFORM composite_sources PREPEND "${composite_dir}/" REGEX "^[^/]")
  list(FILTER composite_defs EXCLUDE REGEX "^SCRIM_HAVE_ICET$")
  list(FILTER composite_links EXCLUDE REGEX "IceT|^scrim_icet$")  # scrim_icet: the real IceT, for the adapter
  add_library(scrim_composite_for_icet STATIC ${composite_sources})
  target_compile_definitions(scrim_composite_for_icet PRIVATE ${composite_defs})
  if(composite_includes)
    target_include_directories(scrim_composite_for_icet PRIVATE ${composite_includes})
  endif()
  target_link_libraries(scrim_composite_for_icet PUBLIC ${composite_links})
  set(dropin_composite scrim_composite_for_icet)
else()
  set(dropin_composite scrim_composite)
endif()

find_package(MPI REQUIRED COMPONENTS CXX)
set(dropin_dir ${PROJECT_BINARY_DIR}/icet-dropin)
set(dropin_link_options -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/exports.map -Wl,--exclude-libs,ALL
                        -Wl,--no-undefined)

# One target per library IceT ships; VERSION/SOVERSION give IceT's file names and SONAMEs.
function(icet_dropin_library target output)
  cmake_parse_arguments(L "" "" "SOURCES;DEPS" ${ARGN})
  add_library(${target} SHARED ${L_SOURCES})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  # IceT computes its projections without fused multiply-adds (x86-64's baseline has none);
  # the callback gets the same matrices, to the last bit, only if ours do too.
  target_compile_options(${target} PRIVATE -ffp-contract=off)
  target_link_libraries(${target} PRIVATE scrim_icet_headers ${L_DEPS})
  target_link_options(${target} PRIVATE ${dropin_link_options})
  set_target_properties(${target} PROPERTIES OUTPUT_NAME ${output} VERSION 5.11 SOVERSION 1
                        LIBRARY_OUTPUT_DIRECTORY ${dropin_dir} BUILD_RPATH "\$ORIGIN" INSTALL_RPATH "\$ORIGIN"
                        LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/exports.map)
endfunction()

icet_dropin_library(scrim_icet_core vtkIceTCore-pv5.11
  SOURCES state.cpp state_api.cpp dev_api.cpp diagnostics.cpp context.cpp timing.cpp tiles.cpp image.cpp settings.cpp
          projection.cpp containment.cpp frame.cpp compositing.cpp pixels.cpp parts.cpp merge_rules.cpp radix_composite.cpp
          mpi_communicator.cpp
  DEPS scrim_flags ${dropin_composite} MPI::MPI_CXX)
icet_dropin_library(scrim_icet_mpi vtkIceTMPI-pv5.11 SOURCES mpi_library.cpp DEPS scrim_icet_core MPI::MPI_CXX)
icet_dropin_library(scrim_icet_gl vtkIceTGL-pv5.11 SOURCES gl_layer.cpp DEPS scrim_icet_core)
add_custom_target(icet_dropin DEPENDS scrim_icet_core scrim_icet_mpi scrim_icet_gl)
