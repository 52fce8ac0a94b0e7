// Image files: .npy round-trips exactly and is what NumPy reads (H×W×4 float32, row 0 on top);
// PNG holds the image composited over the background (or straight alpha when transparent);
// unknown extensions are refused and a failed write leaves no file behind.
#include <gtest/gtest.h>
#include <gmock/gmock.h>
#include <png.h>

#include <cstdlib>

#include "scrim/base/error.hpp"
#include "scrim/image/image_io.hpp"
#include "test_support.hpp"

namespace scrim {
namespace {

using image::Image;

Image gradient(int w, int h) {
  Image im(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float* p = im.row(y) + 4 * x;
      float a = static_cast<float>(x + 1) / w;
      p[0] = a * 0.5f;
      p[1] = a * static_cast<float>(y) / h;
      p[2] = 0;
      p[3] = a;
    }
  return im;
}

std::vector<uint8_t> read_png(const std::filesystem::path& path, int& w, int& h, int& channels) {
  FILE* f = std::fopen(path.c_str(), "rb");
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  png_init_io(png, f);
  png_read_info(png, info);
  w = static_cast<int>(png_get_image_width(png, info));
  h = static_cast<int>(png_get_image_height(png, info));
  channels = png_get_channels(png, info);
  std::vector<uint8_t> px(static_cast<std::size_t>(w) * h * channels);
  for (int y = 0; y < h; ++y) png_read_row(png, px.data() + static_cast<std::size_t>(y) * w * channels, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  std::fclose(f);
  return px;
}

TEST(Npy, RoundTripsExactly) {
  testing::TempDir dir;
  Image im = gradient(17, 9);
  image::write_npy(dir / "a.npy", im);
  Image back = image::read_npy(dir / "a.npy");
  EXPECT_EQ(back.width(), 17);
  EXPECT_EQ(back.height(), 9);
  EXPECT_EQ(image::max_abs_difference(im, back), 0.0f);
}

TEST(Npy, WritesPartialImagesAsFullScreens) {
  testing::TempDir dir;
  Image part(8, 6, Rect{2, 1, 5, 4});
  for (float& v : part.floats()) v = 0.75f;
  image::write_npy(dir / "p.npy", part);
  Image back = image::read_npy(dir / "p.npy");
  EXPECT_EQ(back.rect(), back.full_rect());
  EXPECT_EQ(image::max_abs_difference(part, back), 0.0f);
}

TEST(Npy, IsWhatNumPyReads) {
  testing::TempDir dir;
  image::write_npy(dir / "n.npy", gradient(5, 3));
  std::string script = "import numpy as np; a = np.load('" + (dir / "n.npy").string() +
                       "'); assert a.shape == (3, 5, 4) and a.dtype == np.float32; "
                       "assert abs(a[0, 4, 3] - 1.0) < 1e-7 and abs(a[2, 0, 1] - 0.2 * 2 / 3) < 1e-6; print('ok')";
  EXPECT_EQ(std::system(("/usr/bin/python3 -c \"" + script + "\" > /dev/null").c_str()), 0);
}

TEST(Png, CompositesOverTheBackground) {
  testing::TempDir dir;
  Image im = gradient(8, 4);
  image::PngOptions options;
  options.background = {0.2f, 0.4f, 1.0f, 1.0f};
  image::write_png(dir / "a.png", im, options);
  int w, h, ch;
  std::vector<uint8_t> px = read_png(dir / "a.png", w, h, ch);
  ASSERT_EQ(w, 8);
  ASSERT_EQ(h, 4);
  ASSERT_EQ(ch, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      image::Rgba p = im.at(x, y);
      const uint8_t* q = px.data() + (y * w + x) * 3;
      EXPECT_NEAR(q[0], (p.r + (1 - p.a) * 0.2f) * 255, 0.51);
      EXPECT_NEAR(q[1], (p.g + (1 - p.a) * 0.4f) * 255, 0.51);
      EXPECT_NEAR(q[2], (p.b + (1 - p.a) * 1.0f) * 255, 0.51);
    }
}

TEST(Png, TransparentStoresStraightAlpha) {
  testing::TempDir dir;
  Image im = gradient(8, 4);
  image::PngOptions options;
  options.transparent = true;
  image::write_png(dir / "t.png", im, options);
  int w, h, ch;
  std::vector<uint8_t> px = read_png(dir / "t.png", w, h, ch);
  ASSERT_EQ(ch, 4);
  image::Rgba p = im.at(3, 2);
  const uint8_t* q = px.data() + (2 * w + 3) * 4;
  EXPECT_NEAR(q[0], p.r / p.a * 255, 0.51);
  EXPECT_NEAR(q[3], p.a * 255, 0.51);
}

TEST(ImageIo, RefusesUnknownExtensionsAndLeavesNoPartialFile) {
  testing::TempDir dir;
  try {
    image::write_image(dir / "a.tiff", gradient(2, 2), {});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("use .png"));
  }
  EXPECT_THROW(image::write_png(dir / "no-such-dir" / "a.png", gradient(2, 2), {}), Error);
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

}  // namespace
}  // namespace scrim
