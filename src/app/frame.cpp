#include "frame.hpp"

#include <algorithm>
#include <cstdio>

#include "scrim/base/error.hpp"
#include "scrim/base/strings.hpp"
#include "scrim/comm/collective_error.hpp"

namespace scrim::app {

namespace {

// Focus, flip, aperture and the chapter's guideline for one depth-of-field frame; prints what
// it chose on the display rank.
render::Lens choose_lens(RenderSession& session, scene::Camera& camera, bool quiet) {
  const scene::DepthOfFieldSpec& d = session.scene().depth_of_field;
  FocusChoice focus = session.focus().resolve(camera);
  const bool speak = session.display() && !quiet;
  std::fflush(stdout);
  if (d.flip) {
    // The flip brings a feature behind the volume centre to the front; one already in front of
    // it would go behind, so the camera stays.
    const double centre = session.focus().centre_depth(camera);
    if (focus.depth > centre) {
      camera = session.focus().flipped(camera);
      const double before = focus.depth;
      focus.depth = dot(focus.point - camera.eye(), camera.forward());
      if (speak)
        std::printf("scrim: --flip: camera turned 180° about the volume centre; the focused point moves from depth %.4g "
                    "to %.4g (the centre lies at %.4g)\n",
                    before, focus.depth, session.focus().centre_depth(camera));
      std::fflush(stdout);
    } else if (speak) {
      std::printf("scrim: --flip: the focused point (depth %.4g) already lies in front of the volume centre (%.4g); the "
                  "camera stays (turning it would put the point behind)\n",
                  focus.depth, centre);
      std::fflush(stdout);
    }
  }
  // The guideline of ch. 3, on the view that is rendered: depth of field helps when the
  // focused feature is the front one.
  if (focus.feature) focus.occluding = session.focus().occluding(camera, focus.point);
  if (speak && focus.feature && focus.occluding >= 0.1) {
    const bool behind_centre = focus.depth > session.focus().centre_depth(camera);
    std::fprintf(stderr,
                 "scrim: warning: the focused feature lies behind other visible material on its pixel (%.0f %% opacity "
                 "in front of it); depth of field on a back feature hinders depth perception (ch. 3, sec. 3.5-3.7) — %s\n",
                 100 * focus.occluding,
                 behind_centre && !d.flip ? "add --flip to view it from the other side, where it is in front"
                                          : "focus on a feature nearer the front, or view it from another side "
                                            "(--azimuth, --elevation)");
  }
  render::Lens lens{d.aperture ? *d.aperture : session.focus().default_aperture(camera, focus.depth), focus.depth};
  const double largest = session.focus().largest_circle_px(camera, lens);
  const double limit = std::max(camera.width(), camera.height()) / 4.0;
  comm::collectively(session.world(), [&] {
    if (largest > limit)
      throw Error(cat("--aperture ", lens.aperture, " blurs the volume into circles of confusion up to ",
                      largest, " px, more than a quarter of the image; use --aperture ≤ ",
                      lens.aperture * limit / largest));
  });
  if (speak)
    std::printf("scrim: depth of field: focal depth %.4g (%s), aperture %.4g%s, circles of confusion up to %.1f px\n",
                lens.focal_depth, focus.how.c_str(), lens.aperture, d.aperture ? "" : " (default)", largest);
  std::fflush(stdout);
  return lens;
}

}  // namespace

double slab_blur(const scene::DepthOfFieldSpec& dof, int image_height) {
  return dof.slab_blur ? *dof.slab_blur : 0.25 * std::max(1.0, image_height / 512.0);
}

image::Image render_frame(RenderSession& session, bool quiet) {
  const scene::Scene& s = session.scene();
  scene::Camera camera = session.camera();
  if (s.depth_of_field.any()) {
    const render::Lens lens = choose_lens(session, camera, quiet);
    if (s.depth_of_field.thin_lens()) return session.render_thin_lens(camera, lens, *s.depth_of_field.reference_samples);
    int slabs = 0;
    const double quantum = slab_blur(s.depth_of_field, camera.height());
    image::Image image = session.render_depth_of_field(camera, lens, quantum, &slabs);
    if (session.display() && !quiet)
      std::printf("scrim: %d slabs (slices whose blur σ differs by ≤ %.3g px blurred together)\n", slabs, quantum);
    return image;
  }
  return session.render(camera, s.renderer == "slice");
}

}  // namespace scrim::app
