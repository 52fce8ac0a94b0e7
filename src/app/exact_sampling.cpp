#include "exact_sampling.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "scrim/base/error.hpp"

namespace scrim::app {

namespace {

constexpr double kFloatUlp = 0x1p-24;        // float32's relative rounding
constexpr double kLatticeSteps = 0x1p24;     // sample indices float32 holds exactly
constexpr double kPositionTolerance = 0.125;  // voxels: where a sample may lie off its place

}  // namespace

void check_renderable_grid(const volume::Grid& grid, const std::string& name, const std::string& spacing_option) {
  const Vec3i& d = grid.dims;
  for (int a = 0; a < 3; ++a)
    if (d[a] < 2)
      throw Error(cat("volume '", name, "' is ", d.x, "×", d.y, "×", d.z,
                      " voxels: the ray caster needs at least 2 along every axis (grid points are nodes, so an axis "
                      "of one voxel has no thickness for a ray to sample); repeat the slice to make it 2 thick, or "
                      "give a 3-D volume"));
  const Box3d b = grid.world_bounds();
  for (int a = 0; a < 3; ++a)
    if (!(std::fabs(b.lo[a]) <= scene::kMaxWorldDistance && std::fabs(b.hi[a]) <= scene::kMaxWorldDistance &&
          grid.spacing[a] >= 1 / scene::kMaxWorldDistance))
      throw Error(cat("volume '", name, "': its spacing (", grid.spacing, ") and origin (", grid.origin,
                      ") put its corners at (", b.lo, ") and (", b.hi,
                      "); scrim needs world coordinates within ±1e150 and a spacing of at least 1e-150, where the "
                      "camera's double arithmetic (squares of distances) holds; give ",
                      spacing_option.empty() ? "the spacing" : spacing_option, " in other units"));
}

void check_exact_sampling(const scene::Camera& camera, const scene::CameraSpec& spec, const volume::Grid& grid,
                          double step) {
  const Vec3d& spacing = grid.spacing;
  const double smallest = min_component(spacing), step_world = step * smallest;
  const Box3d box = grid.world_bounds();
  // The volume's own extent in steps: past 2^24 the lattice index itself is not exact.
  const double diagonal_steps = length(box.hi - box.lo) / step_world;
  // A step past the diagonal leaves every ray one sample at most, most of them none: a blank
  // image, not a coarse one.
  if (!(diagonal_steps >= 1))
    throw Error(cat("--step ", step, " is longer than the volume's diagonal (", diagonal_steps * step,
                    " of its smallest spacing): rays would take one sample at most, most of them none, and the image "
                    "would be blank; use --step ", diagonal_steps * step, " or less (0.5 is the default)"));
  if (!(diagonal_steps < kLatticeSteps))
    throw Error(cat("the volume's diagonal is ", diagonal_steps, " sample steps long (--step ", step,
                    " × its smallest spacing ", smallest, "; spacing (", spacing,
                    ")): the ray caster's float32 lattice counts steps exactly only up to 2^24 = 16777216; raise "
                    "--step, or give the volume a less uneven spacing"));

  // Where rays start: the eye, or (orthographic) the corners of the view rectangle on the plane
  // through it; how far from there the volume's far side lies.
  std::vector<Vec3d> origins{camera.eye()};
  if (camera.orthographic()) {
    const double half_h = camera.ortho_height() / 2, half_w = half_h * camera.width() / camera.height();
    origins.clear();
    for (double sx : {-half_w, half_w})
      for (double sy : {-half_h, half_h}) origins.push_back(camera.eye() + camera.right() * sx + camera.true_up() * sy);
  }
  double reach = 0;  // world distance from a ray's origin to the farthest corner
  for (int c = 0; c < 8; ++c) {
    const Vec3d corner = box.corner(c);
    reach = std::max(reach, camera.orthographic() ? std::fabs(dot(corner - camera.eye(), camera.forward()))
                                                  : length(corner - camera.eye()));
  }
  double error = 0;  // voxels: float32 rounding of g0 + k·dg on the worst axis
  for (const Vec3d& o : origins) {
    const Vec3d g0 = grid.index(o);
    for (int a = 0; a < 3; ++a) error = std::max(error, kFloatUlp * (std::fabs(g0[a]) + reach / spacing[a] + grid.dims[a]));
  }
  const double steps = reach / step_world;
  if (!(steps < kLatticeSteps) || !(error <= kPositionTolerance)) {
    std::string fix;
    if (camera.orthographic())
      fix = spec.ortho_height ? cat("use a smaller --ortho-height (it is ", camera.ortho_height(), ")")
                              : cat("use a larger --zoom (it is ", spec.zoom, ")");
    else if (spec.eye) fix = "move --eye closer to the volume";
    else fix = cat("bring the orbiting eye closer: a larger --zoom (it is ", spec.zoom, ") or a wider --fov (it is ", spec.fov, ")");
    throw Error(cat("the camera's rays start up to ", reach, " world units (", steps,
                    " sample steps) from the volume's far side: there the ray caster's float32 sample positions would ",
                    !(steps < kLatticeSteps) ? std::string("count past 2^24 steps, where float32 stops counting exactly")
                                             : cat("be off by up to ", error, " voxels (it keeps them within 1/8)"),
                    "; ", fix));
  }
  // Neighbouring pixels' rays must differ by more than float32 rounding of their directions
  // (perspective) or of their origins (orthographic).
  const double pixel_tolerance = 8 * kFloatUlp;
  if (!camera.orthographic()) {
    const double angle = 2 * std::tan(camera.fov_deg() * std::numbers::pi / 360) / camera.height();
    if (!(angle >= pixel_tolerance)) {
      const double smallest_fov = 2 * std::atan(pixel_tolerance * camera.height() / 2) * 180 / std::numbers::pi;
      throw Error(cat("--fov ", camera.fov_deg(), " over ", camera.height(), " pixels puts neighbouring pixels' rays ", angle,
                      " radians apart, closer than the ray caster's float32 directions tell apart; use --fov ",
                      smallest_fov, " or more (or a smaller --size)"));
    }
  } else {
    double origin_error = 0;  // world units
    for (const Vec3d& o : origins) {
      const Vec3d g0 = grid.index(o);
      for (int a = 0; a < 3; ++a) origin_error = std::max(origin_error, kFloatUlp * std::fabs(g0[a]) * spacing[a]);
    }
    const double pixel = camera.ortho_height() / camera.height();
    if (!(pixel >= 8 * origin_error))
      throw Error(cat(spec.ortho_height ? cat("--ortho-height ", camera.ortho_height())
                                        : cat("--zoom ", spec.zoom, " (a view ", camera.ortho_height(), " high)"),
                      " over ", camera.height(), " pixels makes pixels ", pixel,
                      " world units apart, closer than the ray caster's float32 ray origins tell apart here; use ",
                      spec.ortho_height ? "a larger --ortho-height" : "a smaller --zoom", " (or a smaller --size)"));
  }
}

void check_classification_range(double lo, double hi, const std::string& what) {
  if (const std::string why = scene::classification_range_problem(lo, hi); !why.empty())
    throw Error(cat(what, " ", lo, " … ", hi, ": ", why));
}

}  // namespace scrim::app
