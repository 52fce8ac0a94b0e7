// Parsing the textual values of command-line options ("x,y,z", "WxH").
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "scrim/base/vec.hpp"

namespace scrim::app {

Vec3d parse_vec3(const std::string& text, const std::string& option);
std::pair<int, int> parse_size(const std::string& text, const std::string& option);
// Radix-k factors "4,2" (or "4x2"); throws Error naming --radix.
std::vector<int> parse_radix(const std::string& text);

}  // namespace scrim::app
