#!/usr/bin/python3
"""Every scrim compositor next to every ordered IceT strategy, in the same run, over a matrix of
rank counts, image sizes and partial-image sources; prints a Markdown table of medians and the
ratio of scrim's best to IceT's best per case.

  /usr/bin/python3 bench/composite_matrix.py [--ranks 2,4,8] [--sizes 1024,2048]
      [--sources dense,brick] [--frames 10] [--repeats 1] [--json out.json]

Runs `mpirun --oversubscribe -np P build/bin/scrim composite-bench ...` with one OpenMP thread
per rank (the 2-core machine is oversubscribed: these figures measure CPU work and memory
traffic, not network scaling).
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCRIM = os.path.join(ROOT, "build", "bin", "scrim")


def run_case(ranks, size, source, frames, extra):
    with tempfile.NamedTemporaryFile(suffix=".json") as out:
        env = dict(os.environ, OMP_NUM_THREADS="1", OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
        cmd = ["mpirun", "--oversubscribe", "--bind-to", "none", "-np", str(ranks), SCRIM, "composite-bench",
               "--size", f"{size}x{size}", "--source", source, "--frames", str(frames), "--json", out.name] + extra
        subprocess.run(cmd, check=True, env=env, stdout=subprocess.DEVNULL)
        return json.load(open(out.name))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ranks", default="2,4,8")
    ap.add_argument("--sizes", default="1024,2048")
    ap.add_argument("--sources", default="dense,brick")
    ap.add_argument("--frames", type=int, default=10)
    ap.add_argument("--repeats", type=int, default=1, help="runs per case; medians of the per-run medians")
    ap.add_argument("--compositors", default="all")
    ap.add_argument("--json")
    args = ap.parse_args()
    cases = []
    for source in args.sources.split(","):
        for size in map(int, args.sizes.split(",")):
            for ranks in map(int, args.ranks.split(",")):
                runs = [run_case(ranks, size, source, args.frames, ["--compositors", args.compositors])
                        for _ in range(args.repeats)]
                by_name = {}
                for run in runs:
                    for row in run:
                        by_name.setdefault(row["compositor"], []).append(row)
                rows = {name: {"median_s": statistics.median(r["median_s"] for r in rs),
                               "max_abs_error": max(r["max_abs_error"] for r in rs),
                               "bytes_sent_max": rs[0]["bytes_sent_max"]} for name, rs in by_name.items()}
                ours = {n: r for n, r in rows.items() if not n.startswith("icet:")}
                icet = {n: r for n, r in rows.items() if n.startswith("icet:")}
                best_ours = min(ours, key=lambda n: ours[n]["median_s"])
                best_icet = min(icet, key=lambda n: icet[n]["median_s"]) if icet else None
                # The ratio within each run, then its median: drift between runs cancels.
                ratios = []
                for run in runs:
                    m = {row["compositor"]: row["median_s"] for row in run}
                    o = min(v for k, v in m.items() if not k.startswith("icet:"))
                    i = min((v for k, v in m.items() if k.startswith("icet:")), default=None)
                    if i:
                        ratios.append(o / i)
                case = {"source": source, "size": size, "ranks": ranks, "rows": rows, "best_scrim": best_ours,
                        "best_icet": best_icet, "ratio": statistics.median(ratios) if ratios else None}
                cases.append(case)
                print(f"{source:6s} {size:5d}² P={ranks}: best scrim {best_ours} {1e3 * ours[best_ours]['median_s']:.1f} ms"
                      + (f", best IceT {best_icet} {1e3 * icet[best_icet]['median_s']:.1f} ms, ratio {case['ratio']:.2f}"
                         if best_icet else ""), flush=True)
    if args.json:
        json.dump(cases, open(args.json, "w"), indent=2)


if __name__ == "__main__":
    sys.exit(main())
