find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per part; every TEST becomes its own CTest entry.
function(scrim_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_DEPS} GTest::gmock GTest::gtest GTest::gtest_main scrim_test_support)
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 120)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${T_TIMEOUT})
endfunction()

add_library(scrim_test_support STATIC support/test_support.cpp)
target_link_libraries(scrim_test_support PUBLIC scrim_flags GTest::gtest PNG::PNG)
find_package(MPI REQUIRED COMPONENTS CXX)
target_compile_definitions(scrim_test_support PUBLIC
  SCRIM_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
  SCRIM_BINARY="$<TARGET_FILE:scrim>"
  SCRIM_MPIEXEC="${MPIEXEC_EXECUTABLE}")
target_include_directories(scrim_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)

scrim_test(base_test SOURCES base/strings_test.cpp base/files_test.cpp DEPS scrim_base)
scrim_test(image_test SOURCES image/blend_test.cpp image/fill_test.cpp image/image_io_test.cpp image/sparse_image_test.cpp DEPS scrim_image)
scrim_test(volume_test SOURCES volume/readers_test.cpp volume/bad_input_test.cpp volume/region_test.cpp
           volume/synthetic_test.cpp volume/vti_test.cpp volume/hdf5_test.cpp DEPS scrim_volume)
scrim_test(scene_test SOURCES scene/camera_test.cpp scene/transfer_function_test.cpp scene/scene_test.cpp
           DEPS scrim_scene)
scrim_test(render_test SOURCES render/slab_test.cpp render/brick_test.cpp render/skipping_test.cpp
           render/classification_test.cpp render/marcher_test.cpp render/packet_test.cpp render/empty_space_jump_test.cpp render/depth_of_field_test.cpp
           render/ray_table_test.cpp DEPS scrim_render TIMEOUT 300)
scrim_test(model_test SOURCES model/cost_model_test.cpp model/compositor_choice_test.cpp model/auto_policy_test.cpp DEPS scrim_model)
scrim_test(partition_test SOURCES partition/kd_tree_test.cpp partition/box_order_test.cpp DEPS scrim_partition)
scrim_test(schedule_test SOURCES comm/schedule_test.cpp comm/tod_tree_layout_test.cpp comm/dsrb_scheduler_test.cpp DEPS scrim_schedule)
scrim_test(cli_test SOURCES app/cli_test.cpp app/scene_round_trip_test.cpp DEPS scrim_base TIMEOUT 300)
add_dependencies(cli_test scrim)
# Spawns mpirun itself; labelled mpi like the other multi-process tests.
scrim_test(distributed_test SOURCES app/distributed_test.cpp DEPS scrim_composite TIMEOUT 300)
add_dependencies(distributed_test scrim)
scrim_test(composite_bench_test SOURCES app/composite_bench_test.cpp DEPS scrim_image TIMEOUT 300)
add_dependencies(composite_bench_test scrim)
scrim_test(tod_tree_cli_test SOURCES app/tod_tree_cli_test.cpp DEPS scrim_image scrim_gpu TIMEOUT 300)
add_dependencies(tod_tree_cli_test scrim)
scrim_test(dof_cli_test SOURCES app/dof_cli_test.cpp DEPS scrim_image TIMEOUT 300)
add_dependencies(dof_cli_test scrim)
# scrim render --frames: orbit and camera-path movies from a warm session (issue 35).
scrim_test(movie_cli_test SOURCES app/movie_cli_test.cpp DEPS scrim_image nlohmann_json::nlohmann_json TIMEOUT 300)
add_dependencies(movie_cli_test scrim)
scrim_test(failure_injection_test SOURCES app/failure_injection_test.cpp DEPS scrim_composite TIMEOUT 300)
add_dependencies(failure_injection_test scrim)
scrim_test(bad_input_matrix_test SOURCES app/bad_input_matrix_test.cpp DEPS scrim_image TIMEOUT 120)
add_dependencies(bad_input_matrix_test scrim)
if(TARGET scrim_render_gl)  # --renderer gl (EGL + OpenGL found; llvmpipe in CI)
  scrim_test(gl_cli_test SOURCES app/gl_cli_test.cpp DEPS scrim_image nlohmann_json::nlohmann_json TIMEOUT 300)
  add_dependencies(gl_cli_test scrim)
