// The SIMD marcher: one ray per lane. A packet of W neighbouring pixels (4×2 with AVX2, 4×4
// with AVX-512) steps through the sample lattice together — lattice index k the same in every
// lane, each lane on its own ray — so that every lane runs the scalar marcher's recurrence: the
// same fma per axis for the position, the same interpolation, table entry, shading and
// front-to-back update, in the same order. A lane's pixel is therefore exactly the scalar
// marcher's. Lanes before their ray's first sample, past its last, terminated early or with no
// ray at all are masked: they read at a point inside the brick and add nothing.
//
// One ray per lane, rather than W consecutive samples of one ray, needs no prefix product of the
// batch's transmittances, no masked tail batch per ray and no horizontal sums; neighbouring
// pixels' samples are a fraction of a voxel apart, so their reads share cache lines.
#pragma once

#include "simd_sampler.hpp"

#ifdef SCRIM_HAVE_SIMD_MARCHER

#include <algorithm>
#include <bit>
#include <cstdint>
#include <limits>

#include "lattice.hpp"
#include "opacity_restep.hpp"

namespace scrim::render {

template <typename S>
struct Packet {
  using F = typename S::F;
  F g0[3], dg[3];  // each lane's lattice: sample k at g0 + k·dg (Lattice::at)
  // Each lane's samples, k0 + first ≤ k ≤ k0 + last, relative to the packet's first sample k0
  // (so that floats hold them exactly); a lane with none has first > last.
  F first, last;
  F light[3];           // each lane's direction toward the eye (the headlight)
  F exponent;           // each lane's opacity re-correction (view-aligned slices; else 1)
  bool restep = false;  // some lane's exponent is not 1
  int64_t k0 = 0, k1 = -1;  // the packet's samples: the lanes' smallest first and largest last
};

template <typename S>
struct PacketState {
  typename S::F r = S::zero(), g = S::zero(), b = S::zero(), t = S::set1(1.0f);
};

// Runs of samples in one macro cell. Returns m such that every `active` lane's samples k … k + m
// stay in the macro cell of its sample k (up to its ray's last sample), and no `waiting` lane
// starts before k + m + 1. The guess (the nearest cell face along each lane's ray) is checked by
// computing the last sample exactly as the march does: positions grow monotonically with k, so if
// that sample is in the cell, so is every one before it; a failed check gives a shorter run. The
// march uses it twice: where every lane's cell is invisible, it jumps the run (empty-space jump);
// where every lane's cell is visible, it skips the run's visibility reads. Either way the samples
// classified, and so the image, are the scalar marcher's.
// Out of line: inlined it would crowd the march's registers.
template <typename S>
[[gnu::noinline]] int64_t steps_in_cells(const Packet<S>& p, int64_t k, const typename S::M& active,
                                         const typename S::M& waiting, const typename S::F& gx,
                                         const typename S::F& gy, const typename S::F& gz,
                                         const typename S::F& inv_cell) {
  using F = typename S::F;
  using M = typename S::M;
  const F zero = S::zero(), one = S::set1(1.0f), cell = S::set1(static_cast<float>(MacroCellGrid::kCell));
  const F inf = S::set1(std::numeric_limits<float>::infinity());
  const F g[3] = {gx, gy, gz};
  F fl[3];
  F ahead = inf;  // steps until the lane's ray reaches a face of its cell
  for (int a = 0; a < 3; ++a) {
    fl[a] = S::floor(S::mul(g[a], inv_cell));
    const M up = S::gt(p.dg[a], zero), down = S::gt(zero, p.dg[a]);
    const F face = S::mul(S::select(up, S::add(fl[a], one), fl[a]), cell);
    ahead = S::min(ahead, S::select(S::mask_or(up, down), S::div(S::sub(face, g[a]), p.dg[a]), inf));
  }
  // Samples strictly before the face stay in the cell; lanes still to start (their first sample
  // at rel = first) must not be passed.
  const F rel = S::set1(static_cast<float>(k - p.k0));
  const F allowed = S::select(active, S::sub(S::ceil(ahead), one),
                              S::select(waiting, S::sub(S::sub(p.first, rel), one), inf));
  float lanes[S::W];
  S::store(lanes, allowed);
  float least = std::numeric_limits<float>::infinity();
  for (float v : lanes) least = std::min(least, v);
  if (!(least >= 1.0f)) return 0;
  int64_t m = std::min<int64_t>(static_cast<int64_t>(std::min(least, 1e7f)), p.k1 - k);
  // The check, at each active lane's last skipped sample (k + m, or its ray's last sample); a
  // rounding at the face may cost the last step.
  for (; m >= 1; m = m > 1 ? m - 1 : 0) {
    const F kf = S::add(S::set1(static_cast<float>(p.k0)), S::min(S::set1(static_cast<float>(k + m - p.k0)), p.last));
    M inside = active;
    for (int a = 0; a < 3; ++a)
      inside = S::mask_and(inside, S::eq(S::floor(S::mul(S::fmadd(kf, p.dg[a], p.g0[a]), inv_cell)), fl[a]));
    if (S::bits(inside) == S::bits(active)) return m;
    if (m == 1) break;
  }
  return 0;
}

// The lane samples in k + 1 … k + m (counted as skipped): each active lane's, up to its last.
template <typename S>
int64_t skipped_lane_samples(const Packet<S>& p, int64_t k, typename S::M active, int64_t m) {
  if (m == 0) return 0;
  float last[S::W];
  S::store(last, p.last);
  int64_t n = 0;
  const unsigned bits = S::bits(active);
  for (int lane = 0; lane < S::W; ++lane) {
    if (bits >> lane & 1u) n += std::min<int64_t>(m, static_cast<int64_t>(last[lane]) - (k - p.k0));
  }
  return n;
}

// Marches the packet (samples inside the owned box); returns the lanes, as bits, that early ray
// termination stopped.
template <typename T, typename S>
unsigned march_packet(const MarchContext& c, const SimdSampler<T, S>& sample, const Packet<S>& p, PacketState<S>& ray,
                      RenderStats& stats) {
  using F = typename S::F;
  using I = typename S::I;
  using M = typename S::M;
  const F scale = S::set1(c.table->scale()), offset = S::set1(c.table->offset());
  const F last_entry = S::set1(ClassificationTable::kEntries - 1);
  const F zero = S::zero(), one = S::set1(1.0f);
  const F min_t = S::set1(c.min_transmittance);
  const float* table = p.restep ? c.table->optical_floats() : c.table->entry_floats();
  const F safe_x = S::set1(c.lo[0]), safe_y = S::set1(c.lo[1]), safe_z = S::set1(c.lo[2]);
  const F inv_cell = S::set1(1.0f / MacroCellGrid::kCell);
  const F cell_x = S::set1(c.cell_first[0]), cell_y = S::set1(c.cell_first[1]), cell_z = S::set1(c.cell_first[2]);
  const F cell_sy = S::set1(c.cell_stride_y), cell_sz = S::set1(c.cell_stride_z);
  const int* visibility = c.visibility;
  M alive = S::le(p.first, p.last);
  int64_t visible_until = -1;  // every lane of `checked` stays in a visible cell up to this sample
  unsigned checked = 0;
  for (int64_t k = p.k0; k <= p.k1; ++k) {
    const F rel = S::set1(static_cast<float>(k - p.k0));
    const M pending = S::mask_and(alive, S::le(rel, p.last));
    if (!S::bits(pending)) break;
    M active = S::mask_and(pending, S::ge(rel, p.first));
    if (!S::bits(active)) continue;
    const F kf = S::set1(static_cast<float>(k));  // static_cast<float>(k), as Lattice::at
    const F gx = S::select(active, S::fmadd(kf, p.dg[0], p.g0[0]), safe_x);
    const F gy = S::select(active, S::fmadd(kf, p.dg[1], p.g0[1]), safe_y);
    const F gz = S::select(active, S::fmadd(kf, p.dg[2], p.g0[2]), safe_z);
    if (visibility && !(k <= visible_until && (S::bits(active) & ~checked) == 0)) {
      // Empty-space skipping: lanes whose sample lies in a macro cell that the transfer
      // function leaves invisible classify to zero opacity; when no lane is left, nothing is
      // sampled.
      F x = S::sub(S::floor(S::mul(gx, inv_cell)), cell_x);
      F y = S::sub(S::floor(S::mul(gy, inv_cell)), cell_y);
      F z = S::sub(S::floor(S::mul(gz, inv_cell)), cell_z);
      I cell = S::to_int(S::fmadd(z, cell_sz, S::fmadd(y, cell_sy, x)));
      const M seen = S::mask_and(S::nonzero(S::template load<4, 4>(visibility, S::offsets(cell))), active);
      stats.samples_skipped += std::popcount(S::bits(active)) - std::popcount(S::bits(seen));
      if (!S::bits(seen)) {
        const int64_t m = steps_in_cells<S>(p, k, active, S::mask_andnot(pending, active), gx, gy, gz, inv_cell);
        const int64_t jumped = skipped_lane_samples<S>(p, k, active, m);
        stats.samples_skipped += jumped;
        stats.samples_jumped += jumped;
        k += m;
        continue;
      }
      if (S::bits(seen) == S::bits(active)) {  // every lane visible: no more reads until one may leave its cell
        visible_until = k + steps_in_cells<S>(p, k, active, S::mask_andnot(active, active), gx, gy, gz, inv_cell);
        checked = S::bits(active);
      }
      active = seen;
    }
    stats.samples += std::popcount(S::bits(active));
    const F s = sample(gx, gy, gz);
    const F u = S::min(S::max(S::fmadd(s, scale, offset), zero), last_entry);
    F cr, cg, cb, a;
    S::load_quads(table, S::to_int(u), cr, cg, cb, a);
    if (p.restep) restep_optical<S>(cr, cg, cb, a, p.exponent);  // (r, g, b, τ) → premultiplied, corrected
    a = S::keep(a, active);
    if (!S::bits(S::gt(a, zero))) continue;
    if (c.shade) {
      auto clamp = [&](F v, float hi) { return S::min(S::max(v, zero), S::set1(hi)); };
      F nx = S::sub(sample.clamped(clamp(S::add(gx, one), c.grid_max[0]), gy, gz),
                    sample.clamped(clamp(S::sub(gx, one), c.grid_max[0]), gy, gz));
      F ny = S::sub(sample.clamped(gx, clamp(S::add(gy, one), c.grid_max[1]), gz),
                    sample.clamped(gx, clamp(S::sub(gy, one), c.grid_max[1]), gz));
      F nz = S::sub(sample.clamped(gx, gy, clamp(S::add(gz, one), c.grid_max[2])),
                    sample.clamped(gx, gy, clamp(S::sub(gz, one), c.grid_max[2])));
      nx = S::mul(nx, S::set1(c.inv_two_spacing[0]));
      ny = S::mul(ny, S::set1(c.inv_two_spacing[1]));
      nz = S::mul(nz, S::set1(c.inv_two_spacing[2]));
      F len2 = S::fmadd(nx, nx, S::fmadd(ny, ny, S::mul(nz, nz)));
      F dot = S::fmadd(nx, p.light[0], S::fmadd(ny, p.light[1], S::mul(nz, p.light[2])));
      M has_normal = S::gt(len2, zero);
      // |n·l| / |n|, two-sided; 0 where there is no gradient (ambient light only).
      F ndl = S::min(S::keep(S::div(S::abs(dot), S::sqrt(len2)), has_normal), one);
      F lit = S::fmadd(S::set1(c.diffuse), ndl, S::set1(c.ambient));
      I si = S::to_int(S::fmadd(ndl, S::set1(kSpecularEntries - 1), S::set1(0.5f)));
      F spec = S::keep(
          S::mul(S::set1(c.specular), S::bits_as_float(S::template load<4, 4>(c.specular_table, S::offsets(si)))),
          has_normal);
      F as = S::mul(a, spec);
      cr = S::fmadd(cr, lit, as);
      cg = S::fmadd(cg, lit, as);
      cb = S::fmadd(cb, lit, as);
    }
    // The scalar update, lane by lane; masked lanes have weight 0 and opacity 0.
    const F w = S::keep(ray.t, active);
    ray.r = S::fmadd(w, cr, ray.r);
    ray.g = S::fmadd(w, cg, ray.g);
    ray.b = S::fmadd(w, cb, ray.b);
    ray.t = S::mul(ray.t, S::sub(one, a));
    alive = S::mask_andnot(alive, S::le(ray.t, min_t));
  }
  return S::bits(S::le(ray.t, min_t));
}

}  // namespace scrim::render

#endif
