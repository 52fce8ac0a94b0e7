# Embedding scrim in a simulation (issue 38, docs/embedding.md): the C API over scrim::Renderer
# (scrim_embed, static, what the tests link), the shared libscrim.so with a SONAME, one
# self-contained static libscrim.a, the Fortran module, and what `cmake --install` puts into a
# prefix: libraries, headers, the scrim command, the CMake package and pkg-config files.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# scrim.h holds the version and the ABI version (the SONAME's number); CMake reads them there,
# so that the header and the library cannot disagree.
file(STRINGS ${PROJECT_SOURCE_DIR}/include/scrim.h abi_line REGEX "^#define SCRIM_ABI_VERSION [0-9]+$")
string(REGEX REPLACE ".* ([0-9]+)$" "\\1" SCRIM_SOVERSION "${abi_line}")
foreach(part MAJOR MINOR PATCH)
  file(STRINGS ${PROJECT_SOURCE_DIR}/include/scrim.h line REGEX "^#define SCRIM_VERSION_${part} [0-9]+$")
  string(REGEX REPLACE ".* ([0-9]+)$" "\\1" number "${line}")
  if(NOT number STREQUAL PROJECT_VERSION_${part})
    message(FATAL_ERROR "include/scrim.h says SCRIM_VERSION_${part} ${number}, CMakeLists.txt's project() ${PROJECT_VERSION}")
  endif()
endforeach()

set(c_api_definitions SCRIM_VERSION="${PROJECT_VERSION}" SCRIM_ABI_VERSION_BUILT=${SCRIM_SOVERSION})
add_library(scrim_embed STATIC scrim_c.cpp)
target_link_libraries(scrim_embed PUBLIC scrim_app)
target_compile_definitions(scrim_embed PRIVATE ${c_api_definitions})

if(NOT CMAKE_POSITION_INDEPENDENT_CODE)
  message(STATUS "scrim: no libscrim.so (the parts are not position-independent in this build); install rules left out")
  return()
endif()

# libscrim.so: the C API and scrim::Renderer exported (exports.map), everything else local
# (the C API's calls pull renderer.cpp's object, and with it all of Renderer, out of scrim_app).
add_library(scrim_shared SHARED scrim_c.cpp)
target_link_libraries(scrim_shared PRIVATE scrim_app)
target_compile_definitions(scrim_shared PRIVATE ${c_api_definitions})
set_target_properties(scrim_shared PROPERTIES OUTPUT_NAME scrim VERSION ${PROJECT_VERSION} SOVERSION ${SCRIM_SOVERSION}
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib INSTALL_RPATH_USE_LINK_PATH ON)
target_link_options(scrim_shared PRIVATE -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/exports.map)
if(NOT CMAKE_CXX_FLAGS MATCHES "sanitize")  # sanitizer runtimes come with the program
  target_link_options(scrim_shared PRIVATE -Wl,--no-undefined)
endif()

# libscrim.a: every part in one archive (an ar MRI script), so that a static link names one
# library and the external ones listed in scrim.pc / scrim::scrim_static.
set(static_parts)
foreach(part embed app render render_gl partition gpu gpu_cuda composite model comm schedule scene volume image base)
  if(TARGET scrim_${part})
    list(APPEND static_parts scrim_${part})
  endif()
endforeach()
set(static_archive ${PROJECT_BINARY_DIR}/lib/libscrim.a)
set(mri "CREATE ${static_archive}\n")
foreach(part ${static_parts})
  string(APPEND mri "ADDLIB $<TARGET_FILE:${part}>\n")
endforeach()
string(APPEND mri "SAVE\nEND\n")
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/libscrim.mri CONTENT "${mri}")
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/merge_archives.sh
     CONTENT "set -e\nrm -f '${static_archive}'\n'${CMAKE_AR}' -M < '${CMAKE_CURRENT_BINARY_DIR}/libscrim.mri'\n")
add_custom_command(OUTPUT ${static_archive}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/lib
  COMMAND sh ${CMAKE_CURRENT_BINARY_DIR}/merge_archives.sh
  DEPENDS ${static_parts} ${CMAKE_CURRENT_BINARY_DIR}/libscrim.mri ${CMAKE_CURRENT_BINARY_DIR}/merge_archives.sh
  COMMENT "Merging the parts into lib/libscrim.a")