endif()

# The simulation build (cmake --preset smpi, which scripts/test builds first) on 64 simulated
# ranks: exact images against the serial reference, and the timing-only mode completes; on 256
# ranks, the fixed compositors start their frames together (no frame of auto beats them all).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME smpi_selftest COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/simulate selftest)
set_tests_properties(smpi_selftest PROPERTIES TIMEOUT 240 LABELS mpi PROCESSORS 2)

# The Python module (import scrim): numpy in and out, the CLI's images and errors, mpi4py under
# mpirun, the examples.
if(TARGET _scrim)
  add_test(NAME python_module COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/python/tests)
  set_tests_properties(python_module PROPERTIES TIMEOUT 300 LABELS mpi PROCESSORS 2
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SCRIM_BINARY=$<TARGET_FILE:scrim>;OMP_NUM_THREADS=1")
endif()

# Time series (issue 36): every series form against the single file of its step, movies over
# --times against each step alone (one rank and two), missing and corrupt steps.
add_test(NAME time_series COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/volume/time_series_test.py)
set_tests_properties(time_series PROPERTIES TIMEOUT 240 LABELS mpi PROCESSORS 2
  ENVIRONMENT "SCRIM_BINARY=$<TARGET_FILE:scrim>")

# The depth-of-field study kit (study/): the stimuli generator (drives build/bin/scrim), the
# statistics against statsmodels, and a whole session in headless chromium.
add_test(NAME study_stimuli COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/study/tests/test_stimuli.py)
add_test(NAME study_analysis COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/study/tests/test_analysis.py)
add_test(NAME study_browser COMMAND node ${PROJECT_SOURCE_DIR}/study/tests/browser_test.mjs)
set_tests_properties(study_stimuli study_analysis study_browser PROPERTIES TIMEOUT 180)
# scrim serve in Chromium (issue 35): token, drag, still frames equal to scrim render, 1 and 4 ranks.
add_test(NAME serve_browser COMMAND node ${PROJECT_SOURCE_DIR}/tests/serve/serve_browser_test.mjs $<TARGET_FILE:scrim>)
set_tests_properties(serve_browser PROPERTIES TIMEOUT 300 LABELS mpi PROCESSORS 2)
# scrim serve's frame request parsed strictly: the view, a series' time step (issues 35, 36).
scrim_test(view_request_test SOURCES app/view_request_test.cpp DEPS scrim_app)
target_include_directories(view_request_test PRIVATE ${PROJECT_SOURCE_DIR}/src/app)

# Results and their citations (bench/README.md): every path the docs name exists, docs/ holds no
# results, every bench/results/ folder has its manifest; a run never writes over one unasked.
add_test(NAME doc_paths COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/docs/doc_paths_test.py)
add_test(NAME bench_run_folder COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/bench/run_folder_test.py)
set_tests_properties(doc_paths bench_run_folder PROPERTIES TIMEOUT 60)

# MPI tests: one CTest entry per process count, each under a timeout so that a deadlock fails.
add_library(scrim_mpi_test_main STATIC support/mpi_main.cpp)
target_link_libraries(scrim_mpi_test_main PUBLIC scrim_comm GTest::gmock GTest::gtest)
set(SCRIM_MPIEXEC ${MPIEXEC_EXECUTABLE} --oversubscribe --bind-to none)
function(scrim_mpi_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;DEPS;RANKS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_DEPS} scrim_mpi_test_main scrim_test_support)
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 120)
  endif()
  foreach(p ${T_RANKS})
    # Each test's Open MPI session directory under a base of its own: mpiruns started and ended
    # side by side under one base race to create and remove it ("mkdir ... File exists").
    set(session ${CMAKE_CURRENT_BINARY_DIR}/ompi-sessions/${name}.np${p})
    file(MAKE_DIRECTORY ${session})
    add_test(NAME ${name}.np${p} COMMAND ${SCRIM_MPIEXEC} -np ${p} $<TARGET_FILE:${name}>)
    set_tests_properties(${name}.np${p} PROPERTIES TIMEOUT ${T_TIMEOUT} LABELS mpi PROCESSORS 2
      ENVIRONMENT "OMP_NUM_THREADS=1;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1;OMPI_MCA_orte_tmpdir_base=${session}")
  endforeach()
