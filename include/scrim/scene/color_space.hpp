// Colour spaces for interpolating transfer-function colours the way ParaView/VTK do:
// RGB, CIELAB (D65, sRGB primaries), HSV (with hue wrap) and Moreland's diverging Msh space.
#pragma once

namespace scrim::scene {

struct Rgb {
  double r = 0, g = 0, b = 0;
};

enum class ColorSpace { RGB, Lab, HSV, Diverging };

struct Lab {
  double L = 0, a = 0, b = 0;
};

Lab rgb_to_lab(const Rgb& c);
Rgb lab_to_rgb(const Lab& c);  // clamped to [0, 1]

// Colour at fraction s ∈ [0, 1] between c1 and c2, interpolated in `space`.
Rgb interpolate(const Rgb& c1, const Rgb& c2, double s, ColorSpace space);

}  // namespace scrim::scene
