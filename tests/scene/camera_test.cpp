// Cameras: projection and unprojection are inverse; pixel rays pass through the points that
// project to their pixel centres; orbit framing keeps the whole box in view; a box's screen
// rect holds every pixel whose ray meets the box; bad cameras are refused with a message.
#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <random>

#include "scrim/base/error.hpp"
#include "scrim/scene/camera.hpp"

namespace scrim {
namespace {

using ::testing::HasSubstr;

bool ray_meets_box(const scene::Ray& r, const Box3d& b) {
  double lo = r.t_min, hi = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (r.direction[a] == 0) {
      if (r.origin[a] < b.lo[a] || r.origin[a] > b.hi[a]) return false;
      continue;
    }
    double t1 = (b.lo[a] - r.origin[a]) / r.direction[a], t2 = (b.hi[a] - r.origin[a]) / r.direction[a];
    if (t1 > t2) std::swap(t1, t2);
    lo = std::max(lo, t1);
    hi = std::min(hi, t2);
  }
  return lo <= hi;
}

std::vector<scene::Camera> cameras() {
  std::vector<scene::Camera> out;
  Box3d box{{-1, 0, 2}, {3, 5, 4}};
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> az(-180, 180), el(-80, 80), zoom(0.5, 2.0);
  for (int i = 0; i < 20; ++i)
    for (bool ortho : {false, true})
      out.push_back(scene::Camera::orbit(box, az(rng), el(rng), zoom(rng), {0, 1, 0}, 64 + i, 48 + 2 * i,
                                         20 + 3 * i, ortho));
  out.emplace_back(Vec3d{10, 3, -7}, Vec3d{1, 2, 3}, Vec3d{0, 0, 1}, 50, 70, 60, false, 1);
  return out;
}

TEST(Camera, ProjectAndUnprojectAreInverse) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-5, 5);
  for (const scene::Camera& cam : cameras())
    for (int i = 0; i < 50; ++i) {
      Vec3d p{u(rng), u(rng), u(rng)};
      Vec3d q = cam.project(p);
      if (!cam.orthographic() && q.z <= 0.1) continue;  // behind the eye
      Vec3d back = cam.unproject(q);
      EXPECT_NEAR(back.x, p.x, 1e-9);
      EXPECT_NEAR(back.y, p.y, 1e-9);
      EXPECT_NEAR(back.z, p.z, 1e-9);
    }
}

TEST(Camera, PixelRaysPassThroughTheirPixelCentres) {
  for (const scene::Camera& cam : cameras())
    for (int y = 0; y < cam.height(); y += 7)
      for (int x = 0; x < cam.width(); x += 5) {
        scene::Ray r = cam.pixel_ray(x, y);
        EXPECT_NEAR(length(r.direction), 1.0, 1e-12);
        Vec3d p = cam.project(r.origin + r.direction * 7.5);
        EXPECT_NEAR(p.x, x + 0.5, 1e-7);
        EXPECT_NEAR(p.y, y + 0.5, 1e-7);
      }
}

TEST(Camera, ImageRowZeroIsTheTop) {
  scene::Camera cam(Vec3d{0, 0, 10}, Vec3d{0, 0, 0}, Vec3d{0, 1, 0}, 100, 100, 40, false, 1);
  EXPECT_LT(cam.project({0, 1, 0}).y, 50);  // +y (up) is above the centre: a smaller row
  EXPECT_GT(cam.project({1, 0, 0}).x, 50);  // +x is to the right, looking down −z
}

TEST(Camera, OrbitFramingKeepsTheBoxInView) {
  // At zoom ≤ 1 every corner of the box projects inside the image, in front of the eye, and
  // the box centre lands on the image centre; wide and tall images alike.
  Box3d box{{-1, 0, 2}, {3, 5, 4}};
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> az(-180, 180), el(-85, 85), zoom(0.3, 1.0), fov(10, 120);
  for (int i = 0; i < 200; ++i) {
    bool ortho = i % 2 == 1;
    int w = 40 + (i * 37) % 200, h = 40 + (i * 53) % 200;
    scene::Camera cam = scene::Camera::orbit(box, az(rng), el(rng), zoom(rng), {0, 1, 0}, w, h, fov(rng), ortho);
    for (int c = 0; c < 8; ++c) {
      Vec3d p = cam.project(box.corner(c));
      EXPECT_GE(p.x, 0);
      EXPECT_LE(p.x, w);
      EXPECT_GE(p.y, 0);
      EXPECT_LE(p.y, h);
      if (!ortho) {
        EXPECT_GT(p.z, 0);
      }
    }
    Vec3d centre = cam.project((box.lo + box.hi) * 0.5);
    EXPECT_NEAR(centre.x, w / 2.0, 1e-6);
    EXPECT_NEAR(centre.y, h / 2.0, 1e-6);
  }
}

TEST(Camera, ScreenRectHoldsEveryPixelWhoseRayMeetsTheBox) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 4);
  for (const scene::Camera& cam : cameras())
    for (int i = 0; i < 6; ++i) {
      Vec3d a{u(rng), u(rng), u(rng)}, b{u(rng), u(rng), u(rng)};
      Box3d box{min(a, b), max(a, b)};
      Rect r = cam.screen_rect(box);
      for (int y = 0; y < cam.height(); ++y)
        for (int x = 0; x < cam.width(); ++x)
          if (!r.contains(x, y)) {
            ASSERT_FALSE(ray_meets_box(cam.pixel_ray(x, y), box)) << x << "," << y;
          }
    }
}

TEST(Camera, RefusesDegenerateCameras) {
  auto message = [](auto make) {
    try {
      make();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(message([] { scene::Camera({1, 2, 3}, {1, 2, 3}, {0, 1, 0}, 10, 10, 30, false, 1); }),
              HasSubstr("equals the look-at point"));
  EXPECT_THAT(message([] { scene::Camera({0, 5, 0}, {0, 0, 0}, {0, 1, 0}, 10, 10, 30, false, 1); }),
              HasSubstr("parallel to the view direction"));
  EXPECT_THAT(message([] { scene::Camera({0, 0, 5}, {0, 0, 0}, {0, 0, 0}, 10, 10, 30, false, 1); }),
              HasSubstr("up vector is zero"));
  EXPECT_THAT(message([] { scene::Camera({0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 10, 10, 180, false, 1); }),
              HasSubstr("--fov"));
  EXPECT_THAT(message([] { scene::Camera({0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 10, 10, 30, true, -1); }),
              HasSubstr("--ortho-height"));
  EXPECT_THAT(message([] { scene::Camera({0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 0, 10, 30, false, 1); }),
              HasSubstr("empty"));
  EXPECT_THAT(message([] { scene::Camera::orbit({{0, 0, 0}, {1, 1, 1}}, 0, 90, 1, {0, 1, 0}, 10, 10, 30, false); }),
              HasSubstr("--elevation"));
  EXPECT_THAT(message([] { scene::Camera::orbit({{0, 0, 0}, {1, 1, 1}}, 0, 0, 0, {0, 1, 0}, 10, 10, 30, false); }),
              HasSubstr("--zoom"));
}

}  // namespace
}  // namespace scrim
