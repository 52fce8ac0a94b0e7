// Every Device's blend kernels (over, under, in front, background, alpha strip), copies and fills
// give bit for bit the pixels of the CPU kernels of image/blend.cpp (and of TOD-Tree's alpha
// strip) on random premultiplied images, contiguous and as pieces of wider images (pitches).
// The CUDA device's cases run where a GPU is present (scripts/gpu-check) and are skipped
// elsewhere; SCRIM_TEST_CUDA_TOLERANCE, when set, allows that much difference for it (the bound
// when one side fused multiply-adds and the other did not; gpu-check leaves it unset: exact).
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <random>

#include "scrim/gpu/device.hpp"
#include "scrim/gpu/mpi_cuda_support.hpp"
#include "scrim/base/error.hpp"
#include "scrim/image/blend.hpp"
#if defined(SCRIM_HAVE_CUDA)
#include "cuda_device.hpp"
#endif

namespace scrim {
namespace {

using gpu::Device;
using Copy = Device::Copy;

std::vector<float> random_pixels(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0, 1);
  std::vector<float> px(4 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const float a = u(rng) < 0.1f ? 0.0f : u(rng);  // some fully transparent pixels
    for (int c = 0; c < 3; ++c) px[4 * i + c] = a * u(rng);
    px[4 * i + 3] = a;
  }
  return px;
}

class DeviceKernels : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
#if defined(SCRIM_HAVE_CUDA)
    if (GetParam() == "cuda" && gpu::cuda_device_count() == 0)
      GTEST_SKIP() << "no GPU: the CUDA kernels are checked by scripts/gpu-check";
#endif
    device_ = gpu::make_device(GetParam());
    if (!device_->is_host())
      if (const char* t = std::getenv("SCRIM_TEST_CUDA_TOLERANCE")) tolerance_ = std::strtof(t, nullptr);
  }
  Device& d() { return *device_; }

  // Host floats → device, and back after `run`.
  std::vector<float> on_device(const std::vector<float>& host, gpu::DeviceBuffer& buffer) {
    buffer = gpu::DeviceBuffer(d(), host.size());
    d().copy(buffer.data(), host.data(), static_cast<int64_t>(host.size()), Copy::HostToDevice);
    return host;
  }
  std::vector<float> down(const gpu::DeviceBuffer& buffer) {
    std::vector<float> out(buffer.size());
    d().copy(out.data(), buffer.data(), static_cast<int64_t>(out.size()), Copy::DeviceToHost);
    d().synchronize();
    return out;
  }
  void expect_same(const std::vector<float>& got, const std::vector<float>& want, const char* what) {
    ASSERT_EQ(got.size(), want.size());
    for (std::size_t i = 0; i < got.size(); ++i) {
      const bool same = tolerance_ > 0 ? std::abs(got[i] - want[i]) <= tolerance_ : std::memcmp(&got[i], &want[i], 4) == 0;
      if (!same) {
        ADD_FAILURE() << what << " on " << GetParam() << ": float " << i << " (pixel " << i / 4 << ") is " << got[i]
                      << ", the CPU kernel gives " << want[i];
        return;
      }
    }
  }

  std::unique_ptr<Device> device_;
  float tolerance_ = 0;
};

// Odd sizes: a remainder after every vector width and every grid stride.
constexpr int64_t kPixels = 100003;

TEST_P(DeviceKernels, OverEqualsTheCpuKernel) {
  const auto f = random_pixels(kPixels, 1), b = random_pixels(kPixels, 2);
  std::vector<float> want(f.size());
  image::blend_over(f.data(), b.data(), want.data(), kPixels, 1);
  gpu::DeviceBuffer df, db, out(d(), f.size());
  on_device(f, df);
  on_device(b, db);
  d().over(df.data(), db.data(), out.data(), kPixels);
  expect_same(down(out), want, "over");
  d().over(df.data(), db.data(), db.data(), kPixels);  // out aliasing back
  expect_same(down(db), want, "over into back");
}

