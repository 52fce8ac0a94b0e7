#!/usr/bin/python3
"""Is scrim's IceT adapter IceT at its best? composite-bench's icet:STRATEGY against the bare
icetCompositeImage loop (bench/icet_bare.cpp) on the same partial images (a composite-bench --dump),
alternated round by round; the medians of the rounds' medians, their ratio, and whether the two
final images are the same bits.

    bench/icet_check.py --dump DIR --ranks 4 [--strategies direct,sequential-automatic] [--rounds 5] [--frames 10]

Exits non-zero when the images differ, or with --max-ratio R when the adapter's median exceeds R ×
the bare loop's + --slack-ms (the benchmark asks for R = 1.1).
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def mpirun(ranks, args):
    env = dict(os.environ, OMP_NUM_THREADS=os.environ.get("OMP_NUM_THREADS", "1"), OMPI_ALLOW_RUN_AS_ROOT="1",
               OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    cmd = ["mpirun", "--oversubscribe", "-np", str(ranks)] + args
    r = subprocess.run(cmd, capture_output=True, text=True, env=env, stdin=subprocess.DEVNULL, timeout=600)
    if r.returncode != 0:
        sys.exit(f"icet_check: {' '.join(cmd)} failed:\n{r.stdout}\n{r.stderr}")
    return r.stdout


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dump", required=True, help="a composite-bench --dump DIR")
    ap.add_argument("--ranks", type=int, required=True)
    ap.add_argument("--strategies", default="direct,sequential-automatic")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--frames", type=int, default=10)
    ap.add_argument("--background", default="0,0,0,0")
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--max-ratio", type=float, help="fail when adapter / bare exceeds this (plus --slack-ms)")
    ap.add_argument("--slack-ms", type=float, default=0.0)
    args = ap.parse_args()
    scrim = os.path.join(args.build, "bin", "scrim")
    bare = os.path.join(args.build, "bin", "icet_bare")
    failed = False
    with tempfile.TemporaryDirectory() as tmp:
        for strategy in args.strategies.split(","):
            bare_medians, adapter_medians = [], []
            bare_out = os.path.join(tmp, f"bare_{strategy}.npy")
            adapter_dir = os.path.join(tmp, f"adapter_{strategy}")
            os.makedirs(adapter_dir, exist_ok=True)
            for _ in range(args.rounds):
                b = json.loads(mpirun(args.ranks, [bare, "--dump", args.dump, "--strategy", strategy, "--frames",
                                                   str(args.frames), "--background", args.background, "--out", bare_out]))
                bare_medians.append(b["median_s"])
                json_out = os.path.join(tmp, "adapter.json")
                mpirun(args.ranks, [scrim, "composite-bench", "--source", f"dump:{args.dump}", "--compositors",
                                    f"icet:{strategy}", "--frames", str(args.frames), "--background", args.background,
                                    "--json", json_out, "--dump", adapter_dir])
                with open(json_out) as f:
                    adapter_medians.append(json.load(f)[0]["median_s"])
            a, bm = statistics.median(adapter_medians), statistics.median(bare_medians)
            difference = float(np.abs(np.load(bare_out) - np.load(os.path.join(adapter_dir, f"final_icet:{strategy}.npy"))).max())
            print(f"icet:{strategy:24s} adapter {1e3 * a:8.3f} ms  bare {1e3 * bm:8.3f} ms  adapter/bare {a / bm:5.3f}  "
                  f"image difference {difference:g}  (medians of {args.rounds} rounds of {args.frames} frames)", flush=True)
            if difference != 0:
                print(f"icet_check: icet:{strategy} gives another image than IceT alone", file=sys.stderr)
                failed = True
            if args.max_ratio and a > args.max_ratio * bm + 1e-3 * args.slack_ms:
                print(f"icet_check: icet:{strategy} takes {a / bm:.3f}× the bare loop, more than {args.max_ratio}", file=sys.stderr)
                failed = True
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
