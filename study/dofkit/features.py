"""Features and pairs of features at different depths (sec. 3.4.1, Table 3.3).

A *feature* is a world point.  Features are given in the configuration, or found here: rays
of the view's camera are marched through the volume (scrim's sample distance and opacity
correction), each sample's contribution to its pixel is w = alpha * T (T the transmittance in
front of it), and each pixel's feature is the sample contributing most.  Features are the
local maxima of that per-pixel contribution over the image, on smooth parts of the depth map
(not on silhouettes), spread apart by at least an ellipse, from strongest down.

A *pair* is two features whose view depths differ by 5 % to 60 % of the depth of the volume
(the extent of its bounding box along the view direction), that lie side by side (their
ellipses, one left and one right, do not overlap and stay inside the image, in both the
orthographic and the perspective image), binned as in Table 3.3.
"""
from __future__ import annotations

import itertools
import math
import random
from dataclasses import dataclass

import numpy as np

from . import volume as V
from .camera import Camera

# Table 3.3: the range of separation and the number of test images in each.
TABLE_3_3 = [(0.00, 0.10, 12), (0.10, 0.20, 23), (0.20, 0.30, 22), (0.30, 0.40, 37), (0.40, 0.50, 49),
             (0.50, 0.60, 7)]
MIN_SEPARATION, MAX_SEPARATION = 0.05, 0.60


def bin_label(lo, hi):
    return f"{round(lo * 100)}-{round(hi * 100)}%"


def bin_of(separation, bins=TABLE_3_3):
    for lo, hi, _ in bins:
        if lo <= separation < hi or (hi == bins[-1][1] and separation == hi):
            return bin_label(lo, hi)
    return None


def apportion(total, weights):
    """Largest-remainder apportionment of `total` items to `weights`."""
    wsum = float(sum(weights))
    exact = [total * w / wsum for w in weights]
    counts = [int(math.floor(e)) for e in exact]
    order = sorted(range(len(weights)), key=lambda i: exact[i] - counts[i], reverse=True)
    for i in order[: total - sum(counts)]:
        counts[i] += 1
    return counts


@dataclass(eq=False)
class Feature:
    world: np.ndarray
    strength: float = 1.0
    source: str = "config"

    def key(self):
        return tuple(np.round(self.world, 6))


