scrim_part(render SOURCES classification.cpp macro_cells.cpp ray_caster.cpp row_pairs.cpp depth_of_field.cpp
           DEPS scrim_scene scrim_volume scrim_image OpenMP::OpenMP_CXX)

# The GLSL ray caster (scrim/render/gl_ray_caster.hpp): an OpenGL 4.3 compute shader in a headless
# EGL context, built where EGL and GLVND's libOpenGL are found (Debian: libegl-dev, libopengl-dev;
# at run time an EGL driver: Mesa's libegl-mesa0 + libgl1-mesa-dri for llvmpipe, or NVIDIA's).
set(SCRIM_WITH_GL AUTO CACHE STRING "Build the OpenGL (EGL) ray caster: ON, OFF, or AUTO (when EGL and OpenGL are found)")
set(SCRIM_HAVE_GL OFF)
if(NOT SCRIM_WITH_GL STREQUAL "OFF" AND NOT SCRIM_SMPI)
  set(OpenGL_GL_PREFERENCE GLVND)
  if(SCRIM_WITH_GL STREQUAL "ON")
    find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
  else()
    find_package(OpenGL QUIET COMPONENTS OpenGL EGL)
  endif()
  if(TARGET OpenGL::OpenGL AND TARGET OpenGL::EGL)
    set(SCRIM_HAVE_GL ON)
    scrim_part(render_gl SOURCES gl_context.cpp gl_ray_caster.cpp DEPS scrim_render OpenGL::OpenGL OpenGL::EGL)
    target_compile_definitions(scrim_render_gl PUBLIC SCRIM_HAVE_GL)
  endif()
endif()
message(STATUS "scrim: OpenGL (EGL) ray caster ${SCRIM_HAVE_GL}")
