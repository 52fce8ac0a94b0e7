"""Volumes and opacity transfer functions in Python, for finding features automatically.

Only what the feature finder needs: the scalar field on scrim's grid (NRRD as the repository's
datasets use it, raw files, scrim's synthetic volumes) and the opacity part of a transfer
function (scrim's built-in presets, --opacity specs, --range), ported from src/volume and
src/scene.  Colour does not matter for where the opacity is.
"""
from __future__ import annotations

import gzip
import os
import re
from dataclasses import dataclass

import numpy as np

_TYPES = {
    "uint8": "u1", "uchar": "u1", "unsigned char": "u1", "uint8_t": "u1",
    "int8": "i1", "signed char": "i1", "char": "i1", "int8_t": "i1",
    "uint16": "u2", "ushort": "u2", "unsigned short": "u2", "unsigned short int": "u2", "uint16_t": "u2",
    "int16": "i2", "short": "i2", "short int": "i2", "signed short": "i2", "signed short int": "i2", "int16_t": "i2",
    "uint32": "u4", "uint": "u4", "unsigned int": "u4", "uint32_t": "u4",
    "int32": "i4", "int": "i4", "signed int": "i4", "int32_t": "i4",
    "float32": "f4", "float": "f4", "float64": "f8", "double": "f8",
}


@dataclass
class Grid:
    data: np.ndarray          # indexed [k, j, i] (z, y, x), float32
    spacing: np.ndarray       # (sx, sy, sz)
    origin: np.ndarray        # world position of voxel (0, 0, 0)

    @property
    def dims(self):
        return np.array(self.data.shape[::-1])

    @property
    def bounds(self):
        return self.origin, self.origin + (self.dims - 1) * self.spacing


# --- NRRD ---------------------------------------------------------------------------------
def read_nrrd(path: str) -> Grid:
    with open(path, "rb") as f:
        raw = f.read()
    text_end = raw.find(b"\n\n")
    header = raw[: text_end if text_end >= 0 else len(raw)].decode("latin-1")
    fields = {}
    for line in header.splitlines()[1:]:
        if not line or line.startswith("#"):
            continue
        if ":=" in line:
            continue
        key, _, value = line.partition(":")
        fields[key.strip().lower()] = value.strip()
    if int(fields.get("dimension", "3")) != 3:
        raise ValueError(f"{path}: only 3-D NRRD volumes are supported")
    sizes = [int(s) for s in fields["sizes"].split()]
    dtype = np.dtype(_TYPES[fields["type"].lower()])
    if dtype.itemsize > 1:
        dtype = dtype.newbyteorder("<" if fields.get("endian", "little") == "little" else ">")
    encoding = fields.get("encoding", "raw").lower()
    if encoding not in ("raw", "gzip", "gz"):
        raise ValueError(f"{path}: NRRD encoding '{encoding}' is not supported by the feature finder")
    spacing = np.ones(3)
    if "spacings" in fields:
        spacing = np.array([float(s) for s in fields["spacings"].split()])
    elif "space directions" in fields:
        vecs = re.findall(r"\(([^)]*)\)", fields["space directions"])
        spacing = np.array([np.linalg.norm([float(x) for x in v.split(",")]) for v in vecs])
    origin = np.zeros(3)
    if "space origin" in fields:
        origin = np.array([float(x) for x in re.findall(r"\(([^)]*)\)", fields["space origin"])[0].split(",")])
    elif "axis mins" in fields:
        origin = np.array([float(x) for x in fields["axis mins"].split()])
    skip = int(fields.get("byte skip", "0"))
    base = os.path.dirname(path)
    datafile = fields.get("data file") or fields.get("datafile")
    chunks = []
    if datafile is None:
        chunks.append(raw[text_end + 2:])
        files = []
    elif datafile.upper().startswith("LIST"):
        files = [ln.strip() for ln in header.split("data file:", 1)[1].splitlines()[1:] if ln.strip()]
    else:
        parts = datafile.split()
        if len(parts) >= 4 and "%" in parts[0]:
            lo, hi, step = int(parts[1]), int(parts[2]), int(parts[3])
            files = [parts[0] % i for i in range(lo, hi + (1 if step > 0 else -1), step)]
        else:
            files = [datafile]
    for name in files:
        with open(os.path.join(base, name), "rb") as f:
            chunks.append(f.read())
    n = sizes[0] * sizes[1] * sizes[2]
    per_chunk = n * dtype.itemsize // max(len(chunks), 1)
    blobs = []
    for c in chunks:
        if encoding in ("gzip", "gz"):
            c = gzip.decompress(c)
        blobs.append(c[len(c) - per_chunk:] if skip == -1 else c[skip:])
    data = b"".join(blobs)
    arr = np.frombuffer(data, dtype=dtype, count=n).reshape(sizes[2], sizes[1], sizes[0]).astype(np.float32)
    return Grid(arr, spacing, origin)


