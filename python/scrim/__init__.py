"""scrim: distributed direct volume rendering and image compositing, from Python.

    import numpy as np, scrim
    field = np.fromfunction(lambda z, y, x: np.sin(x / 9) * np.cos(y / 7) + z / 64, (64, 64, 64))
    image = scrim.render(scrim.Volume(field.astype(np.float32)), size=(512, 512), tf="Cool to Warm")
    # image: float32 array (512, 512, 4), premultiplied RGBA, rows top to bottom

Arrays are indexed [z, y, x] (x varies fastest in memory, as in VTK, HDF5 and h5py); spacing and
origin are given as (x, y, z). Every keyword of `scrim.render` is an option of `scrim render`
(see `scrim render --help`) with '-' written '_': azimuth=30, tf="Viridis (matplotlib)",
compositor="tod-tree", dof=True, focus_depth=2.5, ... The command line's checks and messages
apply; failures raise scrim.Error.

Distributed (in situ): every rank passes the piece of the volume it holds and the whole volume's
shape, with an mpi4py communicator; the image appears on rank 0 (None elsewhere):

    from mpi4py import MPI
    piece = scrim.Volume(local, offset=(z0, y0, x0), shape=(nz, ny, nx))
    image = scrim.render(piece, comm=MPI.COMM_WORLD, compositor="tod-tree")

Pieces may be any boxes that together cover the volume; scrim moves to each rank the voxels its
own k-d brick needs, so the image equals the single-process one.

In place (no field voxel moves but the ghost layers): every rank passes its blocks, any number
(none too), as pieces that together tile the whole field without overlap, in any arrangement:

    blocks = [scrim.Volume(a, offset=o, shape=(nz, ny, nx)) for a, o in my_blocks]
    image = scrim.render(blocks=blocks, comm=MPI.COMM_WORLD, compositor="radix-k")

A session stays loaded and renders again after each change, re-doing only what the change needs
(a camera change nothing but the rays, a transfer function the classification tables):

    session = scrim.Session(scrim.Volume(field), size=(512, 512), tf="Viridis (matplotlib)")
    first = session.render()
    session.set_camera(azimuth=60, zoom=1.5)
    session.set_transfer_function("Cool to Warm", opacity="0,0,1,0.8")
    turned = session.render()      # equals scrim.render(...) with the same options
    session.update(next_step)      # new voxels on the same grid (in situ)

Under mpirun every rank holds its session and makes the same calls in the same order (each call
is collective). Rank 0 drives: it decides what changes and broadcasts it, every rank applies it:

    changes = comm.bcast(changes_from_the_user if comm.rank == 0 else None, root=0)
    session.set(**changes)
    image = session.render()       # on rank 0; None elsewhere
"""

from __future__ import annotations

import json
import os
import tempfile
from typing import Any, Sequence

import numpy as np

from . import _scrim

__all__ = ["Error", "Volume", "render", "Session", "read_volume", "presets", "compositors", "render_args", "__version__"]

__version__ = _scrim.__version__
"""scrim's version (the C++ library's, which this module is)."""

Error = _scrim.Error
"""Raised for bad input and failures, with the message `scrim render` prints."""

_DTYPES = (np.uint8, np.int8, np.uint16, np.int16, np.uint32, np.int32, np.float32, np.float64)


def _triple(value: Sequence[float], what: str, kind=float) -> tuple:
    t = tuple(kind(v) for v in value)
    if len(t) != 3:
        raise ValueError(f"{what} needs three values, got {value!r}")
    return t


