// The classification table corrects opacity for the step as 1 − (1 − a)^(Δs / unit), stores
// premultiplied colour, and its visibility test is conservative: a range it calls invisible
// classifies to zero opacity everywhere inside it.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "scrim/render/classification.hpp"

namespace scrim {
namespace {

scene::TransferFunction step_function() {
  scene::TransferFunction tf;
  tf.colors = {{0, {1, 0, 0}}, {100, {0, 0, 1}}};
  // Zero opacity on [0, 30] and [70, 100], a plateau of 0.4 around the middle.
  tf.opacities = {{0, 0}, {30, 0}, {40, 0.4}, {60, 0.4}, {70, 0}, {100, 0}};
  return tf;
}

TEST(ClassificationTable, CorrectsOpacityForTheStep) {
  scene::TransferFunction tf = step_function();
  for (double step : {0.25, 1.0, 3.0}) {
    render::ClassificationTable table(tf, step, 1.0);
    image::Rgba c = table.classify(50.0f);
    EXPECT_NEAR(c.a, 1 - std::pow(1 - 0.4, step), 1e-5) << "step " << step;
  }
}

TEST(ClassificationTable, StoresPremultipliedColour) {
  scene::TransferFunction tf = step_function();
  render::ClassificationTable table(tf, 1.0, 1.0);
  image::Rgba c = table.classify(50.0f);
  scene::Rgb straight = tf.color(50.0);
  EXPECT_NEAR(c.r, straight.r * c.a, 2e-3);
  EXPECT_NEAR(c.b, straight.b * c.a, 2e-3);
}

TEST(ClassificationTable, VisibilityTestIsConservative) {
  render::ClassificationTable table(step_function(), 0.5, 1.0);
  EXPECT_FALSE(table.visible(0, 29));
  EXPECT_FALSE(table.visible(71, 100));
  EXPECT_TRUE(table.visible(29, 31));
  EXPECT_TRUE(table.visible(-50, 500));
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> value(-20, 120);
  for (int i = 0; i < 2000; ++i) {
    float a = value(rng), b = value(rng);
    if (a > b) std::swap(a, b);
    if (table.visible(a, b)) continue;
    for (int j = 0; j <= 50; ++j) {
      float s = a + (b - a) * static_cast<float>(j) / 50;
      ASSERT_EQ(table.classify(s).a, 0.0f) << "range [" << a << ", " << b << "] called invisible, s=" << s;
    }
  }
}

}  // namespace
}  // namespace scrim
