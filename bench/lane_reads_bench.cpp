// What one SIMD step's memory reads cost on this CPU: AVX2 gathers against lane-by-lane loads
// (the choice render/simd.hpp makes), for the shapes the marcher reads — four 32-bit reads per
// lane at four offsets (a cell's voxel pairs), one 16-byte table entry per lane, one 32-bit
// macro-cell flag per lane. Indices are random within `--span` 32-bit words (16 KiB: L1).
//
//   build/bin/lane_reads_bench [--span 4096] [--rounds 5]
#include <immintrin.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#if defined(__AVX2__)
namespace {

int32_t read32(const char* p) {
  int32_t v;
  std::memcpy(&v, p, 4);
  return v;
}

__m256i inserted(const char* base, const int32_t* lane, int offset) {
  auto at = [&](int k) { return read32(base + lane[k] + offset); };
  __m128i lo = _mm_cvtsi32_si128(at(0)), hi = _mm_cvtsi32_si128(at(4));
  lo = _mm_insert_epi32(lo, at(1), 1);
  hi = _mm_insert_epi32(hi, at(5), 1);
  lo = _mm_insert_epi32(lo, at(2), 2);
  hi = _mm_insert_epi32(hi, at(6), 2);
  lo = _mm_insert_epi32(lo, at(3), 3);
  hi = _mm_insert_epi32(hi, at(7), 3);
  return _mm256_inserti128_si256(_mm256_castsi128_si256(lo), hi, 1);
}

}  // namespace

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
    __m256i a = _mm256_i32gather_epi32(b, _mm256_slli_epi32(ix, 2), 1);
    __m256i c = _mm256_i32gather_epi32(b + ny, _mm256_slli_epi32(ix, 2), 1);
    __m256i d = _mm256_i32gather_epi32(b + nz, _mm256_slli_epi32(ix, 2), 1);
    __m256i e = _mm256_i32gather_epi32(b + nyz, _mm256_slli_epi32(ix, 2), 1);
    return _mm256_add_epi32(_mm256_add_epi32(a, c), _mm256_add_epi32(d, e));
  });
  time("voxels: 4 × 8 loads + inserts", [&](__m256i ix) {
    alignas(32) int32_t lane[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(lane), _mm256_slli_epi32(ix, 2));
    asm("" : "+m"(lane));  // read the offsets back from memory, as render/simd.hpp does
    __m256i a = inserted(base, lane, 0), c = inserted(base, lane, 4 * ny), d = inserted(base, lane, 4 * nz),
            e = inserted(base, lane, 4 * nyz);
    return _mm256_add_epi32(_mm256_add_epi32(a, c), _mm256_add_epi32(d, e));
  });
  time("table entry: 4 vpgatherdq", [&](__m256i ix) {
    const auto* q = reinterpret_cast<const long long*>(base);
    const __m256i e = ix, e2 = _mm256_add_epi32(ix, _mm256_set1_epi32(2));
    __m256i a = _mm256_i32gather_epi64(q, _mm256_castsi256_si128(e), 4);
    __m256i b = _mm256_i32gather_epi64(q, _mm256_extracti128_si256(e, 1), 4);
    __m256i c = _mm256_i32gather_epi64(q, _mm256_castsi256_si128(e2), 4);
    __m256i d = _mm256_i32gather_epi64(q, _mm256_extracti128_si256(e2, 1), 4);
    return _mm256_add_epi32(_mm256_add_epi32(a, b), _mm256_add_epi32(c, d));
  });
  time("table entry: 8 × 128-bit loads + transpose", [&](__m256i ix) {
    alignas(32) int32_t lane[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(lane), ix);
    asm("" : "+m"(lane));
    const int* b = reinterpret_cast<const int*>(base);
    auto at = [&](int k) { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(b + lane[k])); };
    const __m256i ae = _mm256_set_m128i(at(4), at(0)), bf = _mm256_set_m128i(at(5), at(1));
    const __m256i cg = _mm256_set_m128i(at(6), at(2)), dh = _mm256_set_m128i(at(7), at(3));
    const __m256i t0 = _mm256_unpacklo_epi32(ae, bf), t1 = _mm256_unpackhi_epi32(ae, bf);
    const __m256i t2 = _mm256_unpacklo_epi32(cg, dh), t3 = _mm256_unpackhi_epi32(cg, dh);
    return _mm256_add_epi32(_mm256_add_epi32(_mm256_unpacklo_epi64(t0, t2), _mm256_unpackhi_epi64(t0, t2)),
                            _mm256_add_epi32(_mm256_unpacklo_epi64(t1, t3), _mm256_unpackhi_epi64(t1, t3)));
  });
  time("cell flag: 1 vpgatherdd", [&](__m256i ix) { return _mm256_i32gather_epi32(reinterpret_cast<const int*>(base), ix, 4); });
  time("cell flag: 8 loads + inserts", [&](__m256i ix) {
    alignas(32) int32_t lane[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(lane), _mm256_slli_epi32(ix, 2));
    asm("" : "+m"(lane));  // read the offsets back from memory, as render/simd.hpp does
    return inserted(base, lane, 0);
  });
  return 0;
}
#else
int main() {
  std::printf("lane_reads_bench: built without AVX2\n");
  return 0;
}
#endif
