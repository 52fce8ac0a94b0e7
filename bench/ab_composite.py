#!/usr/bin/python3
"""Two composite-bench configurations of one compositor, alternated run by run (for options that
cannot differ within one run: --tod-dense, --trace, --scheduler): prints each side's median of
the per-run medians and the median of the ratios B / A of adjacent runs.

  /usr/bin/python3 bench/ab_composite.py --ranks 4 --compositor tod-tree --runs 5 \\
      --common "--size 2048x2048 --source brick --frames 10" --a "" --b "--tod-dense"

What it prints goes into a new bench/results/<date>_ab-composite/ (output.txt, with its
manifest.md), or into --out DIR.
"""
import argparse
import json
import os
import shlex
import statistics
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import run_folder  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCRIM = os.path.join(ROOT, "build", "bin", "scrim")


def once(ranks, compositor, args):
    with tempfile.NamedTemporaryFile(suffix=".json") as out, tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, OMP_NUM_THREADS="1", OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
        args = [a.replace("{tmp}", tmp) for a in args]
        cmd = ["mpirun", "--oversubscribe", "--bind-to", "none", "-np", str(ranks), SCRIM, "composite-bench",
               "--compositors", compositor, "--json", out.name] + args
        subprocess.run(cmd, check=True, env=env, stdout=subprocess.DEVNULL)
        row = json.load(open(out.name))[0]
        return row["median_s"], row["bytes_sent_max"]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ranks", type=int, default=4)
    ap.add_argument("--compositor", default="tod-tree")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--common", default="")
    ap.add_argument("--a", default="")
    ap.add_argument("--b", default="")
    run_folder.add_options(ap, "ab-composite")
    args = ap.parse_args()
    folder = run_folder.RunFolder("ab-composite", args.out, args.force)
    folder.tee("output.txt", "what the script printed: each side's median of the run medians, its runs, and B / A")
    common = shlex.split(args.common)
    a_times, b_times, ratios = [], [], []
    for _ in range(args.runs):
        a, a_bytes = once(args.ranks, args.compositor, common + shlex.split(args.a))
        b, b_bytes = once(args.ranks, args.compositor, common + shlex.split(args.b))
        a_times.append(a)
        b_times.append(b)
        ratios.append(b / a)
    print(f"A [{args.a}]: median {1e3 * statistics.median(a_times):.2f} ms, sent max {a_bytes / 1e6:.2f} MB; "
          f"runs {' '.join(f'{1e3 * t:.1f}' for t in a_times)}")
    print(f"B [{args.b}]: median {1e3 * statistics.median(b_times):.2f} ms, sent max {b_bytes / 1e6:.2f} MB; "
          f"runs {' '.join(f'{1e3 * t:.1f}' for t in b_times)}")
    print(f"B / A: median {statistics.median(ratios):.3f} (runs {' '.join(f'{r:.2f}' for r in ratios)})")


if __name__ == "__main__":
    sys.exit(main())
