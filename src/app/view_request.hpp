// ViewRequest: what a `scrim serve` client may ask for — a view of the data the server was
// started with, never a file or a path: the orbit camera, the image size, a built-in transfer
// function preset with an opacity curve, the compositor, a pixel to focus depth of field on, a
// time step of the server's series (by index), and whether the user is dragging (then the frame
// is rendered at half size). Parsed strictly from
// the client's JSON (unknown keys, wrong types, values out of range: refused with the reason), on
// rank 0 before it is broadcast and again, identically, on every rank.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "scrim/scene/scene.hpp"

namespace scrim::app {

constexpr int kMaxServedSide = 2048;
constexpr std::size_t kMaxOpacityPoints = 32;

struct ViewRequest {
  std::optional<double> azimuth, elevation, zoom;
  std::optional<int> width, height;
  std::optional<std::string> preset;
  std::optional<std::vector<double>> opacity;  // x, a, x, a, ... (x in [0, 1] increasing, a in [0, 1])
  std::optional<std::string> compositor;
  std::optional<std::array<double, 2>> focus;  // full-size pixel; null in JSON: depth of field off
  bool focus_given = false;
  std::optional<int64_t> time_step;  // an index into the server's series
  bool interacting = false;
};

// Throws Error saying what is wrong with `json_text`. `time_steps`: how many steps the server's
// volume has (1: a single volume, where only step 0 exists).
ViewRequest parse_view_request(const std::string& json_text, int64_t time_steps = 1);

// `base` (the scene the server started with) with the request over it; a reduced frame while
// interacting (half the size, at least 16 px a side).
scene::Scene apply_view_request(const scene::Scene& base, const ViewRequest& request);

// The view a scene shows, as a request (what the page starts from).
std::string view_of(const scene::Scene& scene);

}  // namespace scrim::app
