// ClassificationTable: the transfer function sampled into a lookup table of premultiplied
// RGBA with the opacity already corrected for the sample step, so that classifying a sample
// costs one interpolated table read. Also answers "can any value in [lo, hi] be visible?" for
// empty-space skipping, conservatively: if it says no, every sample whose value lies in
// [lo, hi] classifies to exactly zero opacity.
#pragma once

#include <vector>

#include "scrim/image/image.hpp"
#include "scrim/scene/transfer_function.hpp"

namespace scrim::render {

class ClassificationTable {
 public:
  static constexpr int kEntries = 4096;

  // step and unit in world units: opacity a becomes 1 − (1 − a)^(step / unit).
  ClassificationTable(const scene::TransferFunction& tf, double step, double unit);

  // Premultiplied, corrected RGBA of scalar value s (clamped to the table's range).
  image::Rgba classify(float s) const {
    float u = (s - lo_) * scale_;
    u = u < 0 ? 0 : (u > kEntries - 1 ? kEntries - 1 : u);
    int i = static_cast<int>(u);
    float f = u - static_cast<float>(i);
    const image::Rgba& a = entries_[static_cast<std::size_t>(i)];
    const image::Rgba& b = entries_[static_cast<std::size_t>(i) + 1];
    return {a.r + f * (b.r - a.r), a.g + f * (b.g - a.g), a.b + f * (b.b - a.b), a.a + f * (b.a - a.a)};
  }

  // False only when every value in [lo, hi] classifies to opacity 0.
  bool visible(float lo, float hi) const;

  const image::Rgba* entries() const { return entries_.data(); }
  float lo() const { return lo_; }
  float scale() const { return scale_; }

 private:
  int index_of(float s) const;
  std::vector<image::Rgba> entries_;  // kEntries + 1: the last repeats, so i + 1 is always valid
  std::vector<int> visible_prefix_;   // visible_prefix_[i]: entries before i with opacity > 0
  float lo_ = 0, scale_ = 1;
};

}  // namespace scrim::render