class Volume:
    """Scalars on a uniform grid, from a numpy array indexed [z, y, x].

    array    3-D array of uint8, int8, uint16, int16, uint32, int32, float32 or float64 (read in
             place when C-contiguous; otherwise one contiguous copy is made)
    spacing  voxel spacing (x, y, z) in world units
    origin   world position (x, y, z) of voxel [0, 0, 0] of the whole volume
    offset   for a piece of a distributed volume: the index (z, y, x) of array[0, 0, 0] in the
             whole volume (default (0, 0, 0))
    shape    the whole volume's shape (z, y, x) (default: the array's own)
    """

    def __init__(self, array, spacing=(1.0, 1.0, 1.0), origin=(0.0, 0.0, 0.0), offset=None, shape=None):
        a = np.asarray(array)
        if a.ndim != 3:
            raise ValueError(f"a volume is a 3-D array indexed [z, y, x]; this one has shape {a.shape}")
        if a.dtype.type not in _DTYPES:
            raise TypeError(f"scrim renders uint8, int8, uint16, int16, uint32, int32, float32 and float64 "
                            f"volumes, not {a.dtype}; convert the array with .astype(numpy.float32)")
        if a.dtype.byteorder == ">" or (a.dtype.byteorder == "=" and np.little_endian is False):
            a = a.astype(a.dtype.newbyteorder("="))
        self.array = np.ascontiguousarray(a)
        self.spacing = _triple(spacing, "spacing")
        self.origin = _triple(origin, "origin")
        self.offset = (0, 0, 0) if offset is None else _triple(offset, "offset", int)
        self.shape = tuple(a.shape) if shape is None else _triple(shape, "shape", int)
        if any(o < 0 for o in self.offset) or any(o + n > s for o, n, s in zip(self.offset, a.shape, self.shape)):
            raise ValueError(f"the piece at offset {self.offset} with shape {a.shape} does not fit in the whole "
                             f"volume's shape {self.shape} (both are (z, y, x))")

    @property
    def dtype(self):
        return self.array.dtype

    def __array__(self, dtype=None, copy=None):
        """numpy.asarray(volume): the voxels, indexed [z, y, x] (the piece, for a piece)."""
        if dtype is None or np.dtype(dtype) == self.array.dtype:
            return self.array
        return self.array.astype(dtype)

    def __repr__(self):
        piece = "" if self.shape == self.array.shape else f", piece {self.array.shape} at {self.offset}"
        return f"scrim.Volume({self.dtype}, shape {self.shape}{piece}, spacing {self.spacing}, origin {self.origin})"


def _option_value(key: str, value: Any, temps: list[str]) -> str:
    if key == "size" and not isinstance(value, str):
        w, h = value
        return f"{int(w)}x{int(h)}"
    if key in ("tf", "scene") and isinstance(value, (dict, list)):
        # A transfer function (ParaView preset format) or a scene given as Python data.
        fd, path = tempfile.mkstemp(suffix=".json", prefix="scrim-")
        with os.fdopen(fd, "w") as f:
            json.dump(value, f)
        temps.append(path)
        return path
    if isinstance(value, (list, tuple, np.ndarray)):
        return ",".join(repr(float(v)) if isinstance(v, float) else str(v) for v in value)
    if isinstance(value, float):
        return repr(value)
    return os.fspath(value) if isinstance(value, os.PathLike) else str(value)


def render_args(options: dict[str, Any], temps: list[str] | None = None) -> list[str]:
    """The `scrim render` arguments for keyword options (True: a flag; False or None: left out)."""
    temps = [] if temps is None else temps
    args: list[str] = []
    for key, value in options.items():
        if value is None or value is False:
            continue
        flag = "--" + key.replace("_", "-")
        if value is True:
            args.append(flag)
        else:
            args += [flag, _option_value(key, value, temps)]
    return args


def render(volume: Volume | np.ndarray | str | os.PathLike | None = None, *, blocks: Sequence[Volume] | None = None,
           report: dict | None = None, comm=None, verbose: bool = False, **options) -> np.ndarray | None:
    """Render a volume; returns the image on rank 0 (None on other ranks).

    volume   a scrim.Volume, a 3-D numpy array, or a file (.nrrd, .nhdr, .vti, .h5[:/dataset],
             .raw with dims=/type=, synthetic:NAME[:N]); None with scene= renders the scene's volume
    blocks   instead of volume: this rank's blocks of one field (scrim.Volume pieces with offset and
             shape; any number, none too), rendered where they lie; the blocks of all ranks must
             tile the field without overlap. Only the ghost layers cross ranks. Not with scene=,
             output=, dof=, renderer= (see docs/insitu.md)
    report   with blocks=: a dict filled with what this rank did (ghost_bytes_sent,
             ghost_bytes_received, ghost_bytes_copied, pieces, passes, ghost_s, render_s,
             composite_s, composite_bytes_sent, direct_send); fragments="auto"|"passes"|
             "direct-send" says how pieces not contiguous in the order are composited
    comm     an mpi4py communicator for a distributed render (collective over it); None: this
             process alone
    verbose  print what `scrim render` prints
    options  `scrim render` options: size=(w, h), azimuth=, elevation=, zoom=, eye=(x, y, z),
             tf= (a preset name, a ParaView preset file, or a ParaView preset as a dict), opacity=,
             range=(lo, hi), step=, shade=True, compositor=, dof=True, aperture=, focus_depth=,
             scene= (a scene file or dict), output= (also write a .png or .npy), timings=, ...

    The image is float32 (H, W, 4) premultiplied RGBA, rows top to bottom, alpha kept (as
    `scrim render -o FILE.npy` writes it) — unless output= names a PNG, when it is over the
    background as in that PNG.
    """
    if report is not None and blocks is None:
        raise ValueError("report= is filled by renders of blocks= only")
    if blocks is not None:
        return _render_blocks(volume, blocks, report, comm, verbose, options)
    if isinstance(volume, np.ndarray):
        volume = Volume(volume)
    temps: list[str] = []
    try:
        if isinstance(volume, Volume):
            args = render_args(options, temps)
            return _scrim.render(args, volume.array, list(volume.shape), list(volume.offset), list(volume.spacing),
                                 list(volume.origin), None if comm is None else comm.py2f(), verbose)
        args = ([] if volume is None else [os.fspath(volume)]) + render_args(options, temps)
        return _scrim.render(args, None, [], [], [], [], None if comm is None else comm.py2f(), verbose)
    finally:
        for path in temps:
            os.unlink(path)


