#include "cli_values.hpp"

#include "scrim/base/error.hpp"
#include "scrim/base/strings.hpp"

namespace scrim::app {

Vec3d parse_vec3(const std::string& text, const std::string& option) {
  std::vector<double> v = parse_doubles(text, 3, option);
  return {v[0], v[1], v[2]};
}

std::pair<int, int> parse_size(const std::string& text, const std::string& option) {
  std::vector<std::string> parts = split(text, "xX×,");
  if (parts.size() != 2) throw Error(cat(option, " '", text, "' must be WxH, e.g. 1024x768"));
  long long w = parse_integer(parts[0], option), h = parse_integer(parts[1], option);
  if (w <= 0 || h <= 0 || w > 65536 || h > 65536)
    throw Error(cat(option, " '", text, "': width and height must be between 1 and 65536"));
  return {static_cast<int>(w), static_cast<int>(h)};
}

std::vector<int> parse_radix(const std::string& text) {
  std::vector<int> factors;
  for (const std::string& piece : split(text, ",x×"))
    factors.push_back(static_cast<int>(parse_integer(piece, "--radix")));
  if (factors.empty()) throw Error("--radix needs factors, e.g. --radix 4,2");
  return factors;
}

}  // namespace scrim::app
