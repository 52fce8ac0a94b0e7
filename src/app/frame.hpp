// One frame of `scrim render` (and of the Python module's scrim.render): ray cast or sliced,
// with slice-based depth of field (--dof) or the thin-lens reference (--dof-reference N), as
// the session's scene says.
#pragma once

#include "render_session.hpp"
#include "scrim/image/image.hpp"
#include "scrim/scene/scene.hpp"

namespace scrim::app {

// The final image on the display rank (empty elsewhere). `quiet`: nothing printed about the
// lens and the slabs.
image::Image render_frame(RenderSession& session, bool quiet = false);

// Slices whose blur σ differ by at most this many pixels are blurred together: --dof-slab-blur,
// or 0.25 px per 512 pixels of image height (the same slabs, and the same blur error relative
// to the image, at any resolution).
double slab_blur(const scene::DepthOfFieldSpec& dof, int image_height);

}  // namespace scrim::app
