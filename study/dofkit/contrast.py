"""The background grey of sec. 3.4.1 (eq. 3.3-3.4): Michelson contrast kept unchanged.

The dataset is rendered over a key colour that is easy to remove (pure green or pure blue);
every pixel whose colour is not the key colour belongs to the dataset, and its contrast is

    M_c = (L_max - L_min) / (L_max + L_min)                        (3.3)
    L   = 0.2126 R + 0.7152 G + 0.0722 B                             (3.4)

computed on the 8-bit RGB values scaled to [0, 1] (as the dissertation does: no linearisation).
The background is then the grey (R = G = B) for which the contrast of the whole image -- the
dataset composited over that grey, background pixels included -- equals the contrast of the
dataset alone.  For an opaque dataset every grey between L_min and L_max qualifies; with
translucent pixels the composite depends on the grey and the set is narrower (or a single
best grey).  Of the greys that reach the smallest |M_c(grey) - M_c(alone)| (within `tol`), the
one in the middle of that set is taken, so the choice is well defined and reproducible.

Translucent pixels at the dataset's edge show the key colour through them (a pixel of opacity
0.3 over pure green is mostly green), so the literal rule (the default, mode "literal": every
non-key pixel of the key render as it is, exactly the dissertation's computation) measures the
key as much as the dataset there, and the grey it picks can end up near the key's luminance.
Mode "straight" takes the same dataset pixels (those that are not the key colour) but measures
them by the dataset's own colour, the key's share removed, (C - (1 - alpha) K) / alpha, on the
pixels at least `fringe_alpha` opaque.  Neither can make a translucent image's contrast
independent of the grey; both pick the grey that matches their measure of the dataset alone.

Which key: of the candidate keys, the one that erases the fewest dataset pixels (a dataset
pixel of exactly the key colour would be taken for background), then the one that distorts
the dataset's contrast least (whose fringe pixels -- translucent dataset pixels blended with
the key -- widen the luminance range least), i.e. the smallest M_c(alone).  That is the dissertation's "pure green or pure
blue depending on the image"; a dataset can name its key instead.
"""
from __future__ import annotations

import numpy as np

LUMA = np.array([0.2126, 0.7152, 0.0722])
GREEN = (0.0, 1.0, 0.0)
BLUE = (0.0, 0.0, 1.0)


def luminance(rgb) -> np.ndarray:
    """Eq. 3.4 on RGB in [0, 1] (last axis)."""
    return np.asarray(rgb, dtype=float)[..., :3] @ LUMA


def michelson(lum) -> float:
    """Eq. 3.3 over a set of luminances (0 for an empty or all-black set)."""
    lum = np.asarray(lum, dtype=float).ravel()
    if lum.size == 0:
        return 0.0
    lmax, lmin = float(lum.max()), float(lum.min())
    return 0.0 if lmax + lmin <= 0 else (lmax - lmin) / (lmax + lmin)


def to_bytes(rgb) -> np.ndarray:
    """What scrim's PNG writer stores: lround(clamp(v) * 255.0f) (float32, halves away from 0)."""
    v = np.clip(np.asarray(rgb, dtype=np.float32), 0, 1) * np.float32(255)
    return np.floor(v.astype(np.float64) + 0.5).astype(np.uint8)


def composite_bytes(premultiplied_rgba, background) -> np.ndarray:
    """Premultiplied RGBA (float) over an RGB background, as scrim writes the PNG (8-bit)."""
    p = np.asarray(premultiplied_rgba, dtype=np.float32)
    bg = np.asarray(background, dtype=np.float32)
    return to_bytes(p[..., :3] + (np.float32(1) - p[..., 3:4]) * bg)


def dataset_mask(image_bytes, key) -> np.ndarray:
    """Pixels of an 8-bit image over the key colour that are not the key colour."""
    key_b = to_bytes(np.asarray(key, dtype=float))
    return np.any(np.asarray(image_bytes)[..., :3] != key_b, axis=-1)


def contrast_alone(image_bytes, key) -> float:
    """Michelson contrast of the dataset alone: the pixels that are not the key colour."""
    img = np.asarray(image_bytes)[..., :3].astype(float) / 255.0
    mask = dataset_mask(image_bytes, key)
    return michelson(luminance(img[mask]))


