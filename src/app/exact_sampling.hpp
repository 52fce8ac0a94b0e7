// What a volume and a camera must satisfy for the ray caster to sample them as the scene says.
// The ray caster keeps each ray's lattice in float32 (sample k at g0 + k·dg, voxel coordinates,
// one fused multiply-add per axis — what makes bricks agree sample for sample); these checks
// refuse, with the option to change, the scenes where float32 would no longer place the
// samples right: lattice indices past 2^24, sample positions off by more than 1/8 voxel, pixel
// rays closer together than float32 tells apart. They also refuse volumes a ray cannot sample
// at all (an axis of one voxel) and world coordinates beyond what the camera's double
// arithmetic holds.
#pragma once

#include <string>

#include "scrim/scene/camera.hpp"
#include "scrim/scene/scene.hpp"
#include "scrim/volume/volume.hpp"

namespace scrim::app {

// Throws Error for a grid the ray caster cannot render: fewer than 2 voxels along an axis, or
// world coordinates (origin, corners, spacing) outside 1e-150 … 1e150. `spacing_option` names
// where the spacing came from ("--spacing", or "" for the file's header).
void check_renderable_grid(const volume::Grid& grid, const std::string& name, const std::string& spacing_option);

// Throws Error naming the camera option (--zoom, --fov, --eye, --ortho-height) or --step when
// the float32 lattice of `camera`'s rays through `grid` would misplace samples, or (--step) when
// a step is longer than the volume's diagonal. `step` is the sample distance in units of the
// smallest spacing.
void check_exact_sampling(const scene::Camera& camera, const scene::CameraSpec& spec, const volume::Grid& grid,
                          double step);

// Throws Error when the transfer function's range [lo, hi] (the data's, or --range) cannot be
// classified in float32; `what` says whose range it is.
void check_classification_range(double lo, double hi, const std::string& what);

}  // namespace scrim::app
