// Sparse-image benchmark: run-length encoding of a W×H RGBA float image whose active pixels
// form a disc (a render's footprint) covering a given fraction of it, against memcpy of the
// dense image (what sending it in place costs on shared memory, roughly), and blending the runs
// under an accumulator against the dense blend; alternated round by round in one run.
//
//   build/bin/sparse_encode_bench [--size 1024x1024] [--fractions 0.1,0.25,0.5,0.9,1] [--rounds 15]
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <vector>

#include "scrim/base/strings.hpp"
#include "scrim/base/timer.hpp"
#include "scrim/image/blend.hpp"
#include "scrim/image/sparse_image.hpp"

namespace {

using scrim::image::Image;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// A disc of area fraction `f` of the image, alpha falling towards its edge.
Image disc(int w, int h, double f) {
  Image im(w, h);
  const double r = std::sqrt(f * w * h / std::numbers::pi), cx = w / 2.0, cy = h / 2.0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double d = std::hypot(x + 0.5 - cx, y + 0.5 - cy);
      if (d >= r && f < 1) continue;
      const float a = static_cast<float>(0.9 * (1 - d / (r + 1)) + 0.05);
      float* p = im.row(y) + 4 * x;
      p[0] = 0.8f * a, p[1] = 0.5f * a, p[2] = 0.3f * a, p[3] = a;
    }
  return im;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("Sparse-image encode and blend against memcpy and the dense blend");
  std::string size = "1024x1024", fractions = "0.1,0.25,0.5,0.9,1";
  int rounds = 15;
  app.add_option("--size", size)->capture_default_str();
  app.add_option("--fractions", fractions)->capture_default_str();
  app.add_option("--rounds", rounds)->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  const auto dims = scrim::split(size, "x");
  const int w = std::stoi(dims.at(0)), h = std::stoi(dims.at(1));
  std::printf("%dx%d, %d rounds, 1 thread; medians in ms\n%10s %10s %10s %10s %12s %10s\n", w, h, rounds, "active", "encode",
              "memcpy", "ratio", "blend runs", "blend dense");
  for (const std::string& text : scrim::split(fractions, ",")) {
    const double f = std::stod(text);
    const Image im = disc(w, h, f);
    Image copy(w, h), acc(w, h);
    std::vector<double> encode, memcpy_s, blend_runs, blend_dense;
    for (int round = 0; round < rounds; ++round) {
      scrim::Stopwatch c1;
      auto s = scrim::image::SparseImage::encode(im, im.rect(), scrim::image::PixelFormat::f32);
      encode.push_back(c1.seconds());
      scrim::Stopwatch c2;
      std::memcpy(copy.floats().data(), im.floats().data(), im.floats().size_bytes());
      memcpy_s.push_back(c2.seconds());
      scrim::Stopwatch c3;
      scrim::image::accumulate_under(acc, *s, 1);
      blend_runs.push_back(c3.seconds());
      scrim::Stopwatch c4;
      scrim::image::accumulate_under(acc, im, 1);
      blend_dense.push_back(c4.seconds());
    }
    std::printf("%10.2f %10.3f %10.3f %10.2f %12.3f %10.3f\n", f, 1e3 * median(encode), 1e3 * median(memcpy_s),
                median(encode) / median(memcpy_s), 1e3 * median(blend_runs), 1e3 * median(blend_dense));
  }
}