TEST_P(DeviceKernels, UnderAndInFrontEqualTheCpuKernels) {
  const auto a = random_pixels(kPixels, 3), b = random_pixels(kPixels, 4);
  std::vector<float> want_under = a, want_front = a;
  image::blend_under(want_under.data(), b.data(), kPixels, 1);
  image::blend_in_front(want_front.data(), b.data(), kPixels, 1);
  gpu::DeviceBuffer acc1, acc2, db;
  on_device(a, acc1);
  on_device(a, acc2);
  on_device(b, db);
  d().under(acc1.data(), db.data(), kPixels);
  d().in_front(acc2.data(), db.data(), kPixels);
  expect_same(down(acc1), want_under, "under");
  expect_same(down(acc2), want_front, "in front");
}

TEST_P(DeviceKernels, BackgroundAndAlphaStripEqualTheCpu) {
  const auto p = random_pixels(kPixels, 5);
  const image::Rgba bg{0.2f, 0.3f, 0.4f, 1.0f}, translucent{0.1f, 0.05f, 0.0f, 0.5f};
  for (image::Rgba c : {bg, translucent}) {
    std::vector<float> want = p;
    image::blend_background(want.data(), kPixels, c, 1);
    gpu::DeviceBuffer dp;
    on_device(p, dp);
    d().background(dp.data(), kPixels, c);
    expect_same(down(dp), want, "background");
  }
  // TOD-Tree's last step over an opaque background (composite/tod_tree.cpp, finish_region).
  std::vector<float> want(3 * kPixels);
  for (int64_t i = 0; i < kPixels; ++i) {
    const float t = 1 - p[4 * i + 3];
    want[3 * i + 0] = p[4 * i + 0] + t * bg.r;
    want[3 * i + 1] = p[4 * i + 1] + t * bg.g;
    want[3 * i + 2] = p[4 * i + 2] + t * bg.b;
  }
  gpu::DeviceBuffer dp, rgb(d(), want.size());
  on_device(p, dp);
  d().strip_alpha(dp.data(), rgb.data(), kPixels, bg);
  expect_same(down(rgb), want, "alpha strip");
}

// A piece of one image blended into a wider one, as TOD-Tree blends pieces: rows with pitches.
TEST_P(DeviceKernels, PiecesOfWiderImagesEqualRowByRowCpuBlends) {
  const int W = 301, H = 67;                 // the accumulator
  const int pw = 123, ph = 41, px = 17, py = 9;  // the piece inside it, from a source of width SW
  const int SW = 200, sx = 31, sy = 5;
  const auto acc = random_pixels(std::size_t{W} * H, 6), src = random_pixels(std::size_t{SW} * (sy + ph), 7);
  for (bool behind : {true, false}) {
    std::vector<float> want = acc;
    for (int y = 0; y < ph; ++y) {
      float* a = want.data() + 4 * ((int64_t{py} + y) * W + px);
      const float* s = src.data() + 4 * ((int64_t{sy} + y) * SW + sx);
      if (behind)
        image::blend_under(a, s, pw, 1);
      else
        image::blend_in_front(a, s, pw, 1);
    }
    gpu::DeviceBuffer da, ds;
    on_device(acc, da);
    on_device(src, ds);
    float* a = da.data() + 4 * (int64_t{py} * W + px);
    const float* s = ds.data() + 4 * (int64_t{sy} * SW + sx);
    if (behind)
      d().under(a, W, s, SW, pw, ph);
    else
      d().in_front(a, W, s, SW, pw, ph);
    expect_same(down(da), want, behind ? "under, pitched" : "in front, pitched");
  }
  // over with three pitches.
  std::vector<float> want = acc;
  for (int y = 0; y < ph; ++y) {
    float* o = want.data() + 4 * ((int64_t{py} + y) * W + px);
    const float* s = src.data() + 4 * ((int64_t{sy} + y) * SW + sx);
    image::blend_over(s, o, o, pw, 1);
  }
  gpu::DeviceBuffer da, ds;
  on_device(acc, da);
  on_device(src, ds);
  float* o = da.data() + 4 * (int64_t{py} * W + px);
  d().over(ds.data() + 4 * (int64_t{sy} * SW + sx), SW, o, W, o, W, pw, ph);
  expect_same(down(da), want, "over, pitched");
}

