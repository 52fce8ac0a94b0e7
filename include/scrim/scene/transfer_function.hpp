// TransferFunction: piecewise colour and opacity over scalar values, as ParaView's colour map
// (vtkColorTransferFunction, interpolated in a colour space) and scalar-opacity function
// (vtkPiecewiseFunction, with per-node midpoint and sharpness).
//
// Opacity semantics are ParaView's: opacity a is that of a slab `opacity_unit_distance` thick;
// the renderer corrects it for its step (1 − (1 − a)^(Δs / unit)).
#pragma once

#include <string>
#include <vector>

#include "scrim/scene/color_space.hpp"

namespace scrim::scene {

struct ColorNode {
  double x;
  Rgb color;
};

struct OpacityNode {
  double x;
  double opacity;
  // Shape of the segment to the next node: the value is halfway at `midpoint` (0..1 of the
  // segment); sharpness 0 is linear, 1 a step (vtkPiecewiseFunction's definition).
  double midpoint = 0.5;
  double sharpness = 0.0;
};

class TransferFunction {
 public:
  std::string name;
  ColorSpace color_space = ColorSpace::RGB;
  std::vector<ColorNode> colors;
  std::vector<OpacityNode> opacities;

  // Throws Error naming `source` if there is no colour or opacity node, a value is not finite,
  // nodes are out of order, or an opacity/midpoint/sharpness lies outside [0, 1].
  void validate(const std::string& source) const;

  // Span [lo, hi] of every node (colour and opacity).
  double lo() const;
  double hi() const;

  // Values at scalar x; outside the nodes the end values hold (VTK's clamping).
  Rgb color(double x) const;
  double opacity(double x) const;

  // Same function with its node span [lo(), hi()] mapped linearly onto [lo, hi].
  TransferFunction rescaled(double lo, double hi) const;
};

// Opacity nodes over the unit interval from a command-line spec:
//   ramp            0 → 1 over the range (ParaView's default for volumes)
//   ramp:A,B        0 below A, rising to 1 at B (A, B as fractions of the range)
//   flat:A          constant opacity A
//   x,a,x,a,...     explicit (fraction, opacity) pairs
std::vector<OpacityNode> parse_opacity_spec(const std::string& spec);

}  // namespace scrim::scene
