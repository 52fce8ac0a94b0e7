// GlPass (gl_pass.hpp).
#include "gl_pass.hpp"

#include <optional>

#include "scrim/base/error.hpp"
#include "scrim/gpu/device.hpp"
#ifdef SCRIM_HAVE_CUDA_GL
#include "scrim/gpu/gl_interop.hpp"
#endif

namespace scrim::app {

GlPass::GlPass(const volume::Volume& data, const Box3d& owned, const scene::TransferFunction& tf,
               const scene::RenderSettings& settings)
    : caster_(std::make_unique<render::GlRayCaster>(data, owned, tf, settings)),
      owned_(owned),
      device_(caster_->device()) {}

PartRenderer GlPass::part(const scene::Camera& camera, const volume::Grid& grid, composite::Compositor& compositor) {
  if (auto* tod = dynamic_cast<gpu::DeviceTodTree*>(&compositor)) return on_device(camera, grid, *tod);
  handover_ = "read back";
  const render::GlRayCaster& gl = *caster_;
  return {[&camera, &grid, owned = owned_] { return render::expected_rect(grid, owned, camera); },
          [&camera, &gl](const std::function<void()>& progress) {
            render::PartialImage p = gl.render(camera);
            if (progress) progress();  // DSRB's colocated scheduler: once, after the GPU's frame
            return p;
          }};
}

// ch. 5.2.1: the GL image stays in its texture buffer and TOD-Tree composites it from there — on
// a GPU through CUDA's GL interop (the buffer mapped into device memory, no copy), with the host
// device through a read-only map of the GL buffer (on llvmpipe, the buffer's own host memory).
PartRenderer GlPass::on_device(const scene::Camera& camera, const volume::Grid& grid, gpu::DeviceTodTree& tod) {
  const render::GlRayCaster& gl = *caster_;
  gpu::Device& device = tod.device();
  auto resident = std::make_shared<render::GlRayCaster::Resident>();
  PartRenderer part;
  part.expected = [&camera, &grid, owned = owned_] { return render::expected_rect(grid, owned, camera); };
  part.render = [&camera, &gl, resident](const std::function<void()>&) {
    *resident = gl.render_resident(camera);
    render::PartialImage p;
    p.image = image::Image(camera.width(), camera.height(), Rect{});
    p.depth = resident->depth;
    p.stats = resident->stats;
    return p;
  };
  part.rendered_rect = [resident] { return resident->rect; };
  part.compose = [this, &gl, &device, &tod, resident](const composite::Context& ctx, composite::Stats& stats) {
    image::Image out;
    if (device.is_host()) {
      handover_ = "GL buffer mapped into host memory (glMapBufferRange)";
      gl.with_host_pixels(*resident, [&](const float* pixels) {
        const gpu::DeviceImage mine =
            gpu::DeviceImage::view(device, ctx.width, ctx.height, resident->rect, const_cast<float*>(pixels));
        out = tod.compose_device(mine, ctx, stats);  // reads `mine`, never writes it
      });
      return out;
    }
#ifdef SCRIM_HAVE_CUDA_GL
    handover_ = "GL buffer mapped into CUDA (cudaGraphicsGLRegisterBuffer, no copy)";
    gl.with_context([&] {
      std::optional<gpu::MappedGlBuffer> mapped;
      if (!resident->rect.empty()) mapped.emplace(resident->buffer, device.native_stream());
      const gpu::DeviceImage mine =
          gpu::DeviceImage::view(device, ctx.width, ctx.height, resident->rect, mapped ? mapped->data() : nullptr);
      out = tod.compose_device(mine, ctx, stats);
    });
    return out;
#else
    throw Error("--renderer gl --device gpu: this build has no CUDA-GL interop (CUDA and GL/gl.h are needed at "
                "configure time); use --device host, or drop --device");
#endif
  };
  return part;
}

}  // namespace scrim::app
