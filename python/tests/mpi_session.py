"""Run under mpirun (3 ranks or more): a distributed scrim.Session, changed at random by rank 0
and broadcast (the documented call pattern), renders what the single-process scrim.render
renders with the same options, to 1e-5 — also across compositor changes that set a rank aside
(dsrb), shading's wider ghost margin, and update(piece). Exits non-zero on a mismatch."""
import random
import sys

import numpy as np
from mpi4py import MPI

import scrim

comm = MPI.COMM_WORLD
rank, size = comm.Get_rank(), comm.Get_size()
z, y, x = np.mgrid[0:40, 0:36, 0:44]
field = (np.sin(x / 5.0) * np.cos(y / 4.0) + z / 40.0).astype(np.float32)
cuts = np.linspace(0, field.shape[0], size + 1).astype(int)
lo, hi = cuts[rank], cuts[rank + 1]


def piece(data):
    return scrim.Volume(np.ascontiguousarray(data[lo:hi]), offset=(lo, 0, 0), shape=data.shape)


base = dict(size=(64, 56), tf="Cool to Warm", exact=True)
changes = [dict(azimuth=70), dict(elevation=-25, zoom=1.3), dict(tf="Viridis (matplotlib)"), dict(size=(48, 40)),
           dict(shade=True), dict(shade=None), dict(compositor="dsrb"), dict(compositor="tod-tree"),
           dict(compositor="radix-k"), dict(range=(0.0, 1.0)), dict(dof=True), dict(dof=None)]
session = scrim.Session(piece(field), comm=comm, **base)
rng = random.Random(36)
failures = []
redid = set()
data = field
for step in range(14):
    change = comm.bcast(rng.choice(changes) if rank == 0 else None, root=0)
    if step == 9:
        data = comm.bcast(np.ascontiguousarray(field[:, ::-1] * 2) if rank == 0 else None, root=0)
        session.update(piece(data))
    redone = session.set(**change)
    redid.update(redone)
    image = session.render()
    if rank == 0:
        expected = scrim.render(data, **session.options)
        err = float(np.abs(image - expected).max())
        if err > 1e-5:
            failures.append(f"step {step} {change}: max difference {err:g}")
    elif image is not None:
        failures.append(f"rank {rank} got an image")
failures = comm.gather(failures, root=0)
if rank == 0:
    failures = [f for fs in failures for f in fs]
    print("\n".join(failures) if failures else "session frames equal the single-process renders")
    print("redone:", " ".join(sorted(redid)))
    sys.exit(1 if failures else 0)
