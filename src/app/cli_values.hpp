// Parsing the textual values of command-line options ("x,y,z", "WxH").
#pragma once

#include <string>
#include <utility>

#include "scrim/base/vec.hpp"

namespace scrim::app {

Vec3d parse_vec3(const std::string& text, const std::string& option);
std::pair<int, int> parse_size(const std::string& text, const std::string& option);

}  // namespace scrim::app
