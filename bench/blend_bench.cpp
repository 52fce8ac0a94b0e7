// Blend-kernel benchmark: front-to-back *over* of two W×H RGBA float images into a third,
// against memcpy of one such image, alternated round by round in one run.
//
// Bandwidth counts the bytes a kernel must move: over reads two images and writes one
// (3 × 16·W·H bytes); memcpy reads one and writes one (2 × 16·W·H). Both run on the same
// number of OpenMP threads, each on its own contiguous part.
//
//   build/bin/blend_bench [--size 2048x2048] [--threads 1,2] [--rounds 15] [--json FILE]
#include <CLI/CLI.hpp>
#include <omp.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <vector>

#include <nlohmann/json.hpp>

#include "scrim/base/aligned_buffer.hpp"
#include "scrim/base/strings.hpp"
#include "scrim/base/timer.hpp"
#include "scrim/image/blend.hpp"

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

void parallel_memcpy(float* dst, const float* src, std::size_t floats, int threads) {
#pragma omp parallel num_threads(threads)
  {
    const std::size_t id = static_cast<std::size_t>(omp_get_thread_num());
    const std::size_t count = static_cast<std::size_t>(omp_get_num_threads());
    std::size_t chunk = (floats + count - 1) / count;
    chunk = (chunk + 63) / 64 * 64;
    std::size_t begin = std::min(floats, id * chunk), end = std::min(floats, begin + chunk);
    if (begin < end) std::memcpy(dst + begin, src + begin, (end - begin) * sizeof(float));
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string size = "2048x2048", threads_list = "1,2", json_path;
  int rounds = 15;
  CLI::App app{"scrim blend-kernel benchmark"};
  app.add_option("--size", size);
  app.add_option("--threads", threads_list);
  app.add_option("--rounds", rounds);
  app.add_option("--json", json_path);
  CLI11_PARSE(app, argc, argv);
  const std::vector<std::string> dims = scrim::split(size, "x");
  int64_t w = 0, h = 0;
  try {
    if (dims.size() == 2) w = std::stoll(dims[0]), h = std::stoll(dims[1]);
  } catch (const std::exception&) {
  }
  if (w < 1 || h < 1 || w > 65536 || h > 65536) {
    std::fprintf(stderr, "blend_bench: error: --size '%s' must be WxH, each from 1 to 65536 (e.g. 2048x2048)\n", size.c_str());
    return 2;
  }
  const int64_t pixels = w * h;
  const std::size_t floats = static_cast<std::size_t>(4 * pixels);
  scrim::AlignedBuffer<float> front(floats), back(floats), out(floats);
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(0, 1);
  for (std::size_t i = 0; i < floats; i += 4) {
    for (scrim::AlignedBuffer<float>* im : {&front, &back}) {
      float a = u(rng);
      (*im)[i] = a * u(rng);
      (*im)[i + 1] = a * u(rng);
      (*im)[i + 2] = a * u(rng);
      (*im)[i + 3] = a;
    }
  }
  out.fill(0.0f);  // touch every page before timing
  const double image_bytes = static_cast<double>(floats * sizeof(float));
  nlohmann::json results = nlohmann::json::array();
  for (const std::string& t : scrim::split(threads_list, ",")) {
    const int threads = std::stoi(t);
    std::vector<double> over_gbs, copy_gbs, ratios;
    for (int r = 0; r < rounds + 1; ++r) {
      scrim::Stopwatch a;
      scrim::image::blend_over(front.data(), back.data(), out.data(), pixels, threads);
      double over_s = a.seconds();
      scrim::Stopwatch b;
      parallel_memcpy(out.data(), front.data(), floats, threads);
      double copy_s = b.seconds();
      if (r == 0) continue;  // warm-up
      over_gbs.push_back(3 * image_bytes / over_s / 1e9);
      copy_gbs.push_back(2 * image_bytes / copy_s / 1e9);
      ratios.push_back(over_gbs.back() / copy_gbs.back());
    }
    nlohmann::json j = {{"size", size},
                        {"threads", threads},
                        {"rounds", rounds},
                        {"over_gb_s_median", median(over_gbs)},
                        {"memcpy_gb_s_median", median(copy_gbs)},
                        {"over_over_memcpy_median", median(ratios)}};
    std::printf("%s  %d thread%s  over %.1f GB/s  memcpy %.1f GB/s  ratio %.2f\n", size.c_str(), threads,
                threads == 1 ? " " : "s", median(over_gbs), median(copy_gbs), median(ratios));
    results.push_back(j);
  }
  if (!json_path.empty()) std::ofstream(json_path) << results.dump(2) << "\n";
  return 0;
}
