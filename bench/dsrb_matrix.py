#!/usr/bin/python3
"""DSRB against TOD-Tree, radix-k and IceT's best strategy under rendering imbalance, in the
same runs: for each rank count and render-delay model, `composite-bench` times dsrb, dsrb-tod,
tod-tree, radix-k and every ordered IceT strategy on the same partial images (the last rank, the
dedicated scheduler, holds none), then dsrb with its scheduler colocated next to tod-tree again
(other options, so another run). The time is ch. 6's compositing time: from the moment the
slowest rank finished rendering to the final image on the display rank.

  /usr/bin/python3 bench/dsrb_matrix.py [--ranks 4,8] [--size 2048] [--frames 10] [--repeats 3]
      [--delays none,skewed:0.25,40,uniform:0,40] [--render synthetic:combustion] [--json out.json]

Ratios are taken within each run (dsrb / tod-tree), then their median over the repeats.
Results: what it prints and every case (cases.json) go into a new bench/results/<date>_dsrb-matrix/
with its manifest.md, or into --out DIR; --json FILE writes the cases there too.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import run_folder  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCRIM = os.path.join(ROOT, "build", "bin", "scrim")



def run(ranks, size, source, delay, frames, compositors, extra, seed):
    with tempfile.NamedTemporaryFile(suffix=".json") as out:
        env = dict(os.environ, OMP_NUM_THREADS="1", OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
        cmd = ["mpirun", "--oversubscribe", "--bind-to", "none", "-np", str(ranks), SCRIM, "composite-bench",
               "--size", f"{size}x{size}", "--source", source, "--frames", str(frames), "--render-delay", delay,
               "--delay-seed", str(seed), "--compositors", ",".join(compositors), "--json", out.name] + extra
        subprocess.run(cmd, check=True, env=env, stdout=subprocess.DEVNULL)
        return {row["compositor"]: row for row in json.load(open(out.name))}


def available_icet():
    """Every ordered IceT strategy this build has (IceT gets its best, as everywhere)."""
    out = subprocess.run([SCRIM, "render", "--list-compositors"], capture_output=True, text=True).stdout
    return [line.split()[0] for line in out.splitlines() if line.startswith("icet:") and "unordered" not in line]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ranks", default="4,8")
    ap.add_argument("--size", type=int, default=2048)
    ap.add_argument("--frames", type=int, default=10)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--delays", default="none;skewed:0.25,40;uniform:0,40", help="';'-separated render-delay models")
    ap.add_argument("--render", default="synthetic:combustion", help="volume rendered for the measured-imbalance case")
    ap.add_argument("--json")
    run_folder.add_options(ap, "dsrb-matrix")
    args = ap.parse_args()
    run_folder.refuse_tracked(args.json, args.force)
    folder = run_folder.RunFolder("dsrb-matrix", args.out, args.force)
    folder.tee("output.txt", "what the script printed: one line per rank count and delay model with every compositor's "
                             "median and the ratios to TOD-Tree")
    icet = available_icet()
    cases = [("brick", d) for d in args.delays.split(";") if d]  # --delays "" runs only the render case
    if args.render:
        cases.append((f"render:{args.render}", "measured"))
    results = []
    for ranks in map(int, args.ranks.split(",")):
        for source, delay in cases:
            main_runs, colocated_runs = [], []
            for rep in range(args.repeats):
                main_runs.append(run(ranks, args.size, source, delay, args.frames,
                                     ["dsrb", "dsrb-tod", "tod-tree", "radix-k"] + icet, [], rep + 1))
                colocated_runs.append(run(ranks, args.size, source, delay, args.frames, ["dsrb", "tod-tree"],
                                          ["--scheduler", "colocated"], rep + 1))
            med = lambda rs, n: statistics.median(r[n]["median_s"] for r in rs)
            best_icet = min(icet, key=lambda n: med(main_runs, n)) if icet else None
            ratio = lambda rs, a, b: statistics.median(r[a]["median_s"] / r[b]["median_s"] for r in rs)
            case = {"ranks": ranks, "size": args.size, "source": source, "delay": delay,
                    "dsrb_ms": 1e3 * med(main_runs, "dsrb"), "dsrb_tod_ms": 1e3 * med(main_runs, "dsrb-tod"),
                    "tod_tree_ms": 1e3 * med(main_runs, "tod-tree"), "radix_k_ms": 1e3 * med(main_runs, "radix-k"),
                    "best_icet": best_icet, "best_icet_ms": 1e3 * med(main_runs, best_icet) if best_icet else None,
                    "dsrb_over_tod": ratio(main_runs, "dsrb", "tod-tree"),
                    "dsrb_tod_over_tod": ratio(main_runs, "dsrb-tod", "tod-tree"),
                    "colocated_dsrb_ms": 1e3 * med(colocated_runs, "dsrb"),
                    "colocated_tod_tree_ms": 1e3 * med(colocated_runs, "tod-tree"),
                    "colocated_over_tod": ratio(colocated_runs, "dsrb", "tod-tree"),
                    "frame_ms": {n: 1e3 * statistics.median(r[n]["frame_median_s"] for r in main_runs)
                                 for n in ["dsrb", "dsrb-tod", "tod-tree", "radix-k"]},
                    "bytes_sent_max": {n: main_runs[0][n]["bytes_sent_max"] for n in ["dsrb", "dsrb-tod", "tod-tree"]},
                    "scheduler": main_runs[0]["dsrb"].get("figures", {})}
            results.append(case)
            print(f"P={ranks} {source} delay {delay}: dsrb {case['dsrb_ms']:.1f} dsrb-tod {case['dsrb_tod_ms']:.1f} "
                  f"tod-tree {case['tod_tree_ms']:.1f} radix-k {case['radix_k_ms']:.1f} "
                  f"{best_icet} {case['best_icet_ms']:.1f} ms; dsrb/tod {case['dsrb_over_tod']:.2f}, "
                  f"dsrb-tod/tod {case['dsrb_tod_over_tod']:.2f}; colocated dsrb {case['colocated_dsrb_ms']:.1f} / "
                  f"tod {case['colocated_tod_tree_ms']:.1f} = {case['colocated_over_tod']:.2f}", flush=True)
    for path in [folder.file("cases.json", "every case: medians of dsrb, dsrb-tod, tod-tree, radix-k and IceT's best "
                                           "(dedicated and colocated scheduler), ratios, frame times, bytes, the scheduler's "
                                           "figures")] + ([args.json] if args.json else []):
        with open(path, "w") as f:
            json.dump(results, f, indent=2)


if __name__ == "__main__":
    sys.exit(main())
