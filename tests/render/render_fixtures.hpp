// Shared set-up for the renderer tests: render a whole volume or one brick of it, and a small
// k-d split of a volume into bricks, listed in visibility order for a camera.
#pragma once

#include <vector>

#include "scrim/image/blend.hpp"
#include "scrim/render/ray_caster.hpp"
#include "scrim/scene/scene.hpp"
#include "scrim/volume/volume_source.hpp"

namespace scrim::testing {

// A volume with what it takes to render it: transfer function, settings and camera.
struct MarchScene {
  volume::Volume data;
  scene::TransferFunction tf;
  scene::RenderSettings settings;
  scene::Camera camera;
};

inline render::PartialImage render_box(const volume::VolumeSource& source, const Box3d& owned,
                                       const scene::TransferFunction& tf,
                                       const scene::RenderSettings& settings,
                                       const scene::Camera& camera) {
  const volume::Grid& grid = source.info().grid;
  volume::Volume data = source.read_region(render::required_region(owned, grid, settings.shade));
  return render::RayCaster(data, owned, tf, settings).render(camera);
}

// Splits `box` (integer voxel coordinates) into `count` bricks along its longest axis, the
// two halves getting count/2 and count − count/2 bricks; `bias` moves each cut off the
// proportional position (0: proportional). Bricks come out front to back for `camera`: the
// half on the eye's side of each cut first (for orthographic views, the half the view
// direction enters first) — the k-d traversal that DESIGN.md prescribes, written here
// independently of scrim's own.
inline void split_in_visibility_order(const Box3d& box, int count, double bias, const volume::Grid& grid,
                                      const scene::Camera& camera, std::vector<Box3d>& out) {
  if (count == 1) {
    out.push_back(box);
    return;
  }
  Vec3d size = box.size();
  int axis = size.x >= size.y && size.x >= size.z ? 0 : (size.y >= size.z ? 1 : 2);
  int left_count = count / 2;
  double fraction = static_cast<double>(left_count) / count + bias;
  double cut = std::round(box.lo[axis] + fraction * size[axis]);
  cut = std::clamp(cut, box.lo[axis] + 1, box.hi[axis] - 1);
  Box3d left = box, right = box;
  left.hi[axis] = cut;
  right.lo[axis] = cut;
  bool left_first;
  if (camera.orthographic()) {
    left_first = camera.forward()[axis] > 0;
  } else {
    double eye = grid.index(camera.eye())[axis];
    left_first = eye < cut;
  }
  const Box3d& front = left_first ? left : right;
  const Box3d& back = left_first ? right : left;
  int front_count = left_first ? left_count : count - left_count;
  split_in_visibility_order(front, front_count, -bias, grid, camera, out);
  split_in_visibility_order(back, count - front_count, bias * 0.7, grid, camera, out);
}

// Front-to-back serial composite of images already in visibility order.
inline image::Image composite_in_order(const std::vector<image::Image>& images) {
  image::Image acc(images.front().width(), images.front().height(), Rect{});
  for (const image::Image& im : images) acc = image::over(acc, im);
  return acc;
}

}  // namespace scrim::testing
