// Ray-casting benchmark: median and minimum frame time and samples per second for one volume,
// image size and thread count, with empty-space skipping on or off. The volume is loaded
// once; each frame is a full render (classification table, macro cells and ray casting).
//
//   build/bin/raycast_bench VOLUME [--size 512x512] [--threads N] [--frames 9] [--no-skip]
//                           [--step 0.5] [--tf Grayscale] [--opacity ramp] [--shade]
//                           [--azimuth 0 --elevation 0] [--json FILE]
#include <CLI/CLI.hpp>

#include <sys/resource.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <vector>

#include <nlohmann/json.hpp>

#include "scrim/base/strings.hpp"
#include "scrim/render/ray_caster.hpp"
#include "scrim/volume/volume_source.hpp"

int main(int argc, char** argv) {
  std::string volume_spec, size = "512x512", tf_name = "Grayscale", opacity = "ramp", json_path, dump_raw;
  int threads = 1, frames = 9;
  double step = 0.5, azimuth = 0, elevation = 0, zoom = 1;
  bool no_skip = false, shade = false;
  CLI::App app{"scrim ray-casting benchmark"};
  app.add_option("volume", volume_spec)->required();
  app.add_option("--size", size);
  app.add_option("--threads", threads);
  app.add_option("--frames", frames);
  app.add_option("--step", step);
  app.add_option("--tf", tf_name);
  app.add_option("--opacity", opacity);
  app.add_option("--azimuth", azimuth);
  app.add_option("--elevation", elevation);
  app.add_option("--zoom", zoom);
  app.add_flag("--no-skip", no_skip);
  app.add_flag("--shade", shade);
  app.add_option("--json", json_path);
  app.add_option("--dump-raw", dump_raw, "Also write the volume as raw voxels (for other renderers)");
  CLI11_PARSE(app, argc, argv);
  try {
    auto dims = scrim::split(size, "x");
    const int w = std::stoi(dims.at(0)), h = std::stoi(dims.at(1));
    auto source = scrim::volume::open_volume(volume_spec);
    const scrim::volume::Grid& grid = source->info().grid;
    scrim::volume::Volume data = source->read();
    scrim::volume::ValueRange range = data.range();
    scrim::scene::TransferFunctionSpec tf_spec;
    tf_spec.preset = tf_name;
    tf_spec.opacity = opacity;
    scrim::scene::TransferFunction tf = scrim::scene::make_transfer_function(tf_spec, range.lo, range.hi);
    scrim::scene::RenderSettings settings;
    settings.step = step;
    settings.threads = threads;
    settings.empty_space_skipping = !no_skip;
    settings.shade = shade;
    scrim::scene::Camera camera =
        scrim::scene::Camera::orbit(grid.world_bounds(), azimuth, elevation, zoom, {0, 1, 0}, w, h, 30, false);
    if (!dump_raw.empty())
      std::ofstream(dump_raw, std::ios::binary)
          .write(reinterpret_cast<const char*>(data.bytes().data()), static_cast<std::streamsize>(data.byte_count()));
    scrim::render::RayCaster caster(data, scrim::render::whole_volume_box(grid), tf, settings);
    caster.render(camera);  // warm-up
    // CPU time as well as wall time: on a shared machine a frame's wall time includes waiting
    // for a core, its CPU time (all threads) much less so.
    auto cpu_seconds = [] {
      rusage u{};
      getrusage(RUSAGE_SELF, &u);
      return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
             1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
    };
    std::vector<double> times, cpu;
    scrim::render::RenderStats stats;
    for (int f = 0; f < frames; ++f) {
      const double c0 = cpu_seconds();
      scrim::render::PartialImage frame = caster.render(camera);
      cpu.push_back(cpu_seconds() - c0);
      times.push_back(frame.stats.seconds);
      stats = frame.stats;
    }
    std::sort(times.begin(), times.end());
    std::sort(cpu.begin(), cpu.end());
    const double median = times[times.size() / 2], best = times.front();
    nlohmann::json j = {{"volume", volume_spec},   {"width", w},         {"height", h},
                        {"threads", threads},      {"skip", !no_skip},   {"shade", shade},
                        {"step", step},            {"frames", frames},   {"median_s", median},
                        {"min_s", best},            {"cpu_median_s", cpu[cpu.size() / 2]},           {"max_s", times.back()},
                        {"samples", stats.samples}, {"samples_skipped", stats.samples_skipped},
                        {"samples_per_s", static_cast<double>(stats.samples) / median},
                        {"dims", {grid.dims.x, grid.dims.y, grid.dims.z}},
                        {"type", std::string(scrim::volume::scalar_name(data.type()))},
                        {"camera",
                         {{"eye", {camera.eye().x, camera.eye().y, camera.eye().z}},
                          {"at", {camera.at().x, camera.at().y, camera.at().z}},
                          {"up", {camera.up().x, camera.up().y, camera.up().z}},
                          {"fov", camera.fov_deg()}}}};
    std::printf("%s\n", j.dump().c_str());
    if (!json_path.empty()) std::ofstream(json_path) << j.dump(2) << "\n";
  } catch (const std::exception& e) {
    std::fprintf(stderr, "raycast_bench: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
