#!/usr/bin/env python3
"""Brick loading, HDF5 against raw: how long each rank takes to load its k-d brick of a 512³
float32 volume stored as a raw file, as a contiguous HDF5 dataset and as an HDF5 dataset in
64³ chunks (uncompressed), for P = 1, 2, 4 ranks.

  OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 \\
  /usr/bin/python3 bench/brick_load_bench.py [--scrim build/bin/scrim] [--dir /dev/shm/scrim-brick-bench]
      [--n 512] [--ranks 1,2,4] [--runs 5] [--json out.json] [--keep]

Each run is `mpirun -np P scrim render VOLUME --size 32x32 --threads 1 --timings t.json` (with
OMP_NUM_THREADS=1, --oversubscribe --bind-to none); the figure is each rank's `load_s` from the
timings JSON: from the rank's read_region of its brick plus ghost layer (one voxel) to the end
of the value-range scan over it (src/app/render_session.cpp), the same work for every format.
The 32×32 image keeps the rest of the run short. The formats alternate run by run; a table
entry is the median over the runs of the slowest rank's load_s, and of the median rank's. The
files are written once (to tmpfs by default) and one untimed run per format precedes the
timed ones, so every read comes from memory (the page cache): caches cannot be dropped here,
and this measures the readers' own cost, not a disk's.

Results: what it prints and the per-run figures (runs.json) go into a new
bench/results/<date>_brick-load/ with its manifest.md, or into --out DIR; --json FILE too.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import run_folder  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))


def env():
    e = dict(os.environ)
    e.update({"OMP_NUM_THREADS": "1", "OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1"})
    return e


def check_scrim(scrim, work):
    """Exits unless `scrim` exists and reads .h5 files."""
    if not os.access(scrim, os.X_OK):
        sys.exit(f"{scrim} does not exist or is not executable; build it, or give another with --scrim PATH")
    probe = os.path.join(work, "probe.h5")
    with h5py.File(probe, "w") as f:
        f["v"] = np.arange(24, dtype="f4").reshape(2, 3, 4)
    r = subprocess.run([scrim, "info", probe], capture_output=True, text=True, env=env())
    if r.returncode != 0 or "(hdf5)" not in r.stdout:
        sys.exit(f"{scrim} does not read HDF5:\n{r.stdout}{r.stderr}\n"
                 "give a scrim built with the HDF5 reader with --scrim PATH (e.g. build-h5/bin/scrim)")


def write_volumes(d, n):
    """The raw file and the two HDF5 files, written once, slab by slab (z = slowest)."""
    raw, h5c, h5k = (os.path.join(d, name) for name in ("vol.raw", "contiguous.h5", "chunked64.h5"))
    if all(os.path.exists(p) for p in (raw, h5c, h5k)):
        return raw, h5c, h5k
    y, x = np.mgrid[0:n, 0:n].astype(np.float32)
    c = (n - 1) / 2
    with open(raw, "wb") as fr, h5py.File(h5c, "w") as fc, h5py.File(h5k, "w") as fk:
        dc = fc.create_dataset("volume", (n, n, n), "<f4")
        dk = fk.create_dataset("volume", (n, n, n), "<f4", chunks=(64, 64, 64))
        step = 64
        for z0 in range(0, n, step):
            z = np.arange(z0, min(n, z0 + step), dtype=np.float32)[:, None, None]
            slab = np.sqrt((x - c) ** 2 + (y - c) ** 2 + (z - c) ** 2).astype("<f4")  # distance to the centre
            slab.tofile(fr)
            dc[z0:z0 + len(slab)] = slab
            dk[z0:z0 + len(slab)] = slab
    return raw, h5c, h5k


def run_once(scrim, p, volume_args, work):
    timings = os.path.join(work, "t.json")
    out = os.path.join(work, "out.png")
    cmd = ["mpirun", "--oversubscribe", "--bind-to", "none", "-np", str(p), scrim, "render"] + volume_args + [
        "--size", "32x32", "--threads", "1", "-o", out, "--timings", timings]
    r = subprocess.run(cmd, capture_output=True, text=True, env=env(), timeout=600)
    if r.returncode != 0:
        sys.exit(f"failed: {' '.join(cmd)}\n{r.stdout}{r.stderr}")
    with open(timings) as f:
        t = json.load(f)
    return [rank["load_s"] for rank in t["per_rank"]], [rank["voxels_loaded"] for rank in t["per_rank"]]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scrim", default=os.path.join(HERE, "..", "build", "bin", "scrim"))
    ap.add_argument("--dir", default="/dev/shm/scrim-brick-bench", help="where the volumes are written (kept between runs of the script)")
    ap.add_argument("--n", type=int, default=512)
    ap.add_argument("--ranks", default="1,2,4")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--json", help="write the raw per-run figures here")
    ap.add_argument("--keep", action="store_true", help="keep the volumes in --dir afterwards")
    run_folder.add_options(ap, "brick-load")
    a = ap.parse_args()
    run_folder.refuse_tracked(a.json, a.force)
    folder = run_folder.RunFolder("brick-load", a.out, a.force)
    folder.tee("output.txt", "what the script printed: the table of load_s per format and P (slowest rank, median rank, "
                             "every rank)")
    scrim = os.path.abspath(a.scrim)
    os.makedirs(a.dir, exist_ok=True)
    with tempfile.TemporaryDirectory() as work:
        check_scrim(scrim, work)
        raw, h5c, h5k = write_volumes(a.dir, a.n)
        n = a.n
        formats = {
            "raw": [raw, "--dims", f"{n},{n},{n}", "--type", "float32"],
            "hdf5 contiguous": [h5c + ":/volume"],
            "hdf5 chunked 64³": [h5k + ":/volume"],
        }
        results = {}
        for p in (int(s) for s in a.ranks.split(",")):
            for name, args in formats.items():  # warm-up: page cache, first-touch costs
                run_once(scrim, p, args, work)
            for _ in range(a.runs):
                for name, args in formats.items():
                    load, voxels = run_once(scrim, p, args, work)
                    results.setdefault((name, p), []).append({"load_s": load, "voxels": voxels})
        print(f"scrim: {scrim}\nvolumes: {a.dir} ({n}³ float32, {n ** 3 * 4 / 2 ** 20:.0f} MiB each)\n")
        print("| format | P | slowest rank load_s | median rank load_s | per-rank load_s (median over runs) | MiB/s per rank (slowest) |")
        print("|---|---|---|---|---|---|")
        for (name, p), runs in results.items():
            slowest = statistics.median(max(r["load_s"]) for r in runs)
            median_rank = statistics.median(statistics.median(r["load_s"]) for r in runs)
            per_rank = [statistics.median(r["load_s"][k] for r in runs) for k in range(p)]
            voxels = runs[0]["voxels"]
            mib = [v * 4 / 2 ** 20 for v in voxels]
            rate = min(m / t for m, t in zip(mib, per_rank) if t > 0)
            print(f"| {name} | {p} | {slowest:.3f} | {median_rank:.3f} | {', '.join(f'{t:.3f}' for t in per_rank)} | {rate:.0f} |")
        for path in [folder.file("runs.json", "every run's load_s and voxels per rank, by format and P")] + \
                ([a.json] if a.json else []):
            with open(path, "w") as f:
                json.dump([{"format": k[0], "ranks": k[1], "runs": v} for k, v in results.items()], f, indent=1)
    if not a.keep:
        for p in (raw, h5c, h5k):
            os.remove(p)


if __name__ == "__main__":
    main()