def read_raw(path: str, dims, dtype="uint8", endian="little", spacing=(1, 1, 1), header_skip=0) -> Grid:
    dt = np.dtype(_TYPES[dtype])
    if dt.itemsize > 1:
        dt = dt.newbyteorder("<" if endian == "little" else ">")
    opener = gzip.open if path.endswith(".gz") else open
    with opener(path, "rb") as f:
        data = f.read()[header_skip:]
    nx, ny, nz = dims
    arr = np.frombuffer(data, dtype=dt, count=nx * ny * nz).reshape(nz, ny, nx).astype(np.float32)
    return Grid(arr, np.asarray(spacing, float), np.zeros(3))


# --- synthetic volumes (src/volume/synthetic.cpp) -----------------------------------------
def _lattice(x, y, z):
    with np.errstate(over="ignore"):
        h = (x.astype(np.int64).view(np.uint64) * np.uint64(0x9E3779B97F4A7C15)) ^ \
            (y.astype(np.int64).view(np.uint64) * np.uint64(0xC2B2AE3D27D4EB4F)) ^ \
            (z.astype(np.int64).view(np.uint64) * np.uint64(0x165667B19E3779F9))
        h ^= h >> np.uint64(31)
        h *= np.uint64(0xBF58476D1CE4E5B9)
        h ^= h >> np.uint64(29)
    return ((h >> np.uint64(40)).astype(np.float32) / np.float32(1 << 24)).astype(np.float64)


def _value_noise(px, py, pz):
    fx, fy, fz = np.floor(px), np.floor(py), np.floor(pz)
    tx, ty, tz = px - fx, py - fy, pz - fz
    s = lambda t: t * t * (3 - 2 * t)  # noqa: E731
    sx, sy, sz = s(tx), s(ty), s(tz)
    ix, iy, iz = fx.astype(np.int64), fy.astype(np.int64), fz.astype(np.int64)
    v = np.zeros_like(px)
    for c in range(8):
        dx, dy, dz = c & 1, (c >> 1) & 1, (c >> 2) & 1
        w = (sx if dx else 1 - sx) * (sy if dy else 1 - sy) * (sz if dz else 1 - sz)
        v += w * _lattice(ix + dx, iy + dy, iz + dz)
    return v.astype(np.float32).astype(np.float64)


def _turbulence(px, py, pz):
    total, amp, norm = 0.0, 0.5, 0.0
    qx, qy, qz = px, py, pz
    for _ in range(4):
        total = total + amp * _value_noise(qx, qy, qz)
        norm += amp
        amp *= 0.5
        qx, qy, qz = qx * 2.03, qy * 2.03, qz * 2.03
    return (total / norm).astype(np.float32).astype(np.float64)


def _smoothstep(e0, e1, x):
    t = np.clip((x - e0) / (e1 - e0), 0.0, 1.0)
    return t * t * (3 - 2 * t)


def _combustion(ux, uy, uz):
    x, z, h = ux - 0.5, uz - 0.5, uy
    tubes = (-0.18, -0.06, 0.06, 0.18)
    value = np.zeros_like(x)
    for cx in tubes:
        d = np.hypot(x - cx, h - 0.05)
        inside = (d < 0.022) & (np.abs(z) < 0.40)
        value = np.where(inside, np.maximum(value, 0.32 + 0.08 * (1 - d / 0.022)), value)
    swirl = _turbulence(ux * 6, uy * 4, uz * 6)
    fine = _turbulence(ux * 15 + 3.1, uy * 10, uz * 15)
    merge = _smoothstep(0.10, 0.34, h)
    jets = np.zeros_like(x)
    for cx in tubes:
        width = 0.018 + 0.05 * merge
        dx = x - cx * (1 - 0.8 * merge) + 0.03 * (swirl - 0.5)
        along = 1 - _smoothstep(0.30, 0.42, np.abs(z))
        jets = np.maximum(jets, np.exp(-dx * dx / (width * width)) * along)
    jets = jets * _smoothstep(0.07, 0.11, h) * (1 - _smoothstep(0.28, 0.42, h))
    radius = 0.10 + 0.22 * h * h + 0.30 * _smoothstep(0.70, 0.95, h)
    r = np.hypot(x, z) + 0.12 * (swirl - 0.5)
    edge = 1 - _smoothstep(0.6, 1.0, r / radius)
    rise = _smoothstep(0.22, 0.40, h) * (1 - _smoothstep(0.93, 1.0, h))
    flame = np.maximum(0.75 * jets, edge * rise) * (0.45 + 0.55 * fine)
    return np.clip(np.maximum(value, flame), 0.0, 1.0)


def _marschner_lobb(ux, uy, uz):
    fm, alpha = 6.0, 0.25
    x, y, z = 2 * ux - 1, 2 * uy - 1, 2 * uz - 1
    rho = np.cos(2 * np.pi * fm * np.cos(np.pi * np.hypot(x, y) / 2))
    return (1 - np.sin(np.pi * z / 2) + alpha * (1 + rho)) / (2 * (1 + alpha))


_SYNTH_DIMS = {"box": (64, 64, 64), "sphere": (64, 64, 64), "marschner-lobb": (64, 64, 64),
               "combustion": (128, 204, 128)}


