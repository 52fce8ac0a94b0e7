"""Blocks in place against redistribution (issue 37). Run under mpirun -np 4:

    mpirun -np 4 /usr/bin/python3 bench/blocks_bench.py --n 256 --frames 7 --size 512x512

Per frame and per mode, interleaved (each round runs every mode once, in turn), the wall time of
one scrim.render call on rank 0 between barriers, and the field bytes that crossed ranks:

  redistribute   scrim.render(piece, comm=...): each rank's z slab, moved to scrim's k-d bricks
  disk           scrim.render(FILE, comm=...): every rank reads its own k-d brick from a raw file
  blocks-slab    scrim.render(blocks=[slab], comm=...): the z slab rendered where it lies
  blocks-64      64 blocks of (n/4)³, the 16 of each z slab on its rank
  blocks-64-rr   64 blocks dealt as a checkerboard, (i + j + k) mod P (not contiguous: 12 passes,
                 which go in one round of direct send over the blocks, fragments="auto")
  blocks-64-rr-passes   the same, pass by pass (fragments="passes")
  blocks-64-2    blocks-64 with one corner block moved to rank 0: two passes (fragments="passes")
  blocks-64-2-direct    the same in one round of direct send (fragments="direct-send", what auto does)

Prints the medians as a Markdown table on rank 0; for the blocks modes also the slowest rank's
compose_fragments time (report["composite_s"]).
"""
import argparse
import os
import statistics
import tempfile
import time

import numpy as np
from mpi4py import MPI

import scrim

parser = argparse.ArgumentParser()
parser.add_argument("--n", type=int, default=256)
parser.add_argument("--frames", type=int, default=7)
parser.add_argument("--size", default="512x512")
parser.add_argument("--compositor", default="radix-k")
args = parser.parse_args()

comm = MPI.COMM_WORLD
rank, P = comm.Get_rank(), comm.Get_size()
n = args.n
z, y, x = np.ogrid[0:n, 0:n, 0:n]
field = (np.sin(x / 11.0) * np.cos(y / 9.0) + np.sin(z / 13.0) * 0.5).astype(np.float32)
w, h = (int(v) for v in args.size.split("x"))
options = dict(size=(w, h), tf="Cool to Warm", azimuth=30, elevation=20, compositor=args.compositor)

cuts = [n * r // P for r in range(P + 1)]
slab = scrim.Volume(field[cuts[rank]:cuts[rank + 1]], offset=(cuts[rank], 0, 0), shape=field.shape)
q = n // 4
cubes = [(k, j, i) for k in range(4) for j in range(4) for i in range(4)]


def cube(k, j, i):
    return scrim.Volume(field[k * q:(k + 1) * q, j * q:(j + 1) * q, i * q:(i + 1) * q], offset=(k * q, j * q, i * q),
                        shape=field.shape)


grouped = [cube(*c) for c in cubes if c[0] * P // 4 == rank]
dealt = [cube(*c) for c in cubes if sum(c) % P == rank]  # a checkerboard: no plane separates the ranks
two_runs = [cube(*c) for c in cubes if (0 if c == (3, 3, 3) else c[0] * P // 4) == rank]  # rank 0 twice in the order

path = None
if rank == 0:
    fd, path = tempfile.mkstemp(suffix=".raw", prefix="scrim-blocks-")
    os.close(fd)
    field.tofile(path)
path = comm.bcast(path, root=0)
disk_options = dict(options, dims=f"{n},{n},{n}", type="float32")


def kd_redistribution_bytes():
    # What ScatteredVolume moves to each rank: its k-d brick's region (brick + one voxel layer)
    # less what its own slab holds (four ranks: x split at n/2, then y at n/2).
    half = round((n - 1) * 2 / 4)
    total = 0
    for r in range(P):
        xr = (0, half + 1) if r < 2 else (half, n)
        yr = (0, half + 1) if r % 2 == 0 else (half, n)
        region = (xr[1] - xr[0]) * (yr[1] - yr[0]) * n
        own = (xr[1] - xr[0]) * (yr[1] - yr[0]) * (cuts[r + 1] - cuts[r])
        total += 4 * (region - own)
    return total


modes = {
    "redistribute": lambda rep: scrim.render(slab, comm=comm, **options),
    "disk": lambda rep: scrim.render(path, comm=comm, **disk_options),
    "blocks-slab": lambda rep: scrim.render(blocks=[slab], comm=comm, report=rep, **options),
    "blocks-64": lambda rep: scrim.render(blocks=grouped, comm=comm, report=rep, **options),
    "blocks-64-rr": lambda rep: scrim.render(blocks=dealt, comm=comm, report=rep, **options),
    "blocks-64-rr-passes": lambda rep: scrim.render(blocks=dealt, comm=comm, report=rep, fragments="passes", **options),
    "blocks-64-2": lambda rep: scrim.render(blocks=two_runs, comm=comm, report=rep, fragments="passes", **options),
    "blocks-64-2-direct": lambda rep: scrim.render(blocks=two_runs, comm=comm, report=rep, fragments="direct-send",
                                                   **options),
}
times = {m: [] for m in modes}
moved = {m: 0 for m in modes}
passes = {m: "" for m in modes}
composite = {m: [] for m in modes}  # blocks modes: the slowest rank's compose_fragments seconds
for frame in range(args.frames + 1):
    for name, run in modes.items():
        rep = {}
        comm.Barrier()
        t0 = time.perf_counter()
        run(rep)
        comm.Barrier()
        t = time.perf_counter() - t0
        if frame > 0:  # the first round warms caches and pools
            times[name].append(t)
        if rep and frame > 0:
            composite[name].append(comm.allreduce(rep["composite_s"], op=MPI.MAX))
        if rep:
            moved[name] = comm.allreduce(rep["ghost_bytes_sent"])
            passes[name] = str(comm.allreduce(rep["passes"], op=MPI.MAX)) + (" (direct send)" if rep["direct_send"] else "")
moved["redistribute"] = kd_redistribution_bytes()
if rank == 0:
    os.unlink(path)
    # Ratios within each round (the modes of one round ran back to back), then their median:
    # steadier than a ratio of medians on a machine whose load drifts.
    def ratio(name, base):
        return statistics.median(a / b for a, b in zip(times[name], times[base]))

    print("| mode | frame, median (ms) | frames (ms) | / redistribute | / disk | field bytes moved per frame | passes "
          "| compositing, median (ms) |")
    print("|---|---|---|---|---|---|---|---|")
    for name in modes:
        ms = [1000 * t for t in times[name]]
        comp = f"{1000 * statistics.median(composite[name]):.1f}" if composite[name] else ""
        print(f"| {name} | {statistics.median(ms):.1f} | {', '.join(f'{v:.0f}' for v in ms)} | "
              f"{ratio(name, 'redistribute'):.2f} | {ratio(name, 'disk'):.2f} | {moved[name]:,} | {passes[name]} | {comp} |")
