# What a static link of libscrim.a needs besides MPI and OpenMP, in forms that hold on another
# machine: no library file of this one is named (issue 38).
#
#   SCRIM_STATIC_PC_LIBS      scrim.pc's Libs.private: -lNAME (with -LDIR where DIR is not one the
#                             linker searches anyway), -pthread, -ldl ...
#   SCRIM_STATIC_CMAKE        scrimConfig.cmake's lines that find them again where the package is
#                             used — imported targets by their own packages (PNG::PNG, ZLIB::ZLIB,
#                             OpenGL::EGL, PkgConfig::NETCDF), other libraries by name with the
#                             folder scrim was built with as a hint — into _scrim_static_libs, and
#                             what is not found into _scrim_static_missing.

# The external link items under `target`: imported targets, library files and -l flags; scrim's
# own parts are walked through, MPI and OpenMP left out (the consumer's own find_package).
function(scrim_static_items target out)
  set(seen ${${out}})
  get_target_property(items ${target} LINK_LIBRARIES)
  get_target_property(interface ${target} INTERFACE_LINK_LIBRARIES)
  foreach(item IN LISTS items interface)
    if(item MATCHES "^\\$<LINK_ONLY:([^>]+)>$")  # a static library's private dependency
      set(item ${CMAKE_MATCH_1})
    endif()
    if(NOT item OR item MATCHES "^\\$<" OR item MATCHES "^(MPI|OpenMP)::" OR item IN_LIST seen)
      continue()
    endif()
    list(APPEND seen ${item})
    if(TARGET ${item})
      get_target_property(imported ${item} IMPORTED)
      if(NOT imported)
        scrim_static_items(${item} seen)
      endif()
    endif()
  endforeach()
  set(${out} ${seen} PARENT_SCOPE)
endfunction()

set(_implicit_dirs ${CMAKE_CXX_IMPLICIT_LINK_DIRECTORIES} ${CMAKE_C_IMPLICIT_LINK_DIRECTORIES})

# -lNAME for a library file, with -LDIR where the linker would not look.
function(scrim_pc_flags file out)
  get_filename_component(dir ${file} DIRECTORY)
  get_filename_component(name ${file} NAME)
  string(REGEX REPLACE "^lib" "" name ${name})
  string(REGEX REPLACE "\\.(so|a)(\\.[0-9.]*)?$" "" name ${name})
  set(flags)
  if(NOT dir IN_LIST _implicit_dirs)
    list(APPEND flags -L${dir})
  endif()
  list(APPEND flags -l${name})
  set(${out} ${flags} PARENT_SCOPE)
endfunction()

