#!/usr/bin/env python3
"""A/B of IceT's compositing through IceT's interface: bench/icet_api_bench on ParaView's IceT
and on scrim's drop-in, alternated run by run (a shared machine's slow spells fall on both).

    bench/icet_api_ab.py [--ranks 2,4,8] [--sizes 1024,2048] [--mode blend|z] [--frames 10]
                         [--repeats 5] [--compositors auto,tod-tree,radix-k]

Prints, per configuration, the median over runs of each run's median COMPOSITE (display rank,
ms) and scrim's time over IceT's, into a new bench/results/<date>_icet-api-ab/ (output.txt, with
its manifest.md) or --out DIR.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "bench"))
import run_folder  # noqa: E402


def once(binary, libs, ranks, size, mode, frames, compositor):
    while os.path.exists("/work/QUIET"):  # someone else is timing something: wait
        time.sleep(30)
    env = dict(os.environ, LD_LIBRARY_PATH=libs, OMP_NUM_THREADS="1", OMPI_ALLOW_RUN_AS_ROOT="1",
               OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    if compositor:
        env["SCRIM_ICET_COMPOSITOR"] = compositor
    cmd = ["mpirun", "--oversubscribe", "--bind-to", "none", "-np", str(ranks), binary, "--size", str(size),
           "--frames", str(frames), "--mode", mode]
    out = subprocess.run(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=900,
                         stdin=subprocess.DEVNULL).stdout
    line = [l for l in out.splitlines() if l.startswith("{")]
    if not line:
        sys.exit(f"icet_api_bench failed:\n{out[-2000:]}")
    return json.loads(line[-1])["composite_display_ms"]


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--ranks", default="2,4,8")
    p.add_argument("--sizes", default="1024,2048")
    p.add_argument("--mode", default="blend")
    p.add_argument("--frames", type=int, default=10)
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--compositors", default="auto")
    p.add_argument("--binary", default=os.path.join(ROOT, "build", "bin", "icet_api_bench"))
    p.add_argument("--icet", default=os.path.join(ROOT, ".deps", "icet", "lib"))
    p.add_argument("--ours", default=os.path.join(ROOT, "build", "icet-dropin"))
    run_folder.add_options(p, "icet-api-ab")
    a = p.parse_args()
    folder = run_folder.RunFolder("icet-api-ab", a.out, a.force)
    folder.tee("output.txt", "what the script printed: one row a size and rank count, IceT's and each scrim "
                             "compositor's median COMPOSITE on the display rank (ms) and scrim / IceT")
    print(f"mode {a.mode}; frames {a.frames} × repeats {a.repeats}")
    compositors = a.compositors.split(",")
    print(f"{'size':>5} {'ranks':>5} {'IceT ms':>9} " + " ".join(f"{c + ' ms':>14} {'ratio':>6}" for c in compositors))
    for size in [int(s) for s in a.sizes.split(",")]:
        for ranks in [int(r) for r in a.ranks.split(",")]:
            icet, ours = [], {c: [] for c in compositors}
            for _ in range(a.repeats):
                icet.append(once(a.binary, a.icet, ranks, size, a.mode, a.frames, None))
                for c in compositors:
                    ours[c].append(once(a.binary, a.ours, ranks, size, a.mode, a.frames, c))
            base = statistics.median(icet)
            row = f"{size:5} {ranks:5} {base:9.2f} "
            row += " ".join(f"{statistics.median(ours[c]):14.2f} {statistics.median(ours[c]) / base:6.2f}" for c in compositors)
            print(row, flush=True)


if __name__ == "__main__":
    main()
