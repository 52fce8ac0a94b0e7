"""Soak benchmark: many frames of a distributed render in one long-running job, as an in-situ
visualisation runs inside a simulation — the camera orbits, each rank hands over its piece of the
field every frame, every frame is composited. Memory (max RSS per rank), open file descriptors
and threads per rank, and frame times are sampled along the way; at the end the script reports
whether they stayed flat.

    OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1 \\
    mpirun --oversubscribe --bind-to none -np 4 /usr/bin/python3 bench/soak.py \\
        --frames 1000 --compositor tod-tree --json soak.json

Flat means: the RSS of every rank over the last 80 % of the frames grows by less than --rss-slack
MiB (default 8) from its value at 20 %, descriptors and threads do not grow at all, and the median
frame time of the last tenth is within 1.5x of the second tenth's. Exit status 1 otherwise.

Results (rank 0): the verdict it prints and every sample (soak.json) go into a new
bench/results/<date>_soak/ with its manifest.md, or into --out DIR; --json FILE too.
"""
import argparse
import json
import os
import resource
import sys
import time
from pathlib import Path

import numpy as np
from mpi4py import MPI

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "build" / "python"))
sys.path.insert(0, str(Path(__file__).resolve().parent))
import run_folder  # noqa: E402
import scrim  # noqa: E402


def rss_mib():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return 0.0


def count(path):
    return len(os.listdir(path))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--frames", type=int, default=1000)
    ap.add_argument("--size", default="256x256")
    ap.add_argument("--compositor", default="tod-tree")
    ap.add_argument("--shape", default="96,96,128", help="the field's shape z,y,x")
    ap.add_argument("--rss-slack", type=float, default=8.0, help="MiB of RSS growth allowed after warm-up")
    ap.add_argument("--json", help="write every sample and the verdict here (rank 0)")
    run_folder.add_options(ap, "soak")
    args = ap.parse_args()

    comm = MPI.COMM_WORLD
    rank, size = comm.Get_rank(), comm.Get_size()
    # Rank 0 makes the results folder; if it cannot, every rank stops.
    folder, refused = None, None
    if rank == 0:
        try:
            run_folder.refuse_tracked(args.json, args.force)
            folder = run_folder.RunFolder("soak", args.out, args.force)
            folder.tee("output.txt", "what rank 0 printed: the verdict")
        except SystemExit as e:
            refused = str(e.code)
    refused = comm.bcast(refused, root=0)
    if refused:
        if rank == 0:
            print(refused, file=sys.stderr)
        return 2
    shape = tuple(int(v) for v in args.shape.split(","))
    z0, z1 = shape[0] * rank // size, shape[0] * (rank + 1) // size
    z, y, x = np.mgrid[z0:z1, 0:shape[1], 0:shape[2]].astype(np.float32)
    r = np.sqrt((x - shape[2] / 2) ** 2 + (y - shape[1] / 2) ** 2 + (z - shape[0] / 2) ** 2)

    samples = []
    every = max(1, args.frames // 50)
    for i in range(args.frames):
        # The "simulation" advances: a travelling wave, recomputed in place each frame.
        slab = np.cos(r / 4 - 0.05 * i) * np.exp(-r / 40)
        piece = scrim.Volume(slab.astype(np.float32), offset=(z0, 0, 0), shape=shape)
        comm.Barrier()
        t = time.perf_counter()
        image = scrim.render(piece, comm=comm, compositor=args.compositor, size=args.size, azimuth=0.36 * i,
                             elevation=20, tf="Viridis (matplotlib)", opacity="0,0, 0.6,0, 1,0.7")
        seconds = comm.allreduce(time.perf_counter() - t, op=MPI.MAX)
        if rank == 0 and (image is None or image.shape[2] != 4):
            raise SystemExit("soak: rank 0 got no image")
        if i % every == 0 or i == args.frames - 1:
            mine = {"rss_mib": rss_mib(), "maxrss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
                    "fds": count("/proc/self/fd"), "threads": count("/proc/self/task")}
            everyone = comm.gather(mine, root=0)
            if rank == 0:
                samples.append({"frame": i, "seconds": seconds, "ranks": everyone})
        elif rank == 0:
            samples.append({"frame": i, "seconds": seconds})

    if rank != 0:
        return 0
    times = np.array([s["seconds"] for s in samples])
    tenth = max(1, len(times) // 10)
    early, late = float(np.median(times[tenth:2 * tenth])), float(np.median(times[-tenth:]))
    probes = [s for s in samples if "ranks" in s]
    warm = probes[len(probes) // 5]
    last = probes[-1]
    growth = [last["ranks"][q]["rss_mib"] - warm["ranks"][q]["rss_mib"] for q in range(size)]
    fds = [last["ranks"][q]["fds"] - warm["ranks"][q]["fds"] for q in range(size)]
    threads = [last["ranks"][q]["threads"] - warm["ranks"][q]["threads"] for q in range(size)]
    flat = max(growth) < args.rss_slack and max(fds) <= 0 and max(threads) <= 0 and late <= 1.5 * early
    verdict = {
        "frames": args.frames, "ranks": size, "compositor": args.compositor, "size": args.size, "shape": shape,
        "frame_s_median": float(np.median(times)), "frame_s_second_tenth": early, "frame_s_last_tenth": late,
        "rss_mib_at_warmup": [warm["ranks"][q]["rss_mib"] for q in range(size)],
        "rss_mib_at_end": [last["ranks"][q]["rss_mib"] for q in range(size)],
        "maxrss_mib_at_end": [last["ranks"][q]["maxrss_mib"] for q in range(size)],
        "rss_growth_mib": growth, "fd_growth": fds, "thread_growth": threads, "flat": flat,
    }
    print(json.dumps(verdict, indent=1))
    record = json.dumps({"verdict": verdict, "samples": samples}, indent=1)
    for path in [folder.file("soak.json", "the verdict and every sample (frame time; RSS, descriptors and threads of "
                                          "every rank every --frames/50 frames)")] + ([args.json] if args.json else []):
        Path(path).write_text(record)
    return 0 if flat else 1


if __name__ == "__main__":
    sys.exit(main())
