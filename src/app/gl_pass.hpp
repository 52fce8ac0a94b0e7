// GlPass: --renderer gl on this rank's brick — the OpenGL ray caster, and how its image reaches
// the compositor: read back into host memory, or, with TOD-Tree on a --device, composited from
// the GL buffer where it was rendered (ch. 5.2.1). Only in builds with SCRIM_HAVE_GL.
#pragma once

#include <memory>
#include <string>

#include "part_renderer.hpp"
#include "scrim/gpu/device_tod_tree.hpp"
#include "scrim/render/gl_ray_caster.hpp"
#include "scrim/volume/volume.hpp"

namespace scrim::app {

class GlPass {
 public:
  // As GlRayCaster's constructor: `data` must outlive the pass.
  GlPass(const volume::Volume& data, const Box3d& owned, const scene::TransferFunction& tf,
         const scene::RenderSettings& settings);

  // The GL device (renderer string).
  const std::string& device() const { return device_; }
  // How the last frame's image reached the compositor: "read back", or the mapping used.
  const std::string& handover() const { return handover_; }

  // The part renderer of one frame through `camera` for `compositor` (all three must outlive it;
  // `grid`: the whole volume's).
  PartRenderer part(const scene::Camera& camera, const volume::Grid& grid, composite::Compositor& compositor);

 private:
  PartRenderer on_device(const scene::Camera& camera, const volume::Grid& grid, gpu::DeviceTodTree& tod);

  std::unique_ptr<render::GlRayCaster> caster_;
  Box3d owned_;
  std::string device_, handover_;
};

}  // namespace scrim::app
