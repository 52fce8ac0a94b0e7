// Transfer-function presets: the built-in ones and ParaView's colour-map preset JSON.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "scrim/scene/transfer_function.hpp"

namespace scrim::scene {

// Built-in presets, defined on [0, 1] (rescaled to the data range when used):
//   Grayscale, Cool to Warm, Viridis (matplotlib), Black-Body Radiation, CT-Bone.
// Names match ParaView's; lookup ignores case. Only CT-Bone carries opacity.
std::vector<std::string> builtin_preset_names();
std::optional<TransferFunction> builtin_preset(const std::string& name);

// One ParaView preset object: {"Name", "ColorSpace", "RGBPoints": [x,r,g,b,...],
// "Points": [x,a,midpoint,sharpness,...]} ("Points" optional).
TransferFunction paraview_preset(const nlohmann::json& preset, const std::string& source);

// A ParaView preset file (one object or a list); `name` picks one of a list, else the first.
TransferFunction load_paraview_preset(const std::filesystem::path& path,
                                      const std::optional<std::string>& name);

}  // namespace scrim::scene
