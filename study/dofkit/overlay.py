"""Ellipses around the two features.

In the experiment the browser draws the ellipses (SVG over the image, so that the chosen one
can change colour); the generator stores their centres and radii in the manifest, in pixels of
the image (x right, y down, pixel (x, y) centred at (x + 0.5, y + 0.5) as in scrim).  The same
ellipses burnt into a copy of the image ("previews") show what a participant sees.
"""
from __future__ import annotations

import numpy as np

ELLIPSE_COLOR = (255, 214, 0)


def ellipse_mask(width, height, cx, cy, rx, ry, thickness=2.0):
    """Pixels whose centres lie on the ellipse's outline (within thickness/2 of it)."""
    ys, xs = np.mgrid[0:height, 0:width]
    x, y = xs + 0.5 - cx, ys + 0.5 - cy
    r = np.sqrt((x / rx) ** 2 + (y / ry) ** 2)
    # Distance to the outline along the ray from the centre, in pixels: |r - 1| times the
    # outline's distance from the centre in that direction.
    local = np.where(r > 1e-9, np.hypot(x, y) / np.maximum(r, 1e-9), min(rx, ry))
    return np.abs(r - 1) * local <= thickness / 2


def draw(image_rgb: np.ndarray, ellipses, color=ELLIPSE_COLOR, thickness=2.0) -> np.ndarray:
    """A copy of an 8-bit RGB image (H x W x 3) with each ellipse {cx, cy, rx, ry} outlined."""
    out = np.array(image_rgb, dtype=np.uint8, copy=True)
    h, w = out.shape[:2]
    for e in ellipses:
        m = ellipse_mask(w, h, e["cx"], e["cy"], e["rx"], e["ry"], thickness)
        out[m] = color
    return out


def read_png(path) -> np.ndarray:
    from PIL import Image
    with Image.open(path) as im:
        return np.asarray(im.convert("RGB"))


def write_png(path, rgb) -> None:
    from PIL import Image
    Image.fromarray(np.asarray(rgb, dtype=np.uint8)).save(path)