endfunction()

scrim_test(compression_test SOURCES composite/compression_test.cpp DEPS scrim_composite)
target_include_directories(compression_test PRIVATE ${PROJECT_SOURCE_DIR}/src/composite)
scrim_test(blend_sweep_test SOURCES composite/blend_sweep_test.cpp DEPS scrim_composite)
target_include_directories(blend_sweep_test PRIVATE ${PROJECT_SOURCE_DIR}/src/composite)
scrim_test(wire_choice_test SOURCES composite/wire_choice_test.cpp DEPS scrim_composite)
target_include_directories(wire_choice_test PRIVATE ${PROJECT_SOURCE_DIR}/src/composite)
scrim_test(ordered_accumulator_test SOURCES composite/ordered_accumulator_test.cpp DEPS scrim_composite)
target_include_directories(ordered_accumulator_test PRIVATE ${PROJECT_SOURCE_DIR}/src/composite)
scrim_mpi_test(compositor_mpi_test SOURCES composite/compositor_mpi_test.cpp DEPS scrim_composite
               RANKS 1 2 3 4 5 7 8 9 12 16 17 TIMEOUT 240)
scrim_mpi_test(tod_tree_mpi_test SOURCES composite/tod_tree_mpi_test.cpp DEPS scrim_composite
               RANKS 1 2 3 4 5 7 8 9 12 16 17 25 TIMEOUT 240)
scrim_mpi_test(dsrb_mpi_test SOURCES composite/dsrb_mpi_test.cpp DEPS scrim_composite
               RANKS 1 2 3 4 5 6 7 8 9 12 16 17 TIMEOUT 240)
scrim_mpi_test(auto_compositor_mpi_test SOURCES composite/auto_compositor_mpi_test.cpp DEPS scrim_composite
               RANKS 1 2 3 4 5 8 TIMEOUT 240)

# Several partial images per rank, contiguous in the order and not (blocks in place, issue 37).
scrim_mpi_test(fragments_mpi_test SOURCES composite/fragments_mpi_test.cpp DEPS scrim_composite
               RANKS 1 2 3 4 5 6 7 8 TIMEOUT 120)

# Blocks rendered in place against the single-process render, and their ghost bytes (issue 37).
scrim_mpi_test(block_render_mpi_test SOURCES app/block_render_mpi_test.cpp DEPS scrim_app
               RANKS 1 2 3 4 5 6 7 8 TIMEOUT 180)

# The compositors' images, bytes and messages, bit for bit against a table recorded from the code
# before a restructuring (SCRIM_WRITE_BIT_HASHES=FILE records it).
scrim_mpi_test(bit_identity_mpi_test SOURCES composite/bit_identity_mpi_test.cpp
               DEPS scrim_composite scrim_gpu scrim_render scrim_partition scrim_volume RANKS 3 5 8 TIMEOUT 240)
target_compile_definitions(bit_identity_mpi_test PRIVATE
  SCRIM_BIT_HASHES="${CMAKE_CURRENT_SOURCE_DIR}/composite/bit_identity_hashes.txt")

