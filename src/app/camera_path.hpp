// CameraPath: the cameras of a movie — an orbit (`--orbit DEG`: the scene's camera turned about
// the volume's up axis through its centre, or an explicit eye about its look-at point), or key
// frames from a JSON file (`--camera-path FILE`) interpolated linearly:
//
//   {"keys": [{"t": 0, "azimuth": 30, "elevation": 20, "zoom": 1},
//             {"t": 1, "azimuth": 210, "elevation": 45, "zoom": 2}]}
//
// t runs from 0 (the first frame) to 1 (the last), increasing; every key gives either the orbit
// framing (azimuth, elevation, zoom; any left out keep the scene's) or an explicit camera (eye, and
// optionally at and up), all keys the same kind. Between keys each number (or vector component)
// goes linearly.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "scrim/scene/scene.hpp"

namespace scrim::app {

struct CameraKey {
  double t = 0;
  scene::CameraSpec camera;
};

class CameraPath {
 public:
  // `frames` ≥ 1 cameras turned through `degrees` in all: frame i by degrees·i/frames, so that a
  // full turn (360) does not repeat its first frame. `centre`: the volume's, which an explicit eye
  // without --at looks at.
  static CameraPath orbit(const scene::CameraSpec& start, double degrees, int frames, const Vec3d& centre);
  // Key frames read from `path`; `start`: the scene's camera, which keys fill in. Throws Error
  // naming the file and the key.
  static CameraPath from_file(const std::filesystem::path& path, const scene::CameraSpec& start, int frames);

  int frames() const { return frames_; }
  // Frame i's camera (0 ≤ i < frames()).
  scene::CameraSpec at(int i) const;

 private:
  int frames_ = 0;
  std::optional<double> degrees_;  // an orbit
  scene::CameraSpec start_;
  Vec3d centre_;
  std::vector<CameraKey> keys_;
};

}  // namespace scrim::app
