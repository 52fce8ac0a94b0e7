// PartRenderer: how one pass of a RenderSession renders this rank's part of the frame, and,
// for the GPU pipeline, composites it from where it was rendered.
#pragma once

#include <functional>

#include "scrim/base/rect.hpp"
#include "scrim/composite/compositor.hpp"
#include "scrim/image/image.hpp"
#include "scrim/render/ray_caster.hpp"

namespace scrim::app {

struct PartRenderer {
  std::function<Rect()> expected;  // the rect the part will cover (before rendering)
  std::function<render::PartialImage(const std::function<void()>& progress)> render;
  // The GPU pipeline (ch. 5), when set: render() left the pixels on the device (its image has
  // no pixels), rendered_rect() is their rect, and compose() composites them from there.
  std::function<Rect()> rendered_rect = nullptr;
  std::function<image::Image(const composite::Context&, composite::Stats&)> compose = nullptr;
};

}  // namespace scrim::app