# HDF5 per-rank hyperslab reads
scrim_mpi_test(hdf5_mpi_test SOURCES volume/hdf5_mpi_test.cpp DEPS scrim_volume scrim_partition RANKS 1 2 3 4)

# GPU ray casting through OpenGL (EGL, headless; llvmpipe in CI)
if(TARGET scrim_render_gl)
  scrim_test(gl_ray_caster_test SOURCES render/gl_ray_caster_test.cpp DEPS scrim_render_gl TIMEOUT 300)
endif()

# GPU compositing (ch. 5): every Device's kernels against the CPU kernels (the CUDA device's
# where a GPU is present), TOD-Tree on device memory against the CPU TOD-Tree over both
# transports, the bandwidth benchmark on the host device, and the CUDA code compiling with nvcc
# (a scratch configure with -DSCRIM_WITH_CUDA=ON; fails without nvcc: scripts/install-cuda-toolkit).
scrim_test(gpu_test SOURCES gpu/blend_kernels_test.cpp DEPS scrim_gpu)
scrim_mpi_test(device_tod_tree_mpi_test SOURCES gpu/device_tod_tree_mpi_test.cpp DEPS scrim_gpu
               RANKS 1 2 3 4 5 8 TIMEOUT 240)
if(TARGET gpu_blend_bench)
  add_test(NAME gpu_blend_bench_host COMMAND gpu_blend_bench --device host --size 64 --repeats 2)
  set_tests_properties(gpu_blend_bench_host PROPERTIES TIMEOUT 60 PASS_REGULAR_EXPRESSION "\"over_gbs\"")
endif()
add_test(NAME cuda_compile COMMAND ${CMAKE_COMMAND} -DSOURCE=${PROJECT_SOURCE_DIR}
         -DBINARY=${CMAKE_CURRENT_BINARY_DIR}/cuda_compile "-DNVCC=${CMAKE_CUDA_COMPILER}"
         -P ${CMAKE_CURRENT_SOURCE_DIR}/gpu/cuda_compile.cmake)
set_tests_properties(cuda_compile PROPERTIES TIMEOUT 180 PROCESSORS 2)

# Fuzz regressions: every input the fuzz targets (fuzz/) found, in tests/volume/fuzz_regressions/
# and tests/scene/fuzz_regressions/, is refused with a scrim::Error naming the problem.
scrim_test(fuzz_regression_test SOURCES volume/fuzz_regression_test.cpp scene/fuzz_regression_test.cpp
           DEPS scrim_volume scrim_scene)
target_compile_definitions(fuzz_regression_test PRIVATE SCRIM_FUZZ_REGRESSIONS="${CMAKE_CURRENT_SOURCE_DIR}")

# GPU ray casting through OpenGL, continued: llvmpipe JIT-compiles shaders with LLVM, which
# registers their unwind tables under libgcc's lock; ASan's slow unwinder (the asan preset's
# fast_unwind_on_malloc=0) takes that lock again from malloc and the process hangs. Fast
# unwinding for the tests that make a GL context (set once gtest_discover_tests has found them).
# gl_cli_test runs scrim under mpirun: with fast unwinding LeakSanitizer cannot attribute Open
# MPI's leaks of the plugins it unloads (their frames are "<unknown module>", not libmpi), so leak
# checking is off there; the same code's leaks are checked by gl_ray_caster_test (no MPI) and by
# the CPU tests of scrim under mpirun, which unwind slowly.
# The fuzz regressions include corrupt HDF5 files from which libhdf5 reads allocation sizes; it
# handles a NULL malloc, as glibc returns one, where ASan would abort instead
# (allocator_may_return_null).
set(asan_env_gl_ray_caster_test "string_append::fast_unwind_on_malloc=1")
set(asan_env_gl_cli_test "string_append::fast_unwind_on_malloc=1:detect_leaks=0")
set(asan_env_fuzz_regression_test "string_append::allocator_may_return_null=1")
foreach(t gl_ray_caster_test gl_cli_test fuzz_regression_test)
  if(TARGET ${t})
    file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/${t}_env.cmake
         "if(${t}_TESTS)\n"
         "  set_tests_properties(\${${t}_TESTS} PROPERTIES ENVIRONMENT_MODIFICATION\n"
         "                       \"ASAN_OPTIONS=${asan_env_${t}}\")\n"
         "endif()\n")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/${t}_env.cmake)
  endif()