add_custom_target(scrim_static ALL DEPENDS ${static_archive})

# Imported targets are seen only in the folder that found them: find the parts' own here again.
if(TARGET scrim_render_gl)
  set(OpenGL_GL_PREFERENCE GLVND)
  find_package(OpenGL QUIET COMPONENTS OpenGL EGL)
endif()
find_package(Threads QUIET)
find_package(JPEG QUIET)  # scrim serve's drag frames (src/app), when libjpeg was found there
# The external libraries a static link needs, by name (scrim.pc) and found again by the package
# (scrimConfig.cmake): static_usage.cmake.
include(static_usage.cmake)

# The Fortran module (use scrim), where a Fortran compiler exists (gfortran: scripts/setup).
include(CheckLanguage)
check_language(Fortran)
set(SCRIM_HAVE_FORTRAN OFF)
if(CMAKE_Fortran_COMPILER)
  enable_language(Fortran)
  set(SCRIM_HAVE_FORTRAN ON)
  set(fortran_modules ${PROJECT_BINARY_DIR}/fortran)
  # One compile of the module (one scrim.mod) for both libraries: libscrim_fortran.so over
  # libscrim.so, and libscrim_fortran.a for a static link with libscrim.a.
  add_library(scrim_fortran_objects OBJECT scrim.f90)
  set_target_properties(scrim_fortran_objects PROPERTIES POSITION_INDEPENDENT_CODE ON Fortran_MODULE_DIRECTORY ${fortran_modules})
  add_library(scrim_fortran SHARED $<TARGET_OBJECTS:scrim_fortran_objects>)
  target_link_libraries(scrim_fortran PRIVATE scrim_shared)
  add_library(scrim_fortran_static STATIC $<TARGET_OBJECTS:scrim_fortran_objects>)
  set_target_properties(scrim_fortran_static PROPERTIES OUTPUT_NAME scrim_fortran ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
  set_target_properties(scrim_fortran PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${SCRIM_SOVERSION}
                        LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib
                        INSTALL_RPATH "$ORIGIN")  # libscrim.so.N beside it, wherever the prefix is
  install(TARGETS scrim_fortran scrim_fortran_static LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(FILES ${fortran_modules}/scrim.mod DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/scrim/fortran)
else()
  message(STATUS "scrim: no Fortran compiler, the Fortran module is left out (install gfortran)")
endif()

# --- cmake --install ------------------------------------------------------------------------
if(DEFINED SKBUILD)  # pip install . builds and installs the Python module alone
  return()
endif()
set_target_properties(scrim PROPERTIES INSTALL_RPATH_USE_LINK_PATH ON)
install(TARGETS scrim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS scrim_shared LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES ${static_archive} DESTINATION ${CMAKE_INSTALL_LIBDIR})
# The API's headers: the C header and the C++ ones with what they include.
install(FILES ${PROJECT_SOURCE_DIR}/include/scrim.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${PROJECT_SOURCE_DIR}/include/scrim/renderer.hpp ${PROJECT_SOURCE_DIR}/include/scrim/movie.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/scrim)
install(FILES ${PROJECT_SOURCE_DIR}/include/scrim/base/error.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/scrim/base)
install(FILES ${PROJECT_SOURCE_DIR}/include/scrim/volume/scalar_type.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/scrim/volume)

set(config_dir ${CMAKE_INSTALL_LIBDIR}/cmake/scrim)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/scrimConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/scrimConfig.cmake
                              INSTALL_DESTINATION ${config_dir} PATH_VARS CMAKE_INSTALL_LIBDIR CMAKE_INSTALL_INCLUDEDIR)
# 0.x: a minor version may change the API (the SONAME says when the ABI does).
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/scrimConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/scrimConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/scrimConfigVersion.cmake
        DESTINATION ${config_dir})
foreach(pc scrim scrim-fortran)
  if(pc STREQUAL "scrim" OR SCRIM_HAVE_FORTRAN)
    configure_file(${PROJECT_SOURCE_DIR}/cmake/${pc}.pc.in ${CMAKE_CURRENT_BINARY_DIR}/${pc}.pc @ONLY)
    install(FILES ${CMAKE_CURRENT_BINARY_DIR}/${pc}.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
  endif()
endforeach()
