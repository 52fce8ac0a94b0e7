// The conversions and interpolations follow the published definitions: sRGB and CIELAB with a
// D65 white point (the same constants VTK's vtkMath uses), and K. Moreland, "Diverging Color Maps
// for Scientific Visualization" (ISVC 2009) for the Msh space and its white-midpoint rule.
#include "scrim/scene/color_space.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace scrim::scene {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kWhiteX = 0.9505, kWhiteY = 1.0, kWhiteZ = 1.089;

double srgb_to_linear(double c) { return c > 0.04045 ? std::pow((c + 0.055) / 1.055, 2.4) : c / 12.92; }
double linear_to_srgb(double c) { return c > 0.0031308 ? 1.055 * std::pow(c, 1 / 2.4) - 0.055 : 12.92 * c; }
double lab_f(double t) { return t > 0.008856 ? std::cbrt(t) : 7.787 * t + 16.0 / 116.0; }
double lab_f_inv(double f) {
  double f3 = f * f * f;
  return f3 > 0.008856 ? f3 : (f - 16.0 / 116.0) / 7.787;
}

struct Msh {
  double M, s, h;
};

Msh lab_to_msh(const Lab& c) {
  double M = std::sqrt(c.L * c.L + c.a * c.a + c.b * c.b);
  double s = M > 0.001 ? std::acos(std::clamp(c.L / M, -1.0, 1.0)) : 0.0;
  double h = s > 0.001 ? std::atan2(c.b, c.a) : 0.0;
  return {M, s, h};
}

Lab msh_to_lab(const Msh& c) {
  return {c.M * std::cos(c.s), c.M * std::sin(c.s) * std::cos(c.h), c.M * std::sin(c.s) * std::sin(c.h)};
}

double angle_difference(double a, double b) {
  double d = std::fabs(a - b);
  return d > kPi ? 2 * kPi - d : d;
}

// Hue for an unsaturated colour of magnitude `unsat_M` next to the saturated colour `sat`, so
// that the interpolation's perceptual change stays even (Moreland 2009, sec. 6).
double adjust_hue(const Msh& sat, double unsat_M) {
  if (sat.M >= unsat_M - 0.1) return sat.h;
  double spin = sat.s * std::sqrt(unsat_M * unsat_M - sat.M * sat.M) / (sat.M * std::sin(sat.s));
  return sat.h > -0.3 * kPi ? sat.h + spin : sat.h - spin;
}

Rgb diverging(const Rgb& c1, const Rgb& c2, double s) {
  Msh m1 = lab_to_msh(rgb_to_lab(c1)), m2 = lab_to_msh(rgb_to_lab(c2));
  // Distinct saturated end colours get white in the middle.
  if (m1.s > 0.05 && m2.s > 0.05 && angle_difference(m1.h, m2.h) > 0.33 * kPi) {
    double mid = std::max({m1.M, m2.M, 88.0});
    if (s < 0.5) {
      m2 = {mid, 0, 0};
      s = 2 * s;
    } else {
      m1 = {mid, 0, 0};
      s = 2 * s - 1;
    }
  }
  if (m1.s < 0.05 && m2.s > 0.05) m1.h = adjust_hue(m2, m1.M);
  else if (m2.s < 0.05 && m1.s > 0.05) m2.h = adjust_hue(m1, m2.M);
  Msh m{(1 - s) * m1.M + s * m2.M, (1 - s) * m1.s + s * m2.s, (1 - s) * m1.h + s * m2.h};
  return lab_to_rgb(msh_to_lab(m));
}

struct Hsv {
  double h, s, v;  // h in [0, 1)
};

Hsv rgb_to_hsv(const Rgb& c) {
  double mx = std::max({c.r, c.g, c.b}), mn = std::min({c.r, c.g, c.b}), d = mx - mn;
  double h = 0;
  if (d > 0) {
    if (mx == c.r) h = (c.g - c.b) / d;
    else if (mx == c.g) h = 2 + (c.b - c.r) / d;
    else h = 4 + (c.r - c.g) / d;
    h /= 6;
    if (h < 0) h += 1;
  }
  return {h, mx > 0 ? d / mx : 0, mx};
}

Rgb hsv_to_rgb(const Hsv& c) {
  double h = (c.h - std::floor(c.h)) * 6;
  int i = static_cast<int>(h) % 6;
  double f = h - std::floor(h), p = c.v * (1 - c.s), q = c.v * (1 - c.s * f), t = c.v * (1 - c.s * (1 - f));
  switch (i) {
    case 0: return {c.v, t, p};
    case 1: return {q, c.v, p};
    case 2: return {p, c.v, t};
    case 3: return {p, q, c.v};
    case 4: return {t, p, c.v};
    default: return {c.v, p, q};
  }
}

}  // namespace

Lab rgb_to_lab(const Rgb& c) {
  double r = srgb_to_linear(c.r), g = srgb_to_linear(c.g), b = srgb_to_linear(c.b);
  double X = r * 0.4124 + g * 0.3576 + b * 0.1805;
  double Y = r * 0.2126 + g * 0.7152 + b * 0.0722;
  double Z = r * 0.0193 + g * 0.1192 + b * 0.9505;
  double fx = lab_f(X / kWhiteX), fy = lab_f(Y / kWhiteY), fz = lab_f(Z / kWhiteZ);
  return {116 * fy - 16, 500 * (fx - fy), 200 * (fy - fz)};
}

Rgb lab_to_rgb(const Lab& c) {
  double fy = (c.L + 16) / 116, fx = c.a / 500 + fy, fz = fy - c.b / 200;
  double X = kWhiteX * lab_f_inv(fx), Y = kWhiteY * lab_f_inv(fy), Z = kWhiteZ * lab_f_inv(fz);
  double r = X * 3.2406 + Y * -1.5372 + Z * -0.4986;
  double g = X * -0.9689 + Y * 1.8758 + Z * 0.0415;
  double b = X * 0.0557 + Y * -0.2040 + Z * 1.0570;
  auto out = [](double v) { return std::clamp(linear_to_srgb(v), 0.0, 1.0); };
  return {out(r), out(g), out(b)};
}

Rgb interpolate(const Rgb& c1, const Rgb& c2, double s, ColorSpace space) {
  switch (space) {
    case ColorSpace::RGB:
      return {(1 - s) * c1.r + s * c2.r, (1 - s) * c1.g + s * c2.g, (1 - s) * c1.b + s * c2.b};
    case ColorSpace::Lab: {
      Lab a = rgb_to_lab(c1), b = rgb_to_lab(c2);
      return lab_to_rgb({(1 - s) * a.L + s * b.L, (1 - s) * a.a + s * b.a, (1 - s) * a.b + s * b.b});
    }
    case ColorSpace::HSV: {
      Hsv a = rgb_to_hsv(c1), b = rgb_to_hsv(c2);
      // Go round the shorter way of the hue circle.
      if (b.h - a.h > 0.5) a.h += 1;
      else if (a.h - b.h > 0.5) b.h += 1;
      return hsv_to_rgb({(1 - s) * a.h + s * b.h, (1 - s) * a.s + s * b.s, (1 - s) * a.v + s * b.v});
    }
    case ColorSpace::Diverging: return diverging(c1, c2, s);
  }
  return c1;
}

}  // namespace scrim::scene