endforeach()

# The IceT adapter against a bare icetCompositeImage loop on the same images (bench/icet_bare.cpp).
if(TARGET scrim_icet)  # bench/ builds icet_bare with it
  add_test(NAME icet_adapter_check COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/bench/icet_check_test.py
           ${PROJECT_BINARY_DIR})
else()
  add_test(NAME icet_adapter_check COMMAND ${CMAKE_COMMAND} -E echo
           "icet_adapter_check: skipped: IceT is absent (scripts/setup --install-only unpacks it)")
  set_tests_properties(icet_adapter_check PROPERTIES SKIP_REGULAR_EXPRESSION "skipped: IceT is absent")
endif()
set_tests_properties(icet_adapter_check PROPERTIES TIMEOUT 300 PROCESSORS 2 LABELS mpi)

# The drop-in IceT (src/icet_dropin, issue 40): one probe program, run on ParaView's IceT and on
# the drop-in, writes the same state, errors, callback arguments and images (within IceT's 8-bit
# rounding) on 1 to 9 ranks; the libraries export every function of IceT's headers and all
# that ParaView imports.
if(TARGET scrim_icet_core)
  add_executable(icet_probe icet_dropin/icet_probe.cpp)
  target_link_libraries(icet_probe PRIVATE scrim_icet_mpi scrim_icet_core scrim_icet_headers MPI::MPI_CXX)
  set_target_properties(icet_probe PROPERTIES SKIP_BUILD_RPATH TRUE)  # LD_LIBRARY_PATH picks IceT's or scrim's
  find_library(ICET_REFERENCE_CORE vtkIceTCore-pv5.11 HINTS ${PROJECT_SOURCE_DIR}/.deps/icet/lib NO_CACHE)
  find_library(ICET_REFERENCE_MPI vtkIceTMPI-pv5.11 HINTS ${PROJECT_SOURCE_DIR}/.deps/icet/lib NO_CACHE)
  if(ICET_REFERENCE_CORE AND ICET_REFERENCE_MPI)
    get_filename_component(icet_reference_dir ${ICET_REFERENCE_CORE} DIRECTORY)
    # auto (the default) on 1 to 5 ranks and on 9 (where IceT's radix-k takes two rounds, 3 × 3);
    # the other compositors SCRIM_ICET_COMPOSITOR names on 4.
    foreach(run 1:auto 2:auto 3:auto 4:auto 5:auto 9:auto 4:tod-tree 4:dsrb 4:radix-k)
      string(REPLACE ":" ";" run ${run})
      list(GET run 0 p)
      list(GET run 1 compositor)
      set(name icet_api.np${p})
      if(NOT compositor STREQUAL "auto")
        set(name icet_api.${compositor}.np${p})
      endif()
      set(session ${CMAKE_CURRENT_BINARY_DIR}/ompi-sessions/${name})
      file(MAKE_DIRECTORY ${session})
      add_test(NAME ${name}
               COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/icet_dropin/compare_with_icet.py
                       --probe $<TARGET_FILE:icet_probe> --icet ${icet_reference_dir} --ours ${PROJECT_BINARY_DIR}/icet-dropin
                       --ranks ${p} --mpiexec ${MPIEXEC_EXECUTABLE})
      set_tests_properties(${name} PROPERTIES TIMEOUT 180 LABELS mpi PROCESSORS 2
        ENVIRONMENT "SCRIM_ICET_COMPOSITOR=${compositor};OMP_NUM_THREADS=1;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1;OMPI_MCA_orte_tmpdir_base=${session}")
    endforeach()
  else()
    message(STATUS "icet_api tests: ParaView's IceT libraries not found (scripts/setup unpacks them into .deps/icet)")
  endif()
  # An unchanged ParaView (Debian's pvbatch) on its own IceT and on the drop-in, 2 to 4 ranks, a
  # volume and a surface scene (scripts/paraview-check). Skipped — reported as skipped — where
  # ParaView is not installed; left out of sanitizer builds, whose libraries pvbatch cannot load.
  if(CMAKE_CXX_FLAGS MATCHES "-fsanitize")
    message(STATUS "paraview_check: left out of this sanitizer build")
  else()
    add_test(NAME paraview_check COMMAND ${PROJECT_SOURCE_DIR}/scripts/paraview-check --timeout 300
                                         --dropin ${PROJECT_BINARY_DIR}/icet-dropin)
    set_tests_properties(paraview_check PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77 LABELS mpi PROCESSORS 2
                         ENVIRONMENT "OMP_NUM_THREADS=1")
  endif()
  # The pixel arithmetic on its own: the 8-bit blend and the depth rule against IceT's formulas,
  # the float path's one rounding against IceT's truncations.
  scrim_test(icet_pixel_rules_test SOURCES icet_dropin/pixel_rules_test.cpp ${PROJECT_SOURCE_DIR}/src/icet_dropin/merge_rules.cpp
             DEPS scrim_icet_headers scrim_composite)
  target_include_directories(icet_pixel_rules_test PRIVATE ${PROJECT_SOURCE_DIR}/src/icet_dropin)
  add_test(NAME icet_dropin_exports
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/icet_dropin/check_exports.py
                   --ours ${PROJECT_BINARY_DIR}/icet-dropin --headers ${SCRIM_ICET_HEADERS_DIR})
  set_tests_properties(icet_dropin_exports PROPERTIES TIMEOUT 60)
