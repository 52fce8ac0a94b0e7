// Blend bandwidth of a Device's kernels (src/gpu): bytes the over, under and alpha-strip kernels
// move per second on n×n premultiplied RGBA float32 images, against the device's peak memory
// bandwidth (memory clock · bus width · 2). Over reads two images and writes one (48 bytes a
// pixel), under reads two and writes one (acc in place, 48), alpha strip reads 16 and writes 12.
// Prints one JSON object; scripts/gpu-check reads it (target: over ≥ 80 % of peak).
//
//   gpu_blend_bench [--device cuda|host] [--size 4096] [--repeats 20]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "scrim/gpu/device.hpp"
#include "scrim/base/error.hpp"

namespace {

using scrim::gpu::Device;

// Seconds of one call of `kernel`, the median of `repeats` timed batches of `per_batch` calls
// (each batch ends with a synchronisation).
template <typename Kernel>
double seconds_per_call(Device& d, int repeats, int per_batch, Kernel kernel) {
  for (int i = 0; i < 3; ++i) kernel();  // warm-up: first launches load the module
  d.synchronize();
  std::vector<double> times;
  for (int r = 0; r < repeats; ++r) {
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < per_batch; ++i) kernel();
    d.synchronize();
    times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / per_batch);
  }
  std::sort(times.begin(), times.end());
  return times[times.size() / 2];
}

int run(int argc, char** argv) {
  std::string kind = "cuda";
  int size = 4096, repeats = 20;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw scrim::Error(a + " needs a value");
      return argv[++i];
    };
    if (a == "--device")
      kind = value();
    else if (a == "--size")
      size = std::atoi(value().c_str());
    else if (a == "--repeats")
      repeats = std::atoi(value().c_str());
    else
      throw scrim::Error("unknown argument " + a + "; usage: gpu_blend_bench [--device cuda|host] [--size N] [--repeats R]");
  }
  if (size < 1 || repeats < 1) throw scrim::Error("--size and --repeats must be at least 1");
  std::unique_ptr<Device> device = scrim::gpu::make_device(kind);
  Device& d = *device;
  const int64_t n = int64_t{size} * size;
  const auto floats = static_cast<std::size_t>(4 * n);
  // Premultiplied pixels (colour ≤ alpha), uploaded once.
  std::vector<float> host(floats);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0, 1);
  for (int64_t i = 0; i < n; ++i) {
    const float a = u(rng);
    for (int c = 0; c < 3; ++c) host[static_cast<std::size_t>(4 * i + c)] = a * u(rng);
    host[static_cast<std::size_t>(4 * i + 3)] = a;
  }
  scrim::gpu::DeviceBuffer front(d, floats), back(d, floats), out(d, floats), rgb(d, static_cast<std::size_t>(3 * n));
  d.copy(front.data(), host.data(), 4 * n, Device::Copy::HostToDevice);
  d.copy(back.data(), host.data(), 4 * n, Device::Copy::HostToDevice);
  d.synchronize();
  const int per_batch = d.is_host() ? 1 : 10;
  const scrim::image::Rgba bg{0.2f, 0.3f, 0.4f, 1.0f};
  const double t_over = seconds_per_call(d, repeats, per_batch, [&] { d.over(front.data(), back.data(), out.data(), n); });
  const double t_under = seconds_per_call(d, repeats, per_batch, [&] { d.under(out.data(), back.data(), n); });
  const double t_strip = seconds_per_call(d, repeats, per_batch, [&] { d.strip_alpha(front.data(), rgb.data(), n, bg); });
  const double pixel = double(n);
  const double over_gbs = 48 * pixel / t_over / 1e9, under_gbs = 48 * pixel / t_under / 1e9,
               strip_gbs = 28 * pixel / t_strip / 1e9;
  const scrim::gpu::DeviceInfo info = d.info();
  const double peak = info.peak_bandwidth_gbs;
  std::printf(
      "{\"device\": \"%s\", \"name\": \"%s\", \"size\": %d, \"pixels\": %lld, \"repeats\": %d,\n"
      " \"over_ms\": %.4f, \"under_ms\": %.4f, \"strip_alpha_ms\": %.4f,\n"
      " \"over_gbs\": %.1f, \"under_gbs\": %.1f, \"strip_alpha_gbs\": %.1f, \"peak_gbs\": %.1f,\n"
      " \"over_fraction_of_peak\": %.3f, \"under_fraction_of_peak\": %.3f}\n",
      info.kind.c_str(), info.name.c_str(), size, static_cast<long long>(n), repeats, 1e3 * t_over, 1e3 * t_under,
      1e3 * t_strip, over_gbs, under_gbs, strip_gbs, peak, peak > 0 ? over_gbs / peak : 0.0,
      peak > 0 ? under_gbs / peak : 0.0);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gpu_blend_bench: error: %s\n", e.what());
    return 1;
  }
}
