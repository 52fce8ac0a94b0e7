# The Python module: build/python/scrim/ holds the package (__init__.py copied, _scrim built),
# so PYTHONPATH=build/python imports it; `pip install .` (pyproject.toml) installs the same.
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG REQUIRED)
# NO_EXTRAS: no link-time optimisation of the module (the parts are already optimised; LTO only
# lengthened the link).
pybind11_add_module(_scrim NO_EXTRAS src/module.cpp)
target_link_libraries(_scrim PRIVATE scrim_app)
target_compile_definitions(_scrim PRIVATE SCRIM_VERSION="${PROJECT_VERSION}")
set(package_dir ${PROJECT_BINARY_DIR}/python/scrim)
set_target_properties(_scrim PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${package_dir})
add_custom_command(TARGET _scrim POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/scrim/__init__.py ${package_dir}/__init__.py)
# A change to __init__.py alone also reaches the build tree.
add_custom_target(scrim_python_package ALL
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/scrim/__init__.py ${package_dir}/__init__.py
  DEPENDS _scrim)
# pip install . (scikit-build-core) puts the package at the wheel's root; cmake --install into a
# prefix puts it where that prefix's Python looks (PYTHONPATH=PREFIX/lib/python3.X/site-packages).
set(python_package_destination scrim)
if(NOT DEFINED SKBUILD)
  include(GNUInstallDirs)
  set(python_package_destination ${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages/scrim)
  set_target_properties(_scrim PROPERTIES INSTALL_RPATH_USE_LINK_PATH ON)  # IceT outside the system's folders
endif()
install(TARGETS _scrim LIBRARY DESTINATION ${python_package_destination})
install(FILES scrim/__init__.py DESTINATION ${python_package_destination})
