// What one SIMD step's memory reads cost on this CPU: AVX2 gathers against lane-by-lane loads
// (the choice render/simd.hpp makes), for the shapes the marcher reads — four 32-bit reads per
// lane at four offsets (a cell's voxel pairs), one 16-byte table entry per lane, one 32-bit
// macro-cell flag per lane. Indices are random within `--span` 32-bit words (16 KiB: L1).
//
//   build/bin/lane_reads_bench [--span 4096] [--rounds 5]
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "../src/render/simd.hpp"

#if defined(SCRIM_HAVE_AVX2)
using scrim::render::simd::Avx2;

int main(int argc, char** argv) {
  int span = 4096, rounds = 5;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::string(argv[i]) == "--span") span = std::stoi(argv[i + 1]);
    if (std::string(argv[i]) == "--rounds") rounds = std::stoi(argv[i + 1]);
  }
  constexpr int kSteps = 1 << 12, kRepeats = 100;
  std::vector<int32_t> data(static_cast<std::size_t>(span) + 8192);
  std::mt19937 rng(1);
  for (int32_t& x : data) x = static_cast<int32_t>(rng());
  std::vector<int32_t> index(8 * kSteps);
  for (int32_t& x : index) x = static_cast<int32_t>(rng() % static_cast<unsigned>(span)) & ~3;  // 16-byte aligned entries
  const char* base = reinterpret_cast<const char*>(data.data());
  const int ny = 256, nz = 4096, nyz = ny + nz;
  auto time = [&](const char* name, auto step) {
    double best = 1e30;
    __m256i sum = _mm256_setzero_si256();
    for (int r = 0; r < rounds; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      for (int rep = 0; rep < kRepeats; ++rep)
        for (int i = 0; i < kSteps; ++i)
          sum = _mm256_add_epi32(sum, step(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(&index[8 * i]))));
      best = std::min(best, std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() /
                                (kRepeats * kSteps));
    }
    alignas(32) int32_t out[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(out), sum);
    std::printf("%-44s %6.2f ns a step (%d)\n", name, best, out[0] & 1);
  };
  time("offsets only (the loop)", [](__m256i ix) { return ix; });
  time("voxels: 4 vpgatherdd", [&](__m256i ix) {
    const int* b = reinterpret_cast<const int*>(base);
    __m256i a = _mm256_i32gather_epi32(b, ix, 4), c = _mm256_i32gather_epi32(b + ny, ix, 4);
    __m256i d = _mm256_i32gather_epi32(b + nz, ix, 4), e = _mm256_i32gather_epi32(b + nyz, ix, 4);
    return _mm256_add_epi32(_mm256_add_epi32(a, c), _mm256_add_epi32(d, e));
  });
  time("voxels: 4 × 8 loads + inserts (Avx2::load)", [&](__m256i ix) {
    const Avx2::Offsets o = Avx2::offsets(ix);
    __m256i a = Avx2::load<4, 4>(base, o), c = Avx2::load<4, 4>(base + 4 * ny, o), d = Avx2::load<4, 4>(base + 4 * nz, o),
            e = Avx2::load<4, 4>(base + 4 * nyz, o);
    return _mm256_add_epi32(_mm256_add_epi32(a, c), _mm256_add_epi32(d, e));
  });
  time("table entry: 4 vpgatherdq", [&](__m256i ix) {
    const auto* q = reinterpret_cast<const long long*>(base);
    const __m256i e = ix, e2 = _mm256_add_epi32(ix, _mm256_set1_epi32(2));  // ix: a multiple of 4 floats
    __m256i a = _mm256_i32gather_epi64(q, _mm256_castsi256_si128(e), 4);
    __m256i b = _mm256_i32gather_epi64(q, _mm256_extracti128_si256(e, 1), 4);
    __m256i c = _mm256_i32gather_epi64(q, _mm256_castsi256_si128(e2), 4);
    __m256i d = _mm256_i32gather_epi64(q, _mm256_extracti128_si256(e2, 1), 4);
    return _mm256_add_epi32(_mm256_add_epi32(a, b), _mm256_add_epi32(c, d));
  });
  time("table entry: 8 × 128-bit loads + transpose (Avx2::load_quads)", [&](__m256i ix) {
    __m256 x, y, z, w;
    Avx2::load_quads(reinterpret_cast<const float*>(base), _mm256_srli_epi32(ix, 2), x, y, z, w);
    return _mm256_castps_si256(_mm256_add_ps(_mm256_add_ps(x, y), _mm256_add_ps(z, w)));
  });
  time("cell flag: 1 vpgatherdd", [&](__m256i ix) { return _mm256_i32gather_epi32(reinterpret_cast<const int*>(base), ix, 4); });
  time("cell flag: 8 loads + inserts (Avx2::load)", [&](__m256i ix) { return Avx2::load<4, 4>(base, Avx2::offsets(ix)); });
  return 0;
}
#else
int main() {
  std::printf("lane_reads_bench: built without AVX2\n");
  return 0;
}
#endif
