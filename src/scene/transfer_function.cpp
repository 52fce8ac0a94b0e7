#include "scrim/scene/transfer_function.hpp"

#include <algorithm>
#include <cmath>

#include "scrim/base/error.hpp"
#include "scrim/base/strings.hpp"

namespace scrim::scene {

void TransferFunction::validate(const std::string& source) const {
  if (colors.empty())
    throw Error(cat("transfer function ", source, " has no colour points; give at least one ",
                    "(ParaView JSON: \"RGBPoints\": [x, r, g, b, ...])"));
  if (opacities.empty())
    throw Error(cat("transfer function ", source, " has no opacity points; give at least one ",
                    "(--opacity ramp, or ParaView JSON \"Points\": [x, a, 0.5, 0, ...])"));
  for (std::size_t i = 0; i < colors.size(); ++i) {
    const ColorNode& c = colors[i];
    if (!std::isfinite(c.x) || !std::isfinite(c.color.r) || !std::isfinite(c.color.g) ||
        !std::isfinite(c.color.b))
      throw Error(cat("transfer function ", source, ": colour point ", i, " is not finite"));
    for (double v : {c.color.r, c.color.g, c.color.b})
      if (!(v >= 0 && v <= 1))
        throw Error(cat("transfer function ", source, ": colour point ", i, " (x ", c.x, ", r ", c.color.r, ", g ", c.color.g,
                        ", b ", c.color.b, ") has a component outside [0, 1]; colours are fractions of full intensity "
                        "(a premultiplied image never has a channel above its alpha)"));
    if (i > 0 && c.x < colors[i - 1].x)
      throw Error(cat("transfer function ", source, ": colour points must be in increasing x order (point ",
                      i, " at ", c.x, " comes after ", colors[i - 1].x, ")"));
  }
  for (std::size_t i = 0; i < opacities.size(); ++i) {
    const OpacityNode& o = opacities[i];
    if (!std::isfinite(o.x) || !(o.opacity >= 0 && o.opacity <= 1) || !(o.midpoint >= 0 && o.midpoint <= 1) ||
        !(o.sharpness >= 0 && o.sharpness <= 1))
      throw Error(cat("transfer function ", source, ": opacity point ", i, " (x ", o.x, ", opacity ",
                      o.opacity, ", midpoint ", o.midpoint, ", sharpness ", o.sharpness,
                      ") must have finite x and opacity, midpoint and sharpness in [0, 1]"));
    if (i > 0 && o.x < opacities[i - 1].x)
      throw Error(cat("transfer function ", source, ": opacity points must be in increasing x order"));
  }
}

double TransferFunction::lo() const {
  double v = colors.empty() ? 0 : colors.front().x;
  if (!opacities.empty()) v = colors.empty() ? opacities.front().x : std::min(v, opacities.front().x);
  return v;
}

double TransferFunction::hi() const {
  double v = colors.empty() ? 1 : colors.back().x;
  if (!opacities.empty()) v = colors.empty() ? opacities.back().x : std::max(v, opacities.back().x);
  return v;
}

Rgb TransferFunction::color(double x) const {
  if (colors.empty()) return {};
  if (x <= colors.front().x) return colors.front().color;
  if (x >= colors.back().x) return colors.back().color;
  auto it = std::upper_bound(colors.begin(), colors.end(), x,
                             [](double v, const ColorNode& n) { return v < n.x; });
  const ColorNode& b = *it;
  const ColorNode& a = *(it - 1);
  double s = b.x > a.x ? (x - a.x) / (b.x - a.x) : 1.0;
  return interpolate(a.color, b.color, s, color_space);
}

double TransferFunction::opacity(double x) const {
  if (opacities.empty()) return 0;
  if (x <= opacities.front().x) return opacities.front().opacity;
  if (x >= opacities.back().x) return opacities.back().opacity;
  auto it = std::upper_bound(opacities.begin(), opacities.end(), x,
                             [](double v, const OpacityNode& n) { return v < n.x; });
  const OpacityNode& n2 = *it;
  const OpacityNode& n1 = *(it - 1);
  const double y1 = n1.opacity, y2 = n2.opacity, mid = n1.midpoint, sharp = n1.sharpness;
  double s = n2.x > n1.x ? (x - n1.x) / (n2.x - n1.x) : 1.0;
  // vtkPiecewiseFunction's segment shape: move s so that the midpoint maps to 0.5 ...
  s = s < mid ? 0.5 * s / std::max(mid, 1e-12) : 0.5 + 0.5 * (s - mid) / std::max(1 - mid, 1e-12);
  if (sharp > 0.99) return s < 0.5 ? y1 : y2;  // a step
  if (sharp < 0.01) return (1 - s) * y1 + s * y2;  // linear
  // ... then sharpen it and blend with a Hermite curve whose end slopes shrink with sharpness.
  if (s < 0.5) s = 0.5 * std::pow(s * 2, 1 + 10 * sharp);
  else if (s > 0.5) s = 1 - 0.5 * std::pow((1 - s) * 2, 1 + 10 * sharp);
  double ss = s * s, sss = ss * s;
  double h1 = 2 * sss - 3 * ss + 1, h2 = -2 * sss + 3 * ss, h3 = sss - 2 * ss + s, h4 = sss - ss;
  double t = (1 - sharp) * (y2 - y1);
  double v = h1 * y1 + h2 * y2 + h3 * t + h4 * t;
  return std::clamp(v, std::min(y1, y2), std::max(y1, y2));
}

TransferFunction TransferFunction::rescaled(double new_lo, double new_hi) const {
  TransferFunction out = *this;
  const double old_lo = lo(), old_hi = hi();
  auto map = [&](double x) {
    if (old_hi == old_lo) return new_lo;
    return new_lo + (x - old_lo) * (new_hi - new_lo) / (old_hi - old_lo);
  };
  for (ColorNode& c : out.colors) c.x = map(c.x);
  for (OpacityNode& o : out.opacities) o.x = map(o.x);
  // Pin the ends exactly so that rounding cannot push a node outside the new span.
  if (!out.colors.empty() && colors.front().x == old_lo) out.colors.front().x = new_lo;
  if (!out.colors.empty() && colors.back().x == old_hi) out.colors.back().x = new_hi;
  if (!out.opacities.empty() && opacities.front().x == old_lo) out.opacities.front().x = new_lo;
  if (!out.opacities.empty() && opacities.back().x == old_hi) out.opacities.back().x = new_hi;
  return out;
}

std::vector<OpacityNode> parse_opacity_spec(const std::string& spec) {
  std::string s(trim(spec));
  std::string what = cat("--opacity '", s, "'");
  if (s == "ramp") return {{0, 0}, {1, 1}};
  if (s.rfind("ramp:", 0) == 0) {
    std::vector<double> v = parse_doubles(s.substr(5), 2, what);
    if (!(v[0] < v[1]) || v[0] < 0 || v[1] > 1)
      throw Error(cat(what, ": ramp:A,B needs 0 ≤ A < B ≤ 1 (fractions of the range)"));
    return {{0, 0}, {v[0], 0}, {v[1], 1}, {1, 1}};
  }
  if (s.rfind("flat:", 0) == 0) {
    double a = parse_double(s.substr(5), what);
    if (!(a >= 0 && a <= 1)) throw Error(cat(what, ": opacity must lie in [0, 1]"));
    return {{0, a}, {1, a}};
  }
  std::vector<double> v = parse_doubles(s, 0, what);
  if (v.empty() || v.size() % 2 != 0)
    throw Error(cat(what, ": expected ramp, ramp:A,B, flat:A or pairs x,a,x,a,... (x a fraction of the ",
                    "range, a an opacity)"));
  std::vector<OpacityNode> nodes;
  for (std::size_t i = 0; i < v.size(); i += 2) nodes.push_back({v[i], v[i + 1]});
  return nodes;
}

}  // namespace scrim::scene
