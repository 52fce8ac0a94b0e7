#!/usr/bin/python3
"""Time VTK's CPU ray caster (vtkFixedPointVolumeRayCastMapper) on one volume.

A reference point for scrim's renderer: same volume, transfer function, camera, image size,
sample distance and thread count, so the two timings measure the same amount of work.
Prints one JSON object of timings (see README-vtk.md). VTK 9.1 renders only through X here:

  xvfb-run -a /usr/bin/python3 bench/vtk_raycast.py data/stent/stent.nhdr \
      --size 512x512 --sample-distance 0.5 --threads 2 --frames 10 --png /tmp/stent.png
"""
import argparse
import gzip
import json
import os
import statistics
import sys
import time

import numpy as np
import vtk
from vtk.util import numpy_support

# NRRD type names (all the spellings the format allows) -> numpy dtype, little-endian base.
NRRD_TYPES = {}
for names, dt in [
    (("int8", "signed char", "int8_t"), "i1"),
    (("uchar", "unsigned char", "uint8", "uint8_t"), "u1"),
    (("short", "short int", "signed short", "signed short int", "int16", "int16_t"), "i2"),
    (("ushort", "unsigned short", "unsigned short int", "uint16", "uint16_t"), "u2"),
    (("int", "signed int", "int32", "int32_t"), "i4"),
    (("uint", "unsigned int", "uint32", "uint32_t"), "u4"),
    (("longlong", "long long", "long long int", "signed long long", "signed long long int",
      "int64", "int64_t"), "i8"),
    (("ulonglong", "unsigned long long", "unsigned long long int", "uint64", "uint64_t"), "u8"),
    (("float",), "f4"),
    (("double",), "f8"),
]:
    for n in names:
        NRRD_TYPES[n] = dt


def read_nrrd(path):
    """Load a detached-header NRRD (.nhdr) into a (z, y, x) array plus its (x, y, z) spacing."""
    with open(path, "rb") as f:
        lines = f.read().decode("latin-1").splitlines()
    if not lines or not lines[0].startswith("NRRD"):
        sys.exit(f"{path}: not a NRRD header")
    fields = {}
    for line in lines[1:]:
        if not line.strip():
            break  # a blank line ends the header
        if line.startswith("#") or ":=" in line:
            continue  # comments and key/value pairs carry nothing we need
        key, _, value = line.partition(":")
        fields[key.strip().lower()] = value.strip()

    if fields.get("dimension") != "3":
        sys.exit(f"{path}: only 3-D volumes are supported")
    dims = [int(s) for s in fields["sizes"].split()]
    if "spacings" in fields:
        spacing = [float(s) for s in fields["spacings"].split()]
    else:
        spacing = [1.0, 1.0, 1.0]
    kind = NRRD_TYPES.get(fields["type"].lower())
    if kind is None:
        sys.exit(f"{path}: unsupported type {fields['type']!r}")
    big = fields.get("endian", "little") == "big" and kind[1] != "1"
    dtype = np.dtype((">" if big else "<") + kind)
    encoding = fields.get("encoding", "raw")
    if encoding not in ("raw", "gzip", "gz"):
        sys.exit(f"{path}: unsupported encoding {encoding!r} (raw or gzip only)")

    # 'data file:' is either one file or the printf form 'fmt first last step', which lists
    # one file per slice of the slowest axis (headsq's quarter.1 .. quarter.93).
    base = os.path.dirname(os.path.abspath(path))
    parts = fields["data file"].split()
    if len(parts) >= 4 and "%" in parts[0]:
        first, last, step = (int(p) for p in parts[1:4])
        names = [parts[0] % i for i in range(first, last + (1 if step > 0 else -1), step)]
    else:
        names = [fields["data file"]]

    # 'byte skip' applies to each file after decompression; -1 means "the data is the last
    # bytes of the file", which is how headers skip a leading image header of unknown size.
    skip = int(fields.get("byte skip", "0"))
    per_file = dims[0] * dims[1] * dims[2] * dtype.itemsize // len(names)
    chunks = []
    for name in names:
        opener = gzip.open if encoding != "raw" else open
        with opener(os.path.join(base, name), "rb") as f:
            blob = f.read()
        start = len(blob) - per_file if skip < 0 else skip
        if start < 0 or len(blob) - start < per_file:
            sys.exit(f"{path}: {name} holds {len(blob)} bytes, header needs {per_file}")
        chunks.append(blob[start:start + per_file])
    data = np.frombuffer(b"".join(chunks), dtype=dtype)
    return data.reshape(dims[2], dims[1], dims[0]).astype(dtype.newbyteorder("="), copy=False), spacing


