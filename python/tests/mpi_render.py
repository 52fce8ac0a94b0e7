"""Run under mpirun (3 ranks or more): a distributed render from pieces that each rank holds —
uneven z slabs, unlike scrim's k-d bricks, and overlapping pieces — equals the single-process
render of the whole array, for every compositor named on the command line. Exits non-zero on a
mismatch (printing it on rank 0)."""
import sys
from pathlib import Path

import numpy as np
from mpi4py import MPI

import scrim

comm = MPI.COMM_WORLD
rank, size = comm.Get_rank(), comm.Get_size()
compositors = sys.argv[1:] or ["radix-k", "tod-tree", "dsrb", "binary-swap", "direct-send", "auto"]

z, y, x = np.mgrid[0:40, 0:36, 0:44]
field = (np.sin(x / 5.0) * np.cos(y / 4.0) + z / 40.0).astype(np.float32)
# Early ray termination off: with it, a brick stops its rays on its own opacity, so distributed
# images differ from the single-process one by up to 1 − threshold.
options = dict(size=(96, 80), tf="Cool to Warm", azimuth=35, elevation=20, shade=True, ert_threshold=1)

# Uneven slabs along z: rank r holds [cuts[r], cuts[r + 1]), the last rank the rest.
cuts = np.linspace(0, field.shape[0], size + 1).astype(int)
cuts[1:-1] = (cuts[1:-1] * 0.7).astype(int) + 1
lo, hi = cuts[rank], cuts[rank + 1]
failures = []
reference = scrim.render(field, **options) if rank == 0 else None

for name in compositors:
    piece = scrim.Volume(field[lo:hi], offset=(lo, 0, 0), shape=field.shape)
    image = scrim.render(piece, comm=comm, compositor=name, **options)
    if rank == 0:
        err = float(np.abs(image - reference).max())
        if err > 1e-5:
            failures.append(f"{name}: max difference {err:g} from the single-process render")
    elif image is not None:
        failures.append(f"{name}: rank {rank} got an image (only rank 0 should)")

# The wire encodings through the module's keywords: the same image.
for encoding, extra in [("sparse", {}), ("auto", {"compress": "lz4"})]:
    piece = scrim.Volume(field[lo:hi], offset=(lo, 0, 0), shape=field.shape)
    image = scrim.render(piece, comm=comm, compositor="tod-tree", encoding=encoding, **extra, **options)
    if rank == 0 and float(np.abs(image - reference).max()) > 1e-5:
        failures.append(f"encoding {encoding} {extra}: differs from the single-process render")

# Overlapping pieces (one shared plane, as VTK pieces share points), x slabs this time.
xc = [0] + [field.shape[2] * (r + 1) // size for r in range(size)]
x0, x1 = xc[rank], min(field.shape[2], xc[rank + 1] + 1)
piece = scrim.Volume(field[:, :, x0:x1], offset=(0, 0, x0), shape=field.shape)
image = scrim.render(piece, comm=comm, compositor="tod-tree", **options)
if rank == 0 and float(np.abs(image - reference).max()) > 1e-5:
    failures.append("overlapping x pieces: differ from the single-process render")

# A file: every rank reads only its own brick.
neghip = str(Path(__file__).resolve().parents[2] / "data" / "neghip" / "neghip.nhdr")
whole = scrim.render(neghip, size=(64, 64), ert_threshold=1) if rank == 0 else None
image = scrim.render(neghip, comm=comm, size=(64, 64), ert_threshold=1, compositor="dsrb")
if rank == 0 and float(np.abs(image - whole).max()) > 1e-5:
    failures.append("a file rendered distributed differs from the single-process render")

# A rank's error stops every rank with its message.
bad = scrim.Volume(field[lo:hi], offset=(lo, 0, 0), shape=field.shape)
try:
    scrim.render(bad, comm=comm, tf="no such preset" if rank == size - 1 else "Cool to Warm")
    failures.append("a bad tf on the last rank did not raise")
except scrim.Error as e:
    if "no such preset" not in str(e) and "other parameters" not in str(e):
        failures.append(f"unexpected message: {e}")

# Pieces that leave a hole: every rank raises, naming the problem.
hole = scrim.Volume(field[lo:hi - 1] if rank == 0 else field[lo:hi], offset=(lo, 0, 0), shape=field.shape)
try:
    scrim.render(hole, comm=comm)
    failures.append("pieces with a hole did not raise")
except scrim.Error as e:
    if "cover" not in str(e):
        failures.append(f"unexpected message for a hole: {e}")

all_failures = comm.gather(failures, root=0)
if rank == 0:
    flat = [f for fs in all_failures for f in fs]
    for f in flat:
        print("FAIL:", f)
    print(f"mpi_render: {size} ranks, {len(compositors)} compositors: {'FAILED' if flat else 'ok'}")
    sys.exit(1 if flat else 0)
