// Depth of field for volume rendering (ch. 3): Schott et al.'s slice-based method and the pieces
// a thin-lens reference needs.
//
// The view-aligned slices (Slices, on planes z_j = j·Δs) are split at the focal plane z_f.
// The front part is accumulated front to back toward the focal plane, the back part back to
// front toward it; after each step the accumulated image is blurred by a Gaussian whose variance
// is the *increment* between the blur this slice needs and the blur the next one needs, so that
// a slice's total blur — the sum of the variances applied after it was added — is its own circle
// of confusion, shrinking to nothing at the focal plane (incremental filtering). The two parts
// meet at the focal plane: image = front over back. Accumulating each part *toward* the focal
// plane keeps sharp in-focus material from being smeared over the blurred material around it.
//
// Slabs: consecutive slices whose blur σ (px) differ by at most a quantum are composited first,
// then blended and blurred as one step with their mean σ. Quantum 0 is Schott's method slice by
// slice; a quantum q changes each slice's σ by less than q and turns hundreds of tiny blurs into
// tens (σ grows linearly away from the focal plane, so slabs are evenly spread in blur, thin
// where it changes fast). A slab is also the unit that
// travels under MPI: each rank renders its brick's part of a slab, the compositor combines the
// parts exactly (any compositor, visibility order), and the display rank blurs — so the
// distributed image equals the single-process one up to float rounding.
#pragma once

#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

#include "scrim/image/image.hpp"
#include "scrim/render/ray_caster.hpp"
#include "scrim/scene/camera.hpp"

namespace scrim::render {

struct Lens {
  double aperture = 0;     // lens diameter A, world units
  double focal_depth = 0;  // z_f, view depth (distance from the eye along the view direction)
};

// Eq. 3.2, c(z) = A·|z − z_f| / z: the diameter, on the focal plane, of the disc a point at view
// depth z spreads into, in pixels of `camera` (a focal-plane pixel is 2·z_f·tan(fov/2)/H wide).
// Orthographic: the lens bundle is A·|z − z_f| / z_f wide at depth z, over the constant pixel.
double circle_of_confusion_px(const scene::Camera& camera, const Lens& lens, double depth);

// The per-axis variance of a uniform disc of that diameter, c²/16 px²: the Gaussian with the
// same second moment.
double blur_variance_px2(const scene::Camera& camera, const Lens& lens, double depth);

struct Slab {
  Slices slices;
  bool front = false;     // in front of the focal plane
  double variance = 0;    // px², the square of the mean of its slices' σ
  double blur_after = 0;  // px², applied to the accumulated part after this slab is added
};

// The slabs of planes `planes` (spacing world units apart), in processing order: the front part
// front to back, then the back part back to front; `quantum` in pixels of σ.
std::vector<Slab> plan_slabs(const scene::Camera& camera, const Lens& lens, double spacing, Slices planes,
                             double quantum);

// Pixels the blur can carry material beyond its footprint: 3σ of the largest slab variance.
int blur_margin(const std::vector<Slab>& slabs);

// A normalised, symmetric kernel with exactly `variance` (px²): three taps [v/2, 1 − v, v/2] up
// to v = 1/2, beyond that a sampled Gaussian over ±⌈3σ⌉ whose width is solved for the variance.
std::vector<float> blur_kernel(double variance);

// Blurs `image` (full screen) where it may be non-zero, `area`, separably; `area` grows by the
// kernel's radius (clipped to the screen).
void gaussian_blur(image::Image& image, Rect& area, double variance, int threads = 0);

// Schott et al.'s accumulation over one screen (a canvas): add() the slabs of plan_slabs in order.
class DepthOfFieldAccumulator {
 public:
  DepthOfFieldAccumulator(int width, int height, int threads = 0);
  void add(const Slab& slab, const image::Image& part);
  // Pixels (width × height bytes) where a slab need not be rendered because what lies in front
  // already hides it, to within 1 − threshold — the early ray termination of depth of field.
  // Front part: the accumulated front is opaque there (later blurs only spread the error).
  // Back part (after the whole front part): the finished front is opaque over the whole reach
  // of the back's blur, `reach` pixels. Empty when nothing is hidden or threshold ≥ 1.
  std::vector<uint8_t> hidden(bool front, double threshold, int reach) const;
  image::Image finish();  // front over back

 private:
  image::Image front_, back_;
  Rect front_area_, back_area_;
  int threads_;
};

// The whole method for one frame. `layer(slab, canvas)` returns the slab's image on `canvas` (the
// camera widened by the blur's reach) — the brick's own part alone, or the composite of every
// rank's parts under MPI — and is called for every slab on every rank; `accumulate` is false on
// ranks that only contribute (they get an empty image back). `planes`: the volume's planes.
// `hidden` (the accumulator's, or empty) tells `layer` which pixels it may leave out; under MPI
// the caller broadcasts it from the display rank. `threshold`: early termination's opacity (1:
// off).
using DofLayer = std::function<image::Image(const Slab&, const scene::Camera& canvas, const std::vector<uint8_t>& hidden)>;
image::Image render_depth_of_field(const scene::Camera& camera, const Lens& lens, double spacing, Slices planes,
                                   double quantum, const DofLayer& layer, double threshold = 1, bool accumulate = true,
                                   int threads = 0, int* slabs_used = nullptr);

// The thin-lens reference: the average of `samples` views through lens points spread over the
// aperture (`view(camera)` renders one, composited; called on every rank).
image::Image render_thin_lens(const scene::Camera& camera, const Lens& lens, int samples,
                              const std::function<image::Image(const scene::Camera&)>& view, bool accumulate = true);

// Lens point i of n on the aperture disc (Vogel's spiral: evenly spread, deterministic), in
// world units along the camera's right and up.
std::pair<double, double> lens_point(int i, int n, double aperture);

}  // namespace scrim::render