_CAMERA = {"azimuth", "elevation", "zoom", "eye", "at", "up", "fov", "ortho", "perspective", "ortho_height"}
_TRANSFER_FUNCTION = {"tf", "opacity", "range", "preset_range"}
_SHADING = {"shade", "no_shade", "ambient", "diffuse", "specular", "specular_power"}
_DEPTH_OF_FIELD = {"dof", "dof_reference", "aperture", "focus_depth", "focus_point", "focus_pixel", "flip",
                   "dof_slab_blur"}


class Session:
    """A render that stays loaded: set up, decomposed and classified once, rendered again after
    each change (see the module's help). `volume`, `comm`, `verbose` and the options are those of
    scrim.render, except output=, timings= and trace= (a session writes no files).

    Every set_* method takes `scrim render` options (None removes one, back to its default) and
    returns what the session set up again, e.g. ["camera"] or ["classification"]; render()
    gives the frame that scrim.render with the session's current options would give.
    """

    def __init__(self, volume: Volume | np.ndarray | str | os.PathLike | None = None, *, comm=None,
                 verbose: bool = False, **options):
        if isinstance(volume, np.ndarray):
            volume = Volume(volume)
        self._volume = volume  # the array is read in place: it lives as long as the session
        self._options: dict[str, Any] = {}
        self._temps: list[str] = []
        self._merge(options)
        handle = None if comm is None else comm.py2f()
        if isinstance(volume, Volume):
            v = volume
            self._session = _scrim.Session(self._args(), v.array, list(v.shape), list(v.offset), list(v.spacing),
                                           list(v.origin), handle, verbose)
        else:
            self._session = _scrim.Session(self._args(), None, [], [], [], [], handle, verbose)

    def _merge(self, options: dict[str, Any]) -> None:
        for key, value in options.items():
            if value is None:
                self._options.pop(key, None)
            else:
                self._options[key] = value

    def _args(self) -> list[str]:
        for path in self._temps:
            os.unlink(path)
        self._temps = []
        head = [] if self._volume is None or isinstance(self._volume, Volume) else [os.fspath(self._volume)]
        return head + render_args(self._options, self._temps)

    @property
    def options(self) -> dict[str, Any]:
        """The `scrim render` options the next frame is rendered with."""
        return dict(self._options)

    def set(self, **options) -> list[str]:
        """Any `scrim render` options (None removes one); collective."""
        previous = dict(self._options)
        self._merge(options)
        try:
            return list(self._session.configure(self._args()))
        except Exception:
            self._options = previous  # the session is as it was
            raise

    def _set_group(self, group: set, what: str, options: dict[str, Any]) -> list[str]:
        unknown = sorted(set(options) - group)
        if unknown:
            raise TypeError(f"{what} takes {', '.join(sorted(group))}; not {', '.join(unknown)} (use set() for those)")
        return self.set(**options)

    def set_camera(self, **camera) -> list[str]:
        """azimuth=, elevation=, zoom=, eye=(x, y, z), at=, up=, fov=, ortho=True, ortho_height=."""
        return self._set_group(_CAMERA, "set_camera", camera)

    def set_transfer_function(self, tf=None, **options) -> list[str]:
        """A preset name, a ParaView preset file or dict; opacity= (ramp, flat:A or "x,a,x,a,..."), range=(lo, hi),
        preset_range=True."""
        if tf is not None:
            options["tf"] = tf
        return self._set_group(_TRANSFER_FUNCTION, "set_transfer_function", options)

    def set_size(self, size) -> list[str]:
        """(width, height) in pixels."""
        return self.set(size=size)

    def set_shading(self, shade: bool = True, **lighting) -> list[str]:
        """shade=True/False and ambient=, diffuse=, specular=, specular_power=."""
        lighting["shade"] = True if shade else None
        return self._set_group(_SHADING, "set_shading", lighting)

    def set_depth_of_field(self, dof: bool | None = True, **options) -> list[str]:
        """dof=True (False: none), dof_reference=N, aperture=, focus_depth=, focus_point=, focus_pixel=(x, y),
        flip=True, dof_slab_blur=."""
        options["dof"] = True if dof else None
        if not dof:
            for key in _DEPTH_OF_FIELD - {"dof"}:
                options.setdefault(key, None)
        return self._set_group(_DEPTH_OF_FIELD, "set_depth_of_field", options)

    def set_compositor(self, compositor: str, **options) -> list[str]:
        """A compositor (scrim.compositors()) and its options (e.g. encoding="sparse")."""
        return self.set(compositor=compositor, **options)

    def set_time(self, time: float | int | None) -> list[str]:
        """A session opened on a time series (docs/time-series.md): the step of that time value when
        the series has times, else of that index (None: the first); only its brick is read, and the
        transfer function keeps the series' range."""
        return self.set(time=time)

    def render(self) -> np.ndarray | None:
        """The frame (float32 (H, W, 4) premultiplied RGBA) on rank 0; None elsewhere. Collective."""
        return self._session.render()

    def update(self, piece: Volume | np.ndarray) -> None:
        """New voxels on the session's grid (a simulation's next step; under MPI each rank's piece, as
        for scrim.render). The transfer function's range follows the new data unless range= was given."""
        if isinstance(piece, np.ndarray):
            piece = Volume(piece)
        if not isinstance(self._volume, Volume):
            raise Error("update() replaces an array volume; this session reads a file (open a new session for "
                        "another file)")
        self._session.replace_volume(piece.array, list(piece.shape), list(piece.offset), list(piece.spacing),
                                     list(piece.origin))
        self._volume = piece

    def close(self) -> None:
        """Frees the session's bricks and buffers (collective)."""
        self._session.close()
        for path in self._temps:
            os.unlink(path)
        self._temps = []

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _render_blocks(volume, blocks, report, comm, verbose: bool, options: dict) -> np.ndarray | None:
    if volume is not None:
        raise ValueError("give the field as volume= or as blocks=, not both")
    blocks = list(blocks)
    for b in blocks:
        if not isinstance(b, Volume):
            raise TypeError(f"blocks= takes scrim.Volume pieces (with offset= and shape=), not {type(b).__name__}")
        if (b.shape, b.spacing, b.origin, b.dtype) != (blocks[0].shape, blocks[0].spacing, blocks[0].origin,
                                                       blocks[0].dtype):
            raise ValueError("the blocks of one field must have the same shape=, spacing, origin and dtype")
    temps: list[str] = []
    try:
        args = render_args(options, temps)
        first = blocks[0] if blocks else None
        image, done = _scrim.render_blocks(args, [b.array for b in blocks], [list(b.offset) for b in blocks],
                                           list(first.shape) if first else [], list(first.spacing) if first else [],
                                           list(first.origin) if first else [], None if comm is None else comm.py2f(),
                                           verbose)
        if report is not None:
            report.update(done)
        return image
    finally:
        for path in temps:
            os.unlink(path)


def read_volume(spec: str | os.PathLike, box: Sequence[int] | None = None, time: float | int | None = None) -> Volume:
    """Read a volume file (.nrrd, .nhdr, .vti[:ARRAY], .h5[:/dataset], .nc[:VARIABLE], synthetic:NAME[:N]) into a
    Volume; `box` = (x0, y0, z0, x1, y1, z1) reads only that sub-box (as one rank reads its brick).
    `time`: one step of a time series (run_%04d.nrrd, run.series, run.nc:VAR, ...; docs/time-series.md),
    its time value when the series has times, else its index; without it a series reads its first step."""
    array, spacing, origin, _format, whole = _scrim.read_volume(os.fspath(spec), None if box is None else list(box),
                                                                None if time is None else repr(time) if isinstance(time, float) else str(time))
    offset = (0, 0, 0) if box is None else (box[2], box[1], box[0])
    return Volume(array, spacing=spacing, origin=origin, offset=offset, shape=whole)


def presets() -> list[str]:
    """The built-in transfer-function presets (names for tf=)."""
    return list(_scrim.presets())


def compositors() -> list[dict]:
    """The compositors (names for compositor=), with what each implements."""
    return list(_scrim.compositors())