def to_image_data(array, spacing):
    """Wrap a (z, y, x) array as vtkImageData: x fastest, origin 0 (as scrim places grids)."""
    image = vtk.vtkImageData()
    image.SetDimensions(array.shape[2], array.shape[1], array.shape[0])
    image.SetSpacing(*spacing)
    image.SetOrigin(0, 0, 0)
    scalars = numpy_support.numpy_to_vtk(np.ascontiguousarray(array).ravel(), deep=True)
    scalars.SetName("scalars")
    image.GetPointData().SetScalars(scalars)
    return image


def vec3(text):
    v = [float(s) for s in text.split(",")]
    if len(v) != 3:
        raise argparse.ArgumentTypeError(f"expected x,y,z, got {text!r}")
    return v


def parse_args():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("volume", help="NRRD detached header (.nhdr), or a raw file with --raw-dims")
    p.add_argument("--size", default="512x512", help="image size WxH")
    p.add_argument("--sample-distance", type=float, default=0.5, help="ray step, world units")
    p.add_argument("--threads", type=int, default=os.cpu_count())
    p.add_argument("--frames", type=int, default=10, help="timed renders after 2 warm-ups")
    p.add_argument("--eye", type=vec3)
    p.add_argument("--at", type=vec3)
    p.add_argument("--up", type=vec3)
    p.add_argument("--fov", type=float, help="vertical view angle, degrees")
    p.add_argument("--raw-dims", type=lambda s: [int(v) for v in s.split(",")])
    p.add_argument("--raw-type", default="float32", choices=["float32"])
    p.add_argument("--raw-spacing", type=vec3, default=[1.0, 1.0, 1.0])
    p.add_argument("--png", help="save the last frame here")
    p.add_argument("--json", help="also write the JSON here")
    a = p.parse_args()
    a.width, a.height = (int(v) for v in a.size.lower().split("x"))
    given = [x is not None for x in (a.eye, a.at, a.up, a.fov)]
    if any(given) and not all(given):
        p.error("--eye, --at, --up and --fov go together")
    return a


