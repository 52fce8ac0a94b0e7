// The scene `scrim render` draws when given no volume and no scene file: it needs no input
// files, so that a fresh install can show what scrim does.
#pragma once

#include "scrim/scene/scene.hpp"

namespace scrim::app {

scene::Scene default_scene();

}  // namespace scrim::app
