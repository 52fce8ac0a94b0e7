// ClassificationTable: the transfer function sampled into a lookup table of premultiplied
// RGBA with the opacity already corrected for the sample step, so that classifying a sample
// costs one table read (the nearest of kEntries entries over the function's range: a value is
// off by at most 1/8190 of the range, far below what a transfer function resolves, and one
// read instead of two keeps the SIMD marcher's gathers down). Also answers "can any value in [lo, hi] be visible?" for
// empty-space skipping, conservatively: if it says no, every sample whose value lies in
// [lo, hi] classifies to exactly zero opacity.
#pragma once

#include <cmath>
#include <vector>

#include "scrim/image/image.hpp"
#include "scrim/scene/transfer_function.hpp"

namespace scrim::render {

class ClassificationTable {
 public:
  static constexpr int kEntries = 4096;

  // step and unit in world units: opacity a becomes 1 − (1 − a)^(step / unit).
  ClassificationTable(const scene::TransferFunction& tf, double step, double unit);

  // Index of the entry nearest to s: round((s − lo)·scale), clamped to the table. The SIMD
  // marcher computes the same fma.
  int index(float s) const {
    float u = std::fma(s, scale_, offset_);
    u = u > 0 ? u : 0;  // also NaN
    u = u < kEntries - 1 ? u : kEntries - 1;
    return static_cast<int>(u);
  }
  // Premultiplied, corrected RGBA of scalar value s (clamped to the table's range).
  const image::Rgba& classify(float s) const { return entries_[static_cast<std::size_t>(index(s))]; }
  // The same entry as straight colour and optical depth per step, τ = −log₂(1 − α) (in .a): what
  // re-correcting the opacity for another step needs (opacity_restep.hpp).
  const image::Rgba& optical(float s) const { return optical_[static_cast<std::size_t>(index(s))]; }

  // False only when every value in [lo, hi] classifies to opacity 0.
  bool visible(float lo, float hi) const;

  const float* entry_floats() const { return &entries_[0].r; }
  const float* optical_floats() const { return &optical_[0].r; }
  float scale() const { return scale_; }
  float offset() const { return offset_; }  // −lo·scale + 0.5: rounds to the nearest entry

 private:
  std::vector<image::Rgba> entries_, optical_;
  std::vector<int> visible_prefix_;  // visible_prefix_[i]: entries before i with opacity > 0
  float scale_ = 1, offset_ = 0.5f;
};

}  // namespace scrim::render