set(_static_items)
scrim_static_items(scrim_embed _static_items)
set(_pc_flags)
set(SCRIM_STATIC_CMAKE "set(_scrim_static_libs)\nset(_scrim_static_missing)\n")
set(_found_packages)
foreach(item ${_static_items})
  if(item MATCHES "^scrim_")
    continue()
  endif()
  if(TARGET ${item})
    get_target_property(type ${item} TYPE)
    get_target_property(links ${item} INTERFACE_LINK_LIBRARIES)
    if(item MATCHES "^PkgConfig::(.+)$")  # found by pkg-config: its module again (under a name of ours)
      set(module ${${CMAKE_MATCH_1}_MODULE_NAME})  # pkg_search_module's; pkg_check_modules(NETCDF ... netcdf)'s is its prefix
      if(NOT module)
        string(TOLOWER ${CMAKE_MATCH_1} module)
      endif()
      string(MAKE_C_IDENTIFIER "_scrim_pc_${module}" prefix)
      string(APPEND SCRIM_STATIC_CMAKE
             "find_package(PkgConfig QUIET)\n"
             "if(PkgConfig_FOUND)\n  pkg_check_modules(${prefix} QUIET IMPORTED_TARGET ${module})\nendif()\n")
      # scrim.pc: its libraries by name (Requires.private would bring the module's own static
      # list: netcdf's names serial HDF5's folder and libraries scrim does not link).
      foreach(file ${links})
        if(file MATCHES "^/")
          scrim_pc_flags(${file} flags)
          list(APPEND _pc_flags ${flags})
        endif()
      endforeach()
      set(item PkgConfig::${prefix})
    elseif(type STREQUAL "INTERFACE_LIBRARY" AND NOT links AND NOT item STREQUAL "Threads::Threads")
      continue()  # header-only (CLI11, nlohmann_json)
    else()
      string(REGEX REPLACE "::.*" "" package ${item})
      if(NOT package IN_LIST _found_packages)
        list(APPEND _found_packages ${package})
        if(package STREQUAL "OpenGL")
          string(APPEND SCRIM_STATIC_CMAKE "set(OpenGL_GL_PREFERENCE GLVND)\nfind_package(OpenGL QUIET COMPONENTS OpenGL EGL)\n")
        else()
          string(APPEND SCRIM_STATIC_CMAKE "find_package(${package} QUIET)\n")
        endif()
      endif()
      if(item STREQUAL "Threads::Threads")
        list(APPEND _pc_flags -pthread)
      else()
        get_target_property(location ${item} IMPORTED_LOCATION_RELEASE)
        if(NOT location)
          get_target_property(location ${item} IMPORTED_LOCATION)
        endif()
        if(location)
          scrim_pc_flags(${location} flags)
          list(APPEND _pc_flags ${flags})
        endif()
      endif()
    endif()
    string(APPEND SCRIM_STATIC_CMAKE
           "if(TARGET ${item})\n  list(APPEND _scrim_static_libs ${item})\nelse()\n  list(APPEND _scrim_static_missing ${item})\nendif()\n")
  elseif(item MATCHES "::")
    message(WARNING "scrim: ${item} is not visible in src/embed: find its package there too (the static link list leaves it out)")
  elseif(item MATCHES "^/")  # a library file: by name, its folder a hint
    scrim_pc_flags(${item} flags)
    list(APPEND _pc_flags ${flags})
    list(GET flags -1 lname)
    string(REGEX REPLACE "^-l" "" lname ${lname})
    get_filename_component(dir ${item} DIRECTORY)
    get_filename_component(file ${item} NAME)
    set(names ${lname})
    if(file MATCHES "\\.a$")  # keep it static (libcudart_static.a, libdl.a)
      set(names ${file} ${lname})
    endif()
    string(MAKE_C_IDENTIFIER "_scrim_static_${lname}" var)
    set(hint "")
    if(NOT dir IN_LIST _implicit_dirs)
      set(hint " HINTS \"${dir}\"")
    endif()
    string(APPEND SCRIM_STATIC_CMAKE
           "find_library(${var} NAMES ${names}${hint} NO_CACHE)\n"
           "if(${var})\n  list(APPEND _scrim_static_libs \${${var}})\nelse()\n  list(APPEND _scrim_static_missing lib${lname})\nendif()\n")
  else()  # -lrt, dl
    string(REGEX REPLACE "^-l" "" lname ${item})
    list(APPEND _pc_flags -l${lname})
    string(APPEND SCRIM_STATIC_CMAKE "list(APPEND _scrim_static_libs -l${lname})\n")
  endif()
endforeach()
list(APPEND _pc_flags -lstdc++ -lm)
list(REMOVE_DUPLICATES _pc_flags)
string(APPEND SCRIM_STATIC_CMAKE "list(APPEND _scrim_static_libs -lstdc++ -lm)\n")
set(SCRIM_STATIC_PC_LIBS "")
foreach(flag ${_pc_flags})
  string(APPEND SCRIM_STATIC_PC_LIBS " ${flag}")
endforeach()
string(REPLACE "\n" "\n  " SCRIM_STATIC_CMAKE_INDENTED "${SCRIM_STATIC_CMAKE}")  # inside scrimConfig.cmake's if()