TEST_P(DeviceKernels, CopiesFillsAndImagesRoundTrip) {
  const int W = 57, H = 23;
  const auto p = random_pixels(std::size_t{W} * H, 8);
  gpu::DeviceBuffer dp;
  on_device(p, dp);
  // Zero a 10×5 block at (3, 4), then copy a 7×6 block from the host to (40, 12).
  std::vector<float> want = p;
  for (int y = 4; y < 9; ++y) std::fill_n(want.data() + 4 * (y * W + 3), 4 * 10, 0.0f);
  d().zero_rows(dp.data() + 4 * (4 * W + 3), 4 * W, 4 * 10, 5);
  const auto block = random_pixels(7 * 6, 9);
  for (int y = 0; y < 6; ++y) std::copy_n(block.data() + 4 * 7 * y, 4 * 7, want.data() + 4 * ((12 + y) * W + 40));
  d().copy_rows(dp.data() + 4 * (12 * W + 40), 4 * W, block.data(), 4 * 7, 4 * 7, 6, Copy::HostToDevice);
  expect_same(down(dp), want, "zero_rows and copy_rows");
  // DeviceImage: upload and download keep the rect and every pixel.
  image::Image host(W, H, Rect{5, 3, 50, 20});
  const auto q = random_pixels(static_cast<std::size_t>(host.pixel_count()), 10);
  std::copy(q.begin(), q.end(), host.floats().begin());
  gpu::DeviceImage dev = gpu::DeviceImage::upload(d(), host);
  image::Image back = dev.download();
  EXPECT_EQ(back.rect(), host.rect());
  EXPECT_EQ(std::memcmp(back.floats().data(), host.floats().data(), host.floats().size_bytes()), 0);
}

TEST_P(DeviceKernels, ReportsWhatItIs) {
  const gpu::DeviceInfo info = d().info();
  EXPECT_EQ(info.kind, GetParam());
  EXPECT_EQ(d().is_host(), GetParam() == "host");
  if (!d().is_host()) {
    EXPECT_GT(info.peak_bandwidth_gbs, 0) << info.name;
    EXPECT_FALSE(info.driver_version.empty());
  }
}

INSTANTIATE_TEST_SUITE_P(Devices, DeviceKernels, ::testing::ValuesIn(gpu::device_kinds()),
                         [](const auto& p) { return p.param; });

TEST(Devices, UnknownOrMissingDevicesFailWithAMessage) {
  try {
    gpu::make_device("tpu");
    FAIL() << "no error for --device tpu";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'tpu' is not known"), std::string::npos) << e.what();
  }
#if !defined(SCRIM_HAVE_CUDA)
  try {
    gpu::make_device("cuda");
    FAIL() << "no error for --device cuda in a build without CUDA";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("-DSCRIM_WITH_CUDA=ON"), std::string::npos) << e.what();
  }
#endif
}

TEST(Devices, MpiCudaAwarenessCanBeForcedAndSaysWhy) {
  ::setenv("SCRIM_CUDA_AWARE_MPI", "1", 1);
  EXPECT_TRUE(gpu::mpi_cuda_support().device_pointers);
  ::setenv("SCRIM_CUDA_AWARE_MPI", "0", 1);
  EXPECT_FALSE(gpu::mpi_cuda_support().device_pointers);
  ::unsetenv("SCRIM_CUDA_AWARE_MPI");
  const gpu::MpiCudaSupport s = gpu::mpi_cuda_support();
  EXPECT_FALSE(s.why.empty());
  // The host device's memory is host memory: MPI takes it as it is.
  EXPECT_TRUE(gpu::make_device("host")->mpi_can_take_device_pointers());
}

}  // namespace
}  // namespace scrim
