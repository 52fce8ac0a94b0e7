"""In situ: every MPI rank of a (toy) simulation holds a slab of the field and hands it to scrim.

    mpirun -np 4 python3 examples/in_situ_mpi4py.py [OUT.png]

Each rank computes only its own z slab, as a simulation would; scrim.render(..., comm=) is
collective, moves to each rank the voxels of its own k-d brick, renders, composites with
TOD-Tree, and returns the image on rank 0."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _python  # noqa: E402  (numpy and mpi4py from Debian's python3; the module from build/python)

_python.ensure(("numpy", "mpi4py"))
import numpy as np  # noqa: E402
from mpi4py import MPI  # noqa: E402

import scrim  # noqa: E402

comm = MPI.COMM_WORLD
out = sys.argv[1] if len(sys.argv) > 1 else "insitu.png"
shape = (96, 96, 128)  # the whole field, (z, y, x)
# This rank's slab of the simulation's own decomposition: z in [z0, z1).
z0, z1 = shape[0] * comm.rank // comm.size, shape[0] * (comm.rank + 1) // comm.size
z, y, x = np.mgrid[z0:z1, 0:shape[1], 0:shape[2]].astype(np.float32)
r = np.sqrt((x - 64) ** 2 + (y - 48) ** 2 + (z - 48) ** 2)
slab = (np.cos(r / 4) * np.exp(-r / 40)).astype(np.float32)

piece = scrim.Volume(slab, offset=(z0, 0, 0), shape=shape)
image = scrim.render(piece, comm=comm, compositor="tod-tree", size=(512, 384), tf="Viridis (matplotlib)",
                     opacity="0,0, 0.62,0, 0.7,0.35, 0.78,0, 0.88,0, 0.92,0.6, 1,0.9", shade=True, azimuth=40,
                     elevation=20, output=out)
if comm.rank == 0:
    print(f"{comm.size} ranks rendered their slabs to {out} ({image.shape[1]}x{image.shape[0]})")
else:
    assert image is None