def find_features(grid: V.Grid, camera: Camera, nodes, *, resolution=96, step=None, opacity_unit=None,
                  min_strength=0.25, spacing_px=None, max_features=40, smooth_fraction=0.03, seed=0,
                  ellipse_rx=0.07):
    """Candidate features of one view: see the module's docstring.  Returns [Feature]."""
    from scipy.ndimage import maximum_filter, minimum_filter

    lo, hi = grid.bounds
    spacing_min = float(np.min(grid.spacing))
    step = step if step else 0.5 * spacing_min
    unit = opacity_unit if opacity_unit else spacing_min
    aspect = camera.width / camera.height
    gw, gh = (resolution, max(1, round(resolution / aspect))) if aspect >= 1 else \
        (max(1, round(resolution * aspect)), resolution)
    small = camera.resized(gw, gh)
    ys, xs = np.mgrid[0:gh, 0:gw]
    origins, dirs = small.rays(xs + 0.5, ys + 0.5)
    origins, dirs = origins.reshape(-1, 3), dirs.reshape(-1, 3)
    t0, t1 = V.ray_box(origins, dirs, lo, hi)
    if not camera.orthographic:
        t0 = np.maximum(t0, 0)
    best_w = np.zeros(len(origins))
    best_t = np.full(len(origins), np.nan)
    trans = np.ones(len(origins))
    hit = t1 > t0
    if hit.any():
        # A global lattice t = k * step, like scrim's.
        kmin = np.floor(np.nanmin(t0[hit]) / step)
        kmax = np.ceil(np.nanmax(t1[hit]) / step)
        for k in np.arange(kmin, kmax + 1):
            t = k * step
            active = hit & (t >= t0) & (t <= t1) & (trans > 1e-3)
            if not active.any():
                continue
            idx = np.flatnonzero(active)
            pts = origins[idx] + dirs[idx] * t
            a = V.corrected(V.opacity_of(V.sample(grid, pts), nodes), step, unit)
            w = a * trans[idx]
            better = w > best_w[idx]
            best_w[idx[better]] = w[better]
            best_t[idx[better]] = t
            trans[idx] *= 1 - a
    strength = best_w.reshape(gh, gw)
    tmap = best_t.reshape(gh, gw)
    points = (origins + dirs * np.nan_to_num(best_t)[:, None]).reshape(gh, gw, 3)
    depth = small.depth(points.reshape(-1, 3)).reshape(gh, gw)
    near, far = camera.depth_range(lo, hi)
    depth_span = max(far - near, 1e-9)
    valid = np.isfinite(tmap) & (strength >= min_strength * max(float(strength.max()), 1e-12))
    # Smooth depth: the depth map varies by less than smooth_fraction of the volume's depth in
    # the 5x5 neighbourhood (the feature is not on a silhouette, where an ellipse is ambiguous).
    dfill = np.where(np.isfinite(tmap), depth, np.inf)
    dmax = maximum_filter(np.where(np.isfinite(tmap), depth, -np.inf), size=5, mode="nearest")
    dmin = minimum_filter(dfill, size=5, mode="nearest")
    valid &= (dmax - dmin) <= smooth_fraction * depth_span
    # Greedy non-maximum suppression: the strongest remaining pixel, then nothing within an
    # ellipse radius of it (in pixels of the small image) -- the local maxima at that scale.
    spacing_px = spacing_px if spacing_px else max(2.0, ellipse_rx * gw)
    rng = np.random.default_rng(seed)
    cand = np.argwhere(valid)
    order = np.lexsort((rng.random(len(cand)), -np.round(strength[valid], 3)))
    chosen = []
    for i in order:
        y, x = cand[i]
        if all((x - cx) ** 2 + (y - cy) ** 2 >= spacing_px ** 2 for cy, cx in chosen):
            chosen.append((y, x))
            if len(chosen) >= max_features:
                break
    return [Feature(points[y, x].copy(), float(strength[y, x]), "auto") for y, x in chosen]


@dataclass(eq=False)
class Pair:
    view: str
    dataset: str
    front: Feature
    back: Feature
    separation: float          # fraction of the volume's depth
    front_depth: float
    back_depth: float
    front_side: str            # which ellipse (left/right) marks the front feature
    ellipses: dict             # projection -> {"left": (cx, cy), "right": (cx, cy)} in pixels
    bin: str

    @property
    def features(self):
        return (self.front, self.back)


def make_pair(view_name, dataset, f1: Feature, f2: Feature, cameras: dict, bounds, rx_px, ry_px, margin_px,
              gap_px, bins=TABLE_3_3, min_sep=MIN_SEPARATION, max_sep=MAX_SEPARATION):
    """The pair of two features, or None where it breaks a rule (see the module's docstring)."""
    return check_pair(view_name, dataset, f1, f2, cameras, bounds, rx_px, ry_px, margin_px, gap_px, bins,
                      min_sep, max_sep)[0]


def check_pair(view_name, dataset, f1, f2, cameras, bounds, rx_px, ry_px, margin_px, gap_px, bins=TABLE_3_3,
               min_sep=MIN_SEPARATION, max_sep=MAX_SEPARATION):
    """(Pair, None), or (None, the rule it breaks)."""
    persp = cameras["perspective"]
    near, far = persp.depth_range(*bounds)
    d1, d2 = float(persp.depth(f1.world)), float(persp.depth(f2.world))
    sep = abs(d1 - d2) / max(far - near, 1e-12)
    if not (min_sep <= sep <= max_sep):
        return None, f"separation {sep:.1%} of the volume's depth is outside {min_sep:.0%}-{max_sep:.0%}"
    front, back = (f1, f2) if d1 < d2 else (f2, f1)
    ellipses, sides = {}, set()
    for proj, cam in cameras.items():
        pf, pb = cam.project(front.world)[:2], cam.project(back.world)[:2]
        for p in (pf, pb):
            if not (rx_px + margin_px <= p[0] <= cam.width - rx_px - margin_px and
                    ry_px + margin_px <= p[1] <= cam.height - ry_px - margin_px):
                return None, f"a feature's ellipse leaves the {proj} image (at pixel {p[0]:.0f},{p[1]:.0f})"
        if abs(pf[0] - pb[0]) < 2 * rx_px + gap_px:
            return None, f"the features are not side by side in the {proj} image (|dx| = {abs(pf[0] - pb[0]):.0f} px)"
        side = "left" if pf[0] < pb[0] else "right"
        sides.add(side)
        left, right = (pf, pb) if side == "left" else (pb, pf)
        ellipses[proj] = {"left": [float(left[0]), float(left[1])], "right": [float(right[0]), float(right[1])]}
    if len(sides) != 1:  # the left one must be the left one in both projections
        return None, "the features swap sides between the projections"
    return Pair(view_name, dataset, front, back, sep, min(d1, d2), max(d1, d2), sides.pop(), ellipses,
                bin_of(sep, bins)), None


