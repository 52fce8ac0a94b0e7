"""Run under mpirun (3 ranks): scrim.render(blocks=...) renders each rank's blocks where they lie —
several uneven blocks per rank, interleaved between the ranks so that no rank's blocks are
contiguous, and one rank with none — and the image equals the single-process render of the
whole array. Also a single process with several blocks, and the errors of bad tilings. Exits
non-zero on a mismatch (printing it on rank 0)."""
import numpy as np
from mpi4py import MPI

import scrim

comm = MPI.COMM_WORLD
rank, size = comm.Get_rank(), comm.Get_size()

z, y, x = np.mgrid[0:30, 0:26, 0:34]
field = (np.sin(x / 5.0) * np.cos(y / 4.0) + z / 30.0).astype(np.float32)
options = dict(size=(64, 48), tf="Cool to Warm", azimuth=35, elevation=20, ert_threshold=1)
reference = scrim.render(field, **options) if rank == 0 else None
failures = []

# z slabs of uneven thickness, each cut in two along x at an uneven place; slab i belongs to
# rank i % (size - 1), so the last rank holds none and the others' blocks alternate along z.
zc = [0, 4, 11, 15, 23, 30]
blocks = []
for i in range(len(zc) - 1):
    owner = i % max(1, size - 1)
    for x0, x1 in [(0, 13 + i), (13 + i, 34)]:
        if owner == rank:
            blocks.append(scrim.Volume(field[zc[i]:zc[i + 1], :, x0:x1], offset=(zc[i], 0, x0), shape=field.shape))

# The ghost voxels this rank must receive, counted from the tiling: one layer beyond each block's
# high faces (up to the grid's last sample interval) that another rank's block holds.
owner = np.full(field.shape, -1)
boxes = []
for i in range(len(zc) - 1):
    for x0, x1 in [(0, 13 + i), (13 + i, 34)]:
        owner[zc[i]:zc[i + 1], :, x0:x1] = i % max(1, size - 1)
        boxes.append(((zc[i], 0, x0), (zc[i + 1], field.shape[1], x1), i % max(1, size - 1)))
expected = 0
for lo, hi, r in boxes:
    if r != rank:
        continue
    end = [min(h, n - 1) + 1 for h, n in zip(hi, field.shape)]
    region = owner[lo[0]:end[0], lo[1]:end[1], lo[2]:end[2]]
    expected += int((region != rank).sum())

for name in ["radix-k", "tod-tree", "dsrb", "direct-send"]:
    report = {}
    image = scrim.render(blocks=blocks, comm=comm, compositor=name, report=report, **options)
    if report["ghost_bytes_received"] != 4 * expected:
        failures.append(f"{name}: rank {rank} received {report['ghost_bytes_received']} ghost bytes, "
                        f"expected {4 * expected}")
    if rank == 0:
        err = float(np.abs(image - reference).max())
        if err > 1e-5:
            failures.append(f"{name}: max difference {err:g} from the single-process render")
    elif image is not None:
        failures.append(f"{name}: rank {rank} got an image (only rank 0 should)")

# One process, several blocks.
if rank == 0:
    alone = [scrim.Volume(field[:, :, :20], shape=field.shape), scrim.Volume(field[:, :, 20:], offset=(0, 0, 20),
                                                                             shape=field.shape)]
    err = float(np.abs(scrim.render(blocks=alone, **options) - reference).max())
    if err > 1e-5:
        failures.append(f"one process, two blocks: max difference {err:g}")

# A hole in the tiling: every rank raises, naming the problem.
try:
    scrim.render(blocks=blocks[1:] if rank == 0 else blocks, comm=comm, **options)
    failures.append("blocks with a hole did not raise")
except scrim.Error as e:
    if "cover the whole grid" not in str(e):
        failures.append(f"unexpected message for a hole: {e}")

all_failures = comm.gather(failures, root=0)
if rank == 0:
    flat = [f for fs in all_failures for f in fs]
    if flat:
        print("\n".join(flat))
        raise SystemExit(1)
    print(f"{size} ranks, blocks: ok")