def main():
    a = parse_args()
    if a.raw_dims:
        nx, ny, nz = a.raw_dims
        array = np.fromfile(a.volume, dtype="<f4", count=nx * ny * nz).reshape(nz, ny, nx)
        spacing = a.raw_spacing
    else:
        array, spacing = read_nrrd(a.volume)
    lo, hi = float(array.min()), float(array.max())
    image = to_image_data(array, spacing)

    # scrim's benchmark transfer function: grey ramp and linear opacity ramp over [min, max],
    # opacity defined per smallest voxel spacing, trilinear sampling, no lighting.
    colour = vtk.vtkColorTransferFunction()
    colour.AddRGBPoint(lo, 0, 0, 0)
    colour.AddRGBPoint(hi, 1, 1, 1)
    opacity = vtk.vtkPiecewiseFunction()
    opacity.AddPoint(lo, 0.0)
    opacity.AddPoint(hi, 1.0)
    prop = vtk.vtkVolumeProperty()
    prop.SetColor(colour)
    prop.SetScalarOpacity(opacity)
    prop.SetScalarOpacityUnitDistance(min(spacing))
    prop.SetInterpolationTypeToLinear()
    prop.ShadeOff()

    # The global cap must be set before the mapper's threader runs; the mapper's own count is
    # what it asks for. Both are needed: the mapper defaults to all cores.
    vtk.vtkMultiThreader.SetGlobalMaximumNumberOfThreads(a.threads)
    mapper = vtk.vtkFixedPointVolumeRayCastMapper()
    mapper.SetInputData(image)
    mapper.SetNumberOfThreads(a.threads)
    # Fixed work per frame: VTK otherwise coarsens the step and the image to meet a frame-rate
    # target, which would make it faster by doing less.
    mapper.AutoAdjustSampleDistancesOff()
    mapper.SetSampleDistance(a.sample_distance)
    mapper.SetInteractiveSampleDistance(a.sample_distance)
    mapper.SetImageSampleDistance(1.0)
    if hasattr(mapper, "LockSampleDistanceToInputSpacingOff"):
        mapper.LockSampleDistanceToInputSpacingOff()

    volume = vtk.vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)
    renderer = vtk.vtkRenderer()
    renderer.SetBackground(0, 0, 0)
    renderer.AddVolume(volume)
    window = vtk.vtkRenderWindow()
    window.SetOffScreenRendering(1)
    window.SetMultiSamples(0)  # no MSAA resolve in the wall time; the ray cast is one texture
    window.SetSize(a.width, a.height)
    window.AddRenderer(renderer)

    camera = renderer.GetActiveCamera()
    if a.eye:
        camera.SetPosition(*a.eye)
        camera.SetFocalPoint(*a.at)
        camera.SetViewUp(*a.up)
        camera.SetViewAngle(a.fov)
        renderer.ResetCameraClippingRange()  # near/far only; leaves the view itself alone
    else:
        renderer.ResetCamera()

    def render():
        # VTK 9.1 ray casts the whole image on every Render() even with nothing modified
        # (checked: same times either way); Modified() keeps that true should a later VTK
        # cache the frame, and costs nothing. WaitForCompletion() (glFinish) makes the wall
        # time include putting the image on screen.
        volume.Modified()
        c0, t0 = time.process_time(), time.perf_counter()
        window.Render()
        window.WaitForCompletion()
        t1, c1 = time.perf_counter(), time.process_time()
        return t1 - t0, c1 - c0, mapper.GetTimeToDraw()

    for _ in range(2):  # the first frames build lookup tables and the min/max volume
        render()
    walls, cpus, draws = zip(*(render() for _ in range(a.frames)))

    if a.png:
        grab = vtk.vtkWindowToImageFilter()
        grab.SetInput(window)
        grab.ReadFrontBufferOff()
        grab.ShouldRerenderOff()  # save exactly the last timed frame
        grab.Update()
        writer = vtk.vtkPNGWriter()
        writer.SetFileName(a.png)
        writer.SetInputConnection(grab.GetOutputPort())
        writer.Write()

    result = {
        "renderer": "vtkFixedPointVolumeRayCastMapper",
        "vtk_version": vtk.vtkVersion.GetVTKVersion(),
        "volume": a.volume,
        "dims": list(image.GetDimensions()),
        "spacing": list(spacing),
        "data_range": [lo, hi],
        "width": a.width,
        "height": a.height,
        "sample_distance": a.sample_distance,
        "threads": a.threads,
        # What VTK actually uses: the mapper's threader count, capped by the global maximum.
        "mapper_threads": mapper.GetNumberOfThreads(),
        "global_max_threads": vtk.vtkMultiThreader.GetGlobalMaximumNumberOfThreads(),
        "frames": a.frames,
        "median_s": statistics.median(walls),
        "min_s": min(walls),
        "max_s": max(walls),
        "time_to_draw_median_s": statistics.median(draws),
        # Process CPU time / wall time during Render(): about N when N threads are busy.
        "cpu_per_wall": sum(cpus) / sum(walls),
        "frame_s": [round(w, 6) for w in walls],
        # The camera used, so scrim can be given exactly the same view (--eye/--at/--up/--fov).
        "camera": {"eye": list(camera.GetPosition()), "at": list(camera.GetFocalPoint()),
                   "up": list(camera.GetViewUp()), "fov": camera.GetViewAngle()},
    }
    text = json.dumps(result, indent=2)
    print(text)
    if a.json:
        with open(a.json, "w") as f:
            f.write(text + "\n")


if __name__ == "__main__":
    main()