def all_pairs(view_name, dataset, features, cameras, bounds, **kw):
    out = []
    for f1, f2 in itertools.combinations(features, 2):
        p = make_pair(view_name, dataset, f1, f2, cameras, bounds, **kw)
        if p is not None:
            out.append(p)
    return out


def select_pairs(candidates: dict, n_pairs: int, bins=TABLE_3_3, seed=0, exclude=(), balance_datasets=True):
    """Choose `n_pairs` pairs from `candidates` ({dataset: [Pair]}) whose separations follow
    `bins` (apportioned), spread evenly over the datasets, with the front feature on the left
    about as often as on the right, and no pair twice.

    Returns (chosen pairs, report): report lists the target and achieved count per bin and
    where a bin had to borrow from its neighbours."""
    rng = random.Random(seed)
    labels = [bin_label(lo, hi) for lo, hi, _ in bins]
    target = dict(zip(labels, apportion(n_pairs, [c for _, _, c in bins])))
    excluded = {_pair_key(p) for p in exclude}
    pools = {ds: [p for p in pairs if _pair_key(p) not in excluded] for ds, pairs in candidates.items()}
    for pool in pools.values():
        rng.shuffle(pool)
    datasets = sorted(pools)
    per_ds = {ds: 0 for ds in datasets}
    quota = dict(zip(datasets, apportion(n_pairs, [1] * len(datasets)))) if datasets else {}
    sides = {"left": 0, "right": 0}
    used_features: dict = {}
    chosen, borrowed = [], []

    def take(label):
        # Datasets below their quota first, fewest chosen first; then any dataset.
        order = sorted(datasets, key=lambda d: (per_ds[d] >= quota[d] if balance_datasets else 0, per_ds[d],
                                                rng.random()))
        for ds in order:
            options = [p for p in pools[ds] if p.bin == label]
            if not options:
                continue
            want = "left" if sides["left"] <= sides["right"] else "right"
            options.sort(key=lambda p: (p.front_side != want,
                                        used_features.get(p.front.key(), 0) + used_features.get(p.back.key(), 0)))
            p = options[0]
            pools[ds].remove(p)
            per_ds[ds] += 1
            sides[p.front_side] += 1
            for f in p.features:
                used_features[f.key()] = used_features.get(f.key(), 0) + 1
            chosen.append(p)
            return True
        return False

    achieved = {label: 0 for label in labels}
    # Scarce bins first, so that they get the pairs they can.
    for label in sorted(labels, key=lambda l: sum(p.bin == l for pool in pools.values() for p in pool)):
        for _ in range(target[label]):
            if take(label):
                achieved[label] += 1
                continue
            # Borrow from the nearest bin that still has pairs.
            i = labels.index(label)
            for d in sorted(range(len(labels)), key=lambda j: (abs(j - i), j)):
                if d != i and take(labels[d]):
                    achieved[labels[d]] += 1
                    borrowed.append((label, labels[d]))
                    break
    report = {"target": target, "achieved": achieved, "borrowed": borrowed, "per_dataset": per_ds,
              "front_side": sides, "short": n_pairs - len(chosen)}
    return chosen, report


def _pair_key(p: Pair):
    return (p.view, tuple(sorted((p.front.key(), p.back.key()))))