endif()

# Embedding (issue 38): the C API on 1-3 ranks (images against the one-process render, every
# error path's code and message, several communicators, a thousand create/render/destroy cycles).
# (np1's thousand cycles take 6 s here, about 4 minutes under ASan: hence the timeout.)
scrim_mpi_test(c_api_mpi_test SOURCES embed/c_api_mpi_test.cpp DEPS scrim_embed RANKS 1 2 3 TIMEOUT 600)
# Movies through the C API (scrim_movie_*): folder frames equal to render_to_file, an MP4, and
# every error path (bad path, existing output, calls out of order, destroy with a movie open).
scrim_mpi_test(c_api_movie_test SOURCES embed/c_api_movie_test.cpp DEPS scrim_embed RANKS 1 3 TIMEOUT 240)
# The installed package (cmake --install into a temporary prefix): files, SONAME and exports, the
# ABI check with the shared and the static library, and both mini-apps of examples/ built against
# the prefix (CMake and make + pkg-config) and run on 4 and 3 ranks, their frames against
# `scrim render` of the fields they dumped. Not in sanitizer builds: the mini-apps are built
# without the sanitizer runtime that an instrumented libscrim.so needs.
if(TARGET scrim_shared AND NOT CMAKE_CXX_FLAGS MATCHES "sanitize")
  add_test(NAME install_and_mini_apps
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/embed/install_test.py ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(install_and_mini_apps PROPERTIES TIMEOUT 400 LABELS mpi PROCESSORS 2)
endif()
# The Spack recipe without Spack: its variants, and scrim configured with exactly the arguments
# its cmake_args() returns (tests/embed/spack_recipe_test.py --install also builds and installs).
add_test(NAME spack_recipe COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/embed/spack_recipe_test.py ${PROJECT_SOURCE_DIR})
set_tests_properties(spack_recipe PROPERTIES TIMEOUT 300)