def synthetic(spec: str) -> Grid:
    """`synthetic:NAME[:N|:XxYxZ]` as scrim generates it."""
    parts = spec.split(":")[1:]
    name = parts[0].lower()
    if name not in _SYNTH_DIMS:
        raise ValueError(f"unknown synthetic volume '{name}'")
    dims = _SYNTH_DIMS[name]
    if len(parts) == 2:
        sizes = re.split("[xX×]", parts[1])
        if len(sizes) == 1:
            n = int(sizes[0])
            dims = (n, max(1, (n * 663 + 208) // 416) if name == "combustion" else n, n)
        else:
            dims = tuple(int(s) for s in sizes)
    nx, ny, nz = dims
    k, j, i = np.meshgrid(np.arange(nz), np.arange(ny), np.arange(nx), indexing="ij")
    ux, uy, uz = (i / max(nx - 1, 1), j / max(ny - 1, 1), k / max(nz - 1, 1))
    if name == "box":
        v = ((np.abs(ux - 0.5) <= 0.35) & (np.abs(uy - 0.5) <= 0.35) & (np.abs(uz - 0.5) <= 0.35)).astype(float)
    elif name == "sphere":
        v = np.maximum(0.0, 1.0 - np.sqrt((ux - .5) ** 2 + (uy - .5) ** 2 + (uz - .5) ** 2) / 0.5)
    elif name == "marschner-lobb":
        v = _marschner_lobb(ux, uy, uz)
    else:
        v = _combustion(ux, uy, uz)
    return Grid(v.astype(np.float32), np.ones(3), np.zeros(3))


def load(spec: str, raw: dict | None = None, root: str = ".") -> Grid:
    if spec.startswith("synthetic:"):
        return synthetic(spec)
    path = spec if os.path.isabs(spec) else os.path.join(root, spec)
    if raw:
        return read_raw(path, raw["dims"], raw.get("type", "uint8"), raw.get("endian", "little"),
                        raw.get("spacing", (1, 1, 1)), raw.get("header_skip", 0))
    low = path.lower()
    if low.endswith(".nhdr") or low.endswith(".nrrd"):
        return read_nrrd(path)
    raise ValueError(f"{spec}: give 'raw': {{dims, type, ...}} for raw volumes")


# --- opacity transfer functions (src/scene/transfer_function.cpp, presets.cpp) ---------------
_PRESET_OPACITY = {"ct-bone": [(0, 0), (0.30, 0), (0.45, 0.55), (1, 0.75)]}
_PRESET_NAMES = {"grayscale", "cool to warm", "viridis (matplotlib)", "viridis", "black-body radiation", "ct-bone"}


def parse_opacity_spec(spec: str):
    s = spec.strip()
    if s == "ramp":
        return [(0, 0), (1, 1)]
    if s.startswith("ramp:"):
        a, b = (float(x) for x in s[5:].split(","))
        return [(0, 0), (a, 0), (b, 1), (1, 1)]
    if s.startswith("flat:"):
        a = float(s[5:])
        return [(0, a), (1, a)]
    v = [float(x) for x in s.split(",")]
    return list(zip(v[0::2], v[1::2]))


def opacity_nodes(tf: str, opacity: str | None, data_range, value_range=None):
    """Opacity nodes (x, a) in scalar units, as scrim's make_transfer_function builds them."""
    key = tf.lower()
    if key not in _PRESET_NAMES and not any(n.startswith(key) for n in _PRESET_NAMES):
        raise ValueError(f"transfer function '{tf}': the feature finder knows scrim's built-in presets only; "
                         "give the features as world points instead")
    if opacity:
        nodes = parse_opacity_spec(opacity)  # fractions of the preset's span [0, 1]
    else:
        nodes = _PRESET_OPACITY.get("ct-bone" if key.startswith("ct") else key, [(0, 0), (1, 1)])
    lo, hi = value_range if value_range else data_range
    if not hi > lo:
        hi = lo + 1
    return [(lo + x * (hi - lo), a) for x, a in nodes]


def opacity_of(values, nodes):
    """Piecewise-linear opacity (midpoint 0.5, sharpness 0: what presets and specs give)."""
    xs = np.array([n[0] for n in nodes], float)
    ys = np.array([n[1] for n in nodes], float)
    return np.interp(values, xs, ys)


def corrected(alpha, step, unit):
    return np.where(alpha >= 1, 1.0, 1 - np.power(np.clip(1 - alpha, 0, 1), step / unit))


def sample(grid: Grid, points):
    """Trilinear samples at world points (N, 3); 0 outside the grid."""
    from scipy.ndimage import map_coordinates
    idx = (np.asarray(points, float) - grid.origin) / grid.spacing  # (N, 3) x, y, z
    coords = idx[:, ::-1].T  # (3, N) as z, y, x
    return map_coordinates(grid.data, coords, order=1, mode="constant", cval=0.0, prefilter=False)


def ray_box(origins, dirs, lo, hi):
    """Entry and exit t of rays through the box (t_exit < t_entry: a miss)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / dirs
        t0 = (lo - origins) * inv
        t1 = (hi - origins) * inv
    tmin = np.nanmax(np.minimum(t0, t1), axis=-1)
    tmax = np.nanmin(np.maximum(t0, t1), axis=-1)
    return tmin, tmax
