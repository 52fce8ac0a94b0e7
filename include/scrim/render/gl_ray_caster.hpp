// GlRayCaster: the ray caster of ray_caster.hpp as a GLSL compute shader (OpenGL 4.3 core, a
// headless EGL context: Mesa's llvmpipe, or a GPU's driver), for one brick or the whole volume.
//
// The same image as RayCaster::render, pixel for pixel, up to float rounding (docs/gpu.md gives
// the measured difference): the same rays (RayCaster::ray_table: lattice t = k·Δs and the
// samples inside the owned box), trilinear interpolation done by hand on the raw scalars, the
// same classification table (opacity corrected for Δs), front-to-back over, early termination
// and optional headlight shading. Each pixel is written with imageStore into a texture buffer at
// (y − minY)·width + (x − minX) of the brick's rect (dissertation, Listing 5.1) and read back
// into the PartialImage. No empty-space skipping (it never changes the image), no slices.
//
// Only in builds with SCRIM_HAVE_GL (CMake target scrim_render_gl, made when EGL and OpenGL are
// found).
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "scrim/render/ray_caster.hpp"

namespace scrim::render {

class GlRayCaster {
 public:
  // `data` must hold required_region(owned, ...), and must outlive the caster (its rays are set
  // up from it). Uploads the brick's voxels; throws Error when no EGL/GL 4.3 context can be made
  // or the brick exceeds the device's 3-D texture size.
  GlRayCaster(const volume::Volume& data, const Box3d& owned, const scene::TransferFunction& tf,
              const scene::RenderSettings& settings);
  ~GlRayCaster();
  GlRayCaster(GlRayCaster&&) noexcept;
  GlRayCaster& operator=(GlRayCaster&&) noexcept;

  // The rect is expected_rect(grid, owned, camera), the depth RayCaster's; stats count rays,
  // samples and terminated rays (samples_skipped is 0).
  PartialImage render(const scene::Camera& camera) const;

  // The GPU pipeline's hand-over (ch. 5.2.1): rendered as render() renders, but the pixels stay
  // in the texture buffer object, finished (glFinish), instead of being read back. `buffer` names
  // that GL buffer: rect.area() premultiplied RGBA float pixels, row-major from (x0, y0), the
  // layout of image::Image. It lives until the next render or the caster's end. Throws Error
  // when the rect needs more than one dispatch (bigger than the device's texture buffer).
  struct Resident {
    Rect rect;
    double depth = 0;
    RenderStats stats;
    unsigned buffer = 0;  // GLuint
  };
  Resident render_resident(const scene::Camera& camera) const;
  // Runs `use` with this caster's GL context current: CUDA's GL interop maps `buffer` then.
  void with_context(const std::function<void()>& use) const;
  // Runs `use` with the GL context current and a resident buffer mapped read-only into host
  // memory (glMapBufferRange): the host's view of the hand-over, which on llvmpipe is the buffer
  // itself, with no copy.
  void with_host_pixels(const Resident& resident, const std::function<void(const float*)>& use) const;

  // Whether an EGL display with an OpenGL 4.3 core context can be had; if not, why (every
  // display tried). Makes the process's shared context to find out; it lasts while a caster
  // holds it.
  static bool available(std::string* why = nullptr);

  // The device: GL renderer and version, EGL display, how fma is evaluated.
  std::string device() const;
  double step_world() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace scrim::render
