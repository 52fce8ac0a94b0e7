// scrim render [VOLUME] [options]: one volume, one image — in one process, or sort-last under
// mpirun: every rank builds the same k-d decomposition, loads only its brick plus ghost layer,
// renders it on the global sample lattice, and the ranks composite; rank 0 (the display rank)
// writes the image.
//
// Failures: each phase (set-up, load, render, write) ends with a collective agreement, so a
// failure on any rank stops every rank with that rank's message and a non-zero exit; a failure
// inside compositing, where other ranks may be waiting for messages, aborts the job.
//
// A compositor that overlaps compositing with rendering (DSRB) gets its context from the
// bricks' expected screen rects before anyone renders, and each rank starts compositing the
// moment its own render ends: there is no agreement after rendering (a render failure aborts
// the job). The others start once every rank has rendered. A rank the compositor sets aside
// (DSRB's dedicated scheduler) gets no brick: the volume is cut into P − 1.
//
// Depth of field (--dof: slice-based, Schott et al.; --dof-reference N: thin lens) renders one
// composite per slab or lens sample; see RenderSession and render/depth_of_field.hpp.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "render_flags.hpp"
#include "render_session.hpp"
#include "scrim/base/error.hpp"
#include "scrim/base/fault.hpp"
#include "scrim/base/files.hpp"
#include "scrim/base/timer.hpp"
#include "scrim/base/trace.hpp"
#include "scrim/comm/collective_error.hpp"
#include "scrim/comm/schedule.hpp"
#include "scrim/composite/compositor.hpp"
#include "scrim/image/image_io.hpp"
#include "scrim/partition/kd_tree.hpp"
#include "scrim/render/ray_caster.hpp"
#include "scrim/scene/presets.hpp"
#include "volume_loading.hpp"

namespace scrim::app {

namespace {

void list_compositors() {
  for (const composite::CompositorInfo& c : composite::registry())
    std::printf("%-20s %s  [%s]\n", c.name.c_str(), c.description.c_str(), c.source.c_str());
}

// The checks of the depth-of-field flags that need no volume (the same on every rank).
void check_dof_flags(const RenderFlags& f) {
  const bool any_focus = f.given("--focus-depth") || f.given("--focus-point") || f.given("--focus-pixel") ||
                         f.given("--aperture") || f.flip;
  if (f.dof && f.dof_reference > 0)
    throw Error("give --dof (slice-based depth of field) or --dof-reference N (the thin-lens reference), not both");
  if (any_focus && !f.dof && f.dof_reference == 0)
    throw Error("--aperture, --focus-depth, --focus-point, --focus-pixel and --flip need --dof (or --dof-reference N)");
  if (f.dof && f.given("--renderer") && f.renderer != "slice")
    throw Error(cat("--dof renders view-aligned slices; it cannot use --renderer ", f.renderer, " (drop --renderer)"));
  f.check_lens_values();
}

// Focus, flip, aperture and the chapter's guideline for one depth-of-field frame; prints what
// it chose on the display rank.
render::Lens choose_lens(RenderSession& session, const RenderFlags& f, scene::Camera& camera, bool quiet = false) {
  FocusChoice focus = session.resolve_focus(f, camera);
  const bool speak = session.display() && !quiet;
  std::fflush(stdout);
  if (f.flip) {
    camera = session.flipped(camera);
    const double before = focus.depth;
    focus.depth = dot(focus.point - camera.eye(), camera.forward());
    if (speak)
      std::printf("scrim: --flip: camera turned 180° about the volume centre; the focused point moves from depth %.4g "
                  "to %.4g\n",
                  before, focus.depth);
  } else if (speak && focus.feature && focus.occluding >= 0.1) {
    std::fprintf(stderr,
                 "scrim: warning: the focused feature lies behind other visible material on its pixel (%.0f %% opacity "
                 "in front of it); depth of field on a back feature hinders depth perception (ch. 3, sec. 3.5-3.7) — "
                 "add --flip to view it from the other side, where it is in front\n",
                 100 * focus.occluding);
  }
  render::Lens lens{f.given("--aperture") ? f.aperture : session.default_aperture(camera, focus.depth), focus.depth};
  const double largest = session.largest_circle_px(camera, lens);
  const double limit = std::max(camera.width(), camera.height()) / 4.0;
  comm::collectively(session.world(), [&] {
    if (largest > limit)
      throw Error(cat("--aperture ", lens.aperture, " blurs the volume into circles of confusion up to ",
                      static_cast<int>(largest), " px, more than a quarter of the image; use --aperture ≤ ",
                      lens.aperture * limit / largest));
  });
  if (speak)
    std::printf("scrim: depth of field: focal depth %.4g (%s), aperture %.4g%s, circles of confusion up to %.1f px\n",
                lens.focal_depth, focus.how.c_str(), lens.aperture, f.given("--aperture") ? "" : " (default)", largest);
  std::fflush(stdout);
  return lens;
}

void run_render(const RenderFlags& f) {
  const comm::Communicator world = comm::Communicator::world();
  const bool display = world.rank() == kDisplayRank;
  if (f.list_presets || f.list_compositors) {
    if (display && f.list_presets)
      for (const std::string& name : scene::builtin_preset_names()) std::cout << name << "\n";
    if (display && f.list_compositors) list_compositors();
    return;
  }
  Stopwatch total;
  comm::collectively(world, [&] {
    if (f.print_scene) return;
    if (!image::is_image_extension(f.output))
      throw Error(cat("output '", f.output, "': unknown image extension; use .png (8-bit) or .npy (float32 RGBA)"));
    if (!f.timings.empty() && f.timings == f.output)
      throw Error("--timings and --output name the same file; choose two different paths");
    if (!f.trace.empty() && (f.trace == f.output || f.trace == f.timings))
      throw Error("--trace must name a file of its own, not the --output or --timings file");
    check_dof_flags(f);
  });
  std::vector<std::filesystem::path> outputs{f.output};
  if (!f.timings.empty()) outputs.emplace_back(f.timings);
  RenderSession session(f, world, outputs);
  if (session.print_only()) {
    if (display) std::cout << scene::to_json(session.scene()).dump(2) << "\n";
    return;
  }
  scene::Camera camera = session.camera();
  image::Image image;
  Stopwatch frame_clock;
  if (f.dof || f.dof_reference > 0) {
    const render::Lens lens = choose_lens(session, f, camera);
    if (f.dof_reference > 0) {
      image = session.render_thin_lens(camera, lens, f.dof_reference);
    } else {
      int slabs = 0;
      image = session.render_depth_of_field(camera, lens, f.slab_blur(camera.height()), &slabs);
      if (display) std::printf("scrim: %d slabs (slices whose blur σ differs by ≤ %.3g px blurred together)\n", slabs,
                               f.slab_blur(camera.height()));
    }
  } else {
    image = session.render(camera, f.renderer == "slice");
  }
  session.record().frame_s = frame_clock.seconds();
  session.write(f.output, image);
  session.report(f, f.output, total.seconds());
}

}  // namespace

Action add_render_command(CLI::App& app) {
  auto f = std::make_shared<RenderFlags>();
  CLI::App* cmd = app.add_subcommand("render", "Render a volume to an image (PNG or float .npy), alone or under mpirun");
  add_render_options(*cmd, *f);
  return [f] { run_render(*f); };
}

}  // namespace scrim::app