def choose_key(premultiplied_rgba, keys=(GREEN, BLUE)):
    """The key colour that erases the fewest dataset pixels (pixels with some opacity that come
    out exactly the key colour), then the smallest dataset-alone contrast (the least fringe);
    returns (key, that contrast)."""
    p = np.asarray(premultiplied_rgba, dtype=np.float32)
    best = None
    for key in keys:
        img = composite_bytes(p, key)
        erased = int(np.count_nonzero(~dataset_mask(img, key) & (p[..., 3] > 0)))
        c = contrast_alone(img, key)
        score = (erased, c)
        if best is None or score[0] < best[2][0] or (score[0] == best[2][0] and score[1] < best[2][1] - 1e-12):
            best = (tuple(float(k) for k in key), c, score)
    return best[0], best[1]


def contrast_over_grey(premultiplied_rgba, grey: float) -> float:
    img = composite_bytes(premultiplied_rgba, (grey, grey, grey)).astype(float) / 255.0
    return michelson(luminance(img))


def choose_grey(premultiplied_rgba, target: float, levels: int = 256, tol: float = 1e-9):
    """The grey (0..1, a multiple of 1/255) whose composite keeps the contrast `target`.

    Returns (grey, contrast_with_that_grey, (lowest, highest) grey reaching the best match)."""
    greys = np.arange(levels) / (levels - 1)
    diffs = np.array([abs(contrast_over_grey(premultiplied_rgba, g) - target) for g in greys])
    best = diffs.min()
    ok = np.flatnonzero(diffs <= best + tol)
    # The middle of the run of best greys that contains the median of them (they form one run
    # for an opaque dataset; with translucent pixels there may be a few separate ones).
    runs = np.split(ok, np.flatnonzero(np.diff(ok) > 1) + 1)
    run = max(runs, key=len)
    g = greys[run[len(run) // 2]]
    return float(g), contrast_over_grey(premultiplied_rgba, g), (float(greys[run[0]]), float(greys[run[-1]]))


def contrast_alone_straight(premultiplied_rgba, key, fringe_alpha=0.5) -> float:
    """Mode "straight": the non-key pixels of the key render that are at least fringe_alpha
    opaque, measured by the dataset's own (straight, 8-bit) colour."""
    p = np.asarray(premultiplied_rgba, dtype=np.float32)
    mask = dataset_mask(composite_bytes(p, key), key) & (p[..., 3] >= fringe_alpha)
    if not mask.any():
        return 0.0
    straight = to_bytes(p[mask][:, :3] / p[mask][:, 3:4]).astype(float) / 255.0
    return michelson(luminance(straight))


def background_for(premultiplied_rgba, key=None, override=None, mode="literal", fringe_alpha=0.5) -> dict:
    """The whole rule for one rendered dataset image (float premultiplied RGBA, H x W x 4).

    `override`: a grey in [0, 1] or an RGB triple that replaces the rule (the dissertation's flame).
    `mode`: "literal" (default) or "straight" (see the module's docstring)."""
    if mode not in ("straight", "literal"):
        raise ValueError(f"contrast mode '{mode}': choose straight or literal")
    if key is None:
        key, literal = choose_key(premultiplied_rgba)
    else:
        key = tuple(float(k) for k in key)
        literal = contrast_alone(composite_bytes(premultiplied_rgba, key), key)
    alone = literal if mode == "literal" else contrast_alone_straight(premultiplied_rgba, key, fringe_alpha)
    info = {"key": list(key), "mode": mode, "contrast_alone": alone, "contrast_alone_literal": literal}
    if override is not None:
        rgb = [float(override)] * 3 if np.isscalar(override) else [float(x) for x in override]
        info.update(background=rgb, rule="override",
                    contrast_with_background=michelson(luminance(
                        composite_bytes(premultiplied_rgba, rgb).astype(float) / 255.0)))
        return info
    grey, c, (lo, hi) = choose_grey(premultiplied_rgba, alone)
    info.update(background=[grey] * 3, rule="michelson", contrast_with_background=c, grey_range=[lo, hi])
    return info
