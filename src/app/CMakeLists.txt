add_library(scrim_app STATIC render_command.cpp frame.cpp render_session.cpp render_session_changes.cpp session_outputs.cpp focus_planning.cpp scattered_volume.cpp embedded_render.cpp embedded_flags.cpp embedded_session.cpp sweep_command.cpp movie_output.cpp orbit_movie.cpp camera_path.cpp
            serve_command.cpp http_server.cpp frame_exchange.cpp view_request.cpp serve_page.cpp render_flags.cpp render_delay.cpp info_command.cpp composite_bench_command.cpp composite_bench.cpp bench_inputs.cpp composite_flags.cpp model_command.cpp calibrate_command.cpp cli_values.cpp volume_loading.cpp
            default_scene.cpp thread_limit.cpp exact_sampling.cpp clock_offset.cpp)
target_link_libraries(scrim_app PUBLIC scrim_render scrim_composite scrim_gpu scrim_partition scrim_model CLI11::CLI11)
# Blocks rendered in place, with their ghost exchange (issue 37).
target_sources(scrim_app PRIVATE block_render.cpp block_ghosts.cpp)
# Compositing several blocks per rank at scale, against one brick per rank (issue 37).
target_sources(scrim_app PRIVATE blocks_bench.cpp)
if(TARGET scrim_render_gl)  # --renderer gl
  target_link_libraries(scrim_app PUBLIC scrim_render_gl)
  target_sources(scrim_app PRIVATE gl_pass.cpp)
endif()
add_executable(scrim main.cpp)
target_compile_definitions(scrim PRIVATE SCRIM_VERSION="${PROJECT_VERSION}")
target_link_libraries(scrim PRIVATE scrim_app)
# Time series (issue 36): --time/--times movies, the prefetch of the next steps' bricks.
target_sources(scrim_app PRIVATE time_movie.cpp step_prefetch.cpp)
# The embedding C++ API (include/scrim/renderer.hpp), over render_embedded; the C API and the
# shared library build on it (src/embed).
target_sources(scrim_app PRIVATE renderer.cpp)
set_source_files_properties(renderer.cpp PROPERTIES COMPILE_DEFINITIONS SCRIM_VERSION="${PROJECT_VERSION}")
# scrim serve on a time series (issue 36's slider), and its JPEG frames while the user drags
# (issue 35; libjpeg-turbo from Debian). Without libjpeg the drag frames are PNGs.
target_sources(scrim_app PRIVATE served_volume.cpp jpeg_encoding.cpp)
find_package(JPEG)
if(JPEG_FOUND)
  target_link_libraries(scrim_app PRIVATE JPEG::JPEG)
  set_source_files_properties(jpeg_encoding.cpp PROPERTIES COMPILE_DEFINITIONS SCRIM_HAVE_JPEG)
endif()
# scrim::Movie (include/scrim/movie.hpp): a renderer's frames through MovieOutput (issue 38).
target_sources(scrim_app PRIVATE renderer_movie.cpp)
