#!/usr/bin/env python3
"""The time-series movie benchmark (BENCHMARKS.md, "Time series"): `scrim render SERIES --times
0:N-1` at 512², on one rank (OpenMP on every core) and on four (one thread each), with the next
step's brick read ahead (--prefetch 1) and without (--prefetch 0), runs interleaved A/B; prints
each run's frames per second, read and wait seconds (scrim's own summary line) and the medians.

    /usr/bin/python3 bench/time_series_movie.py 'DIR/front_%04d.nrrd' [--steps 100] [--runs 3]
        [--ranks 1,4] [--threads N]

--threads N gives every rank N render threads (default: one rank all cores, several ranks one
each); fewer render threads than cores leaves a core to the background read.
"""
import argparse
import os
import re
import shutil
import statistics
import subprocess
import tempfile

LINE = re.compile(r"(\d+) steps in ([\d.]+) s \(([\d.]+) frames/s\); reading ([\d.]+) s, waited for ([\d.]+) s "
                  r"\((-?\d+)% hidden\); per rank per step \(slowest rank\) ([\d.]+ \w+) read for a brick of ([\d.]+ \w+)")


def run(scrim, series, steps, ranks, prefetch, out, threads=None):
    cmd = [scrim, "render", series, "--times", f"0:{steps - 1}", "--size", "512x512", "--range", "0,1.3", "--tf",
           "Black-Body Radiation", "--prefetch", str(prefetch), "-o", out]
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMP_NUM_THREADS=str(threads or (os.cpu_count() if ranks == 1 else 1)))
    if ranks > 1:
        cmd = ["mpirun", "--oversubscribe", "--bind-to", "none", "-np", str(ranks)] + cmd
    r = subprocess.run(cmd, capture_output=True, text=True, env=env, stdin=subprocess.DEVNULL, timeout=1800)
    shutil.rmtree(out, ignore_errors=True)
    m = LINE.search(r.stdout)
    if r.returncode != 0 or not m:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{r.stdout}\n{r.stderr}")
    return {"seconds": float(m[2]), "fps": float(m[3]), "read": float(m[4]), "wait": float(m[5]), "bytes": m[7], "brick": m[8]}


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("series")
    p.add_argument("--steps", type=int, default=100)
    p.add_argument("--runs", type=int, default=3)
    p.add_argument("--ranks", default="1,4")
    p.add_argument("--scrim", default="build/bin/scrim")
    p.add_argument("--threads", type=int, default=None, help="render threads per rank")
    a = p.parse_args()
    configs = [(ranks, prefetch) for ranks in map(int, a.ranks.split(",")) for prefetch in (1, 0)]
    results = {c: [] for c in configs}
    scratch = tempfile.mkdtemp(prefix="scrim-movie-", dir=os.path.dirname(os.path.abspath(a.series)))
    try:
        for i in range(a.runs):
            for c in configs:  # interleaved: every configuration once per round
                r = run(a.scrim, a.series, a.steps, c[0], c[1], os.path.join(scratch, "frames"), a.threads)
                results[c].append(r)
                print(f"run {i} ranks {c[0]} prefetch {c[1]}: {r}", flush=True)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    print("\nmedians:")
    for ranks in sorted({c[0] for c in configs}):
        on, off = results[(ranks, 1)], results[(ranks, 0)]
        t_on, t_off = statistics.median(r["seconds"] for r in on), statistics.median(r["seconds"] for r in off)
        read, wait = statistics.median(r["read"] for r in on), statistics.median(r["wait"] for r in on)
        read_off = statistics.median(r["read"] for r in off)
        hidden = (t_off - t_on) / read_off if read_off > 0 else 1.0
        print(f"ranks {ranks}: prefetch 1 {a.steps / t_on:.2f} frames/s, prefetch 0 {a.steps / t_off:.2f} frames/s; "
              f"reading {read_off / a.steps:.3f} s/step (slowest rank); waited for {wait:.2f} of {read:.2f} s read "
              f"({100 * (1 - wait / read):.0f}% off the critical path); movie time saved {t_off - t_on:.2f} s = "
              f"{100 * hidden:.0f}% of the reading; {on[0]['bytes']} read per rank per step for a brick of {on[0]['brick']}")


if __name__ == "__main__":
    main()
