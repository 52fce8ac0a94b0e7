"""The camera of scrim (src/scene/camera.cpp), in Python, for placing the ellipses.

Pixel (x, y) has its centre at (x + 0.5, y + 0.5); row 0 is the top of the image.  The orbit
camera starts on +z with +y up (ParaView-like): azimuth turns about `up`, elevation lifts the
eye above the horizontal, and at zoom 1 the bounding sphere of the volume fills the view.

The generator never relies on scrim reproducing an orbit: it computes the eye here and passes
an explicit `--eye/--at/--up/--fov` (and `--ortho-height` for orthographic views) to scrim,
so the projection below is the one scrim renders with (tests/test_stimuli.py checks both the
orbit and the explicit camera against renders of small bright blobs).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


def _normalize(v):
    v = np.asarray(v, dtype=float)
    n = float(np.linalg.norm(v))
    if n == 0:
        raise ValueError("zero-length vector")
    return v / n


@dataclass
class Camera:
    eye: np.ndarray
    at: np.ndarray
    up: np.ndarray
    width: int
    height: int
    fov_deg: float = 30.0
    orthographic: bool = False
    ortho_height: float = 1.0
    u: np.ndarray = field(init=False)  # right
    v: np.ndarray = field(init=False)  # true up
    w: np.ndarray = field(init=False)  # forward

    def __post_init__(self):
        self.eye = np.asarray(self.eye, dtype=float)
        self.at = np.asarray(self.at, dtype=float)
        self.up = np.asarray(self.up, dtype=float)
        view = self.at - self.eye
        self.w = _normalize(view)
        right = np.cross(self.w, self.up)
        if np.linalg.norm(right) <= 1e-9 * np.linalg.norm(self.up):
            raise ValueError("camera up vector is parallel to the view direction")
        self.u = _normalize(right)
        self.v = np.cross(self.u, self.w)
        aspect = self.width / self.height
        if self.orthographic:
            self.half_h = self.ortho_height / 2
        else:
            self.half_h = math.tan(math.radians(self.fov_deg) / 2)
        self.half_w = self.half_h * aspect

    # --- construction -------------------------------------------------------------------
    @staticmethod
    def orbit(bounds_lo, bounds_hi, azimuth=30.0, elevation=20.0, zoom=1.0, up=(0, 1, 0),
              width=512, height=512, fov_deg=30.0, orthographic=False) -> "Camera":
        """scrim's Camera::orbit: frames the box [bounds_lo, bounds_hi]."""
        if not abs(elevation) < 90:
            raise ValueError("elevation must lie strictly between -90 and 90 degrees")
        y = _normalize(up)
        z0 = np.array([0.0, 0.0, 1.0]) - y * float(np.dot([0.0, 0.0, 1.0], y))
        if np.linalg.norm(z0) < 1e-6:
            z0 = np.array([1.0, 0.0, 0.0]) - y * float(np.dot([1.0, 0.0, 0.0], y))
        z0 = _normalize(z0)
        x0 = np.cross(y, z0)
        az, el = math.radians(azimuth), math.radians(elevation)
        direction = x0 * (math.sin(az) * math.cos(el)) + y * math.sin(el) + z0 * (math.cos(az) * math.cos(el))
        lo, hi = np.asarray(bounds_lo, float), np.asarray(bounds_hi, float)
        centre = (lo + hi) * 0.5
        radius = max(float(np.linalg.norm(hi - lo)) * 0.5, 1e-9)
        aspect = width / height
        if orthographic:
            h = 2 * radius / zoom / min(1.0, aspect)
            return Camera(centre + direction * (3 * radius), centre, np.asarray(up, float), width, height,
                          fov_deg, True, h)
        half = math.radians(fov_deg) / 2
        half_x = math.atan(math.tan(half) * aspect)
        distance = radius / math.sin(min(half, half_x)) / zoom
        return Camera(centre + direction * distance, centre, np.asarray(up, float), width, height, fov_deg, False, 1.0)

    def with_projection(self, orthographic: bool, ortho_height: float | None = None) -> "Camera":
        """The same eye, look-at point and up with the other projection."""
        return Camera(self.eye, self.at, self.up, self.width, self.height, self.fov_deg, orthographic,
                      self.ortho_height if ortho_height is None else ortho_height)

    def resized(self, width: int, height: int) -> "Camera":
        return Camera(self.eye, self.at, self.up, width, height, self.fov_deg, self.orthographic, self.ortho_height)

    # --- geometry -----------------------------------------------------------------------
    def project(self, world):
        """World point(s) (..., 3) -> (..., 3): pixel x, pixel y, depth along the view axis."""
        q = np.asarray(world, dtype=float) - self.eye
        cx, cy, cz = q @ self.u, q @ self.v, q @ self.w
        if self.orthographic:
            sx, sy = cx, cy
        else:
            sx, sy = cx / cz, cy / cz
        px = (sx / self.half_w + 1) * self.width / 2
        py = (1 - sy / self.half_h) * self.height / 2
        return np.stack([px, py, cz], axis=-1)

    def depth(self, world):
        return (np.asarray(world, dtype=float) - self.eye) @ self.w

    def rays(self, px, py):
        """Ray origins and unit directions for pixel coordinates (arrays)."""
        px, py = np.asarray(px, float), np.asarray(py, float)
        sx = (2 * px / self.width - 1) * self.half_w
        sy = (1 - 2 * py / self.height) * self.half_h
        if self.orthographic:
            origins = self.eye + sx[..., None] * self.u + sy[..., None] * self.v
            dirs = np.broadcast_to(self.w, origins.shape).copy()
        else:
            d = self.w + sx[..., None] * self.u + sy[..., None] * self.v
            dirs = d / np.linalg.norm(d, axis=-1, keepdims=True)
            origins = np.broadcast_to(self.eye, dirs.shape).copy()
        return origins, dirs

    def depth_range(self, bounds_lo, bounds_hi):
        """Near and far view depth of the box (scrim's Camera::depth_range)."""
        lo, hi = np.asarray(bounds_lo, float), np.asarray(bounds_hi, float)
        corners = np.array([[(hi if c & 1 else lo)[0], (hi if c & 2 else lo)[1], (hi if c & 4 else lo)[2]]
                            for c in range(8)])
        d = self.depth(corners)
        near, far = float(d.min()), float(d.max())
        if not self.orthographic:
            near = max(near, 0.0)
        return near, far

    def scrim_args(self) -> list[str]:
        """The command-line options that make scrim use exactly this camera."""
        def vec(a):
            return ",".join(repr(float(x)) for x in a)
        args = ["--size", f"{self.width}x{self.height}", "--eye", vec(self.eye), "--at", vec(self.at),
                "--up", vec(self.up)]
        if self.orthographic:
            args += ["--ortho-height", repr(float(self.ortho_height))]
        else:
            args += ["--perspective", "--fov", repr(float(self.fov_deg))]
        return args

    def to_json(self) -> dict:
        return {"eye": self.eye.tolist(), "at": self.at.tolist(), "up": self.up.tolist(), "width": self.width,
                "height": self.height, "fov": self.fov_deg,
                "projection": "orthographic" if self.orthographic else "perspective",
                "ortho_height": self.ortho_height if self.orthographic else None}
