#include "scrim/render/classification.hpp"

#include <algorithm>
#include <cmath>

#include "scrim/scene/scene.hpp"

namespace scrim::render {

ClassificationTable::ClassificationTable(const scene::TransferFunction& tf, double step, double unit) {
  double lo = tf.lo(), hi = tf.hi();
  if (!(hi > lo)) hi = lo + 1;
  scale_ = static_cast<float>((kEntries - 1) / (hi - lo));
  offset_ = static_cast<float>(0.5 - lo * (kEntries - 1) / (hi - lo));
  entries_.resize(kEntries);
  optical_.resize(kEntries);
  visible_prefix_.assign(kEntries + 1, 0);
  for (int i = 0; i < kEntries; ++i) {
    double s = lo + (hi - lo) * i / (kEntries - 1);
    double a = scene::corrected_opacity(std::clamp(tf.opacity(s), 0.0, 1.0), step, unit);
    scene::Rgb c = tf.color(s);
    entries_[static_cast<std::size_t>(i)] = {static_cast<float>(c.r * a), static_cast<float>(c.g * a),
                                             static_cast<float>(c.b * a), static_cast<float>(a)};
    optical_[static_cast<std::size_t>(i)] = {static_cast<float>(c.r), static_cast<float>(c.g), static_cast<float>(c.b),
                                             static_cast<float>(-std::log2(1 - a))};
  }
  for (int i = 0; i < kEntries; ++i)
    visible_prefix_[static_cast<std::size_t>(i) + 1] =
        visible_prefix_[static_cast<std::size_t>(i)] + (entries_[static_cast<std::size_t>(i)].a > 0 ? 1 : 0);
}

bool ClassificationTable::visible(float lo, float hi) const {
  // All voxels equal: every interpolated sample is exactly that value (a lerp of equal values
  // is exact), so only its own entry counts.
  if (lo == hi) return entries_[static_cast<std::size_t>(index(lo))].a > 0;
  // Otherwise a sample value lies in [lo, hi] up to a few ulps of interpolation rounding,
  // which moves its index by far less than one entry: one entry of margin on each side.
  int a = std::max(0, index(lo) - 1);
  int b = std::min(kEntries - 1, index(hi) + 1);
  return visible_prefix_[static_cast<std::size_t>(b) + 1] - visible_prefix_[static_cast<std::size_t>(a)] > 0;
}

}  // namespace scrim::render
