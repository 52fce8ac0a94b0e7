#!/usr/bin/python3
"""Every scrim compositor next to every ordered IceT strategy, in the same run, over a matrix of
rank counts, image sizes and partial-image sources; prints a Markdown table of medians and the
ratio of scrim's best to IceT's best per case.

  /usr/bin/python3 bench/composite_matrix.py [--ranks 2,4,8] [--sizes 1024,2048]
      [--sources dense,brick] [--frames 10] [--repeats 1] [--json out.json]
      [--focus tod-tree] [--params calibration.json] [--interleave]

--focus NAME also reports NAME's median and its ratio to IceT's best (per run, then the median).
--params FILE (from `scrim calibrate`) is passed to composite-bench, so that TOD-Tree picks r and
k for those α, β, γ, and adds the cost model's prediction (`scrim model`, dense n = W·H) next to
the measured median of tod-tree, direct-send, binary-swap and radix-k.

Runs `mpirun --oversubscribe -np P build/bin/scrim composite-bench ...` with one OpenMP thread
per rank (the 2-core machine is oversubscribed: these figures measure CPU work and memory
traffic, not network scaling).

Results: what it prints and every case's figures (cases.json) go into a new
bench/results/<date>_composite-matrix/ with its manifest.md, or into --out DIR; --json FILE
writes the cases there too.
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


def run_case(ranks, size, source, frames, extra):
    with tempfile.NamedTemporaryFile(suffix=".json") as out:
        env = dict(os.environ, OMP_NUM_THREADS="1", OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
        cmd = ["mpirun", "--oversubscribe", "--bind-to", "none", "-np", str(ranks), SCRIM, "composite-bench",
               "--size", f"{size}x{size}", "--source", source, "--frames", str(frames), "--json", out.name] + extra
        subprocess.run(cmd, check=True, env=env, stdout=subprocess.DEVNULL)
        return json.load(open(out.name))


MODELLED = ["tod-tree", "direct-send", "binary-swap", "radix-k"]


def model(name, ranks, size, params):
    """The cost model's time for `name` with the calibrated α, β, γ and the parameters it picks."""
    cmd = [SCRIM, "model", "--algorithm", name, "--ranks", str(ranks), "--size", f"{size}x{size}", "--params", params,
           "--json"]
    m = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
    # TOD-Tree: the whole rounds the implementation runs, not eq. 4.4's real-valued log_k(p/r).
    return m["integer_rounds"]["total_s"] if name == "tod-tree" else m["total_s"]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ranks", default="2,4,8")
    ap.add_argument("--sizes", default="1024,2048")
    ap.add_argument("--sources", default="dense,brick")
    ap.add_argument("--frames", type=int, default=10)
    ap.add_argument("--repeats", type=int, default=1, help="runs per case; medians of the per-run medians")
    ap.add_argument("--compositors", default="all")
    ap.add_argument("--json")
    ap.add_argument("--focus", help="a scrim compositor to compare with IceT's best, e.g. tod-tree")
    ap.add_argument("--params", help="α, β, γ from scrim calibrate: TOD-Tree's parameters and the model column")
    ap.add_argument("--interleave", action="store_true",
                    help="composite-bench --interleave: every compositor's frame 1, then every one's frame 2, …")
    run_folder.add_options(ap, "composite-matrix")
    args = ap.parse_args()
    run_folder.refuse_tracked(args.json, args.force)
    folder = run_folder.RunFolder("composite-matrix", args.out, args.force)
    folder.tee("output.txt", "what the script printed: per case the best scrim compositor and the best IceT strategy, "
                             "their medians and ratio (and --focus, the model with --params)")
    extra = ["--compositors", args.compositors] + (["--params", args.params] if args.params else [])
    extra += ["--interleave"] if args.interleave else []
    cases = []
    for source in args.sources.split(","):
        for size in map(int, args.sizes.split(",")):
            for ranks in map(int, args.ranks.split(",")):
                runs = [run_case(ranks, size, source, args.frames, extra) for _ in range(args.repeats)]
                by_name = {}
                for run in runs:
                    for row in run:
                        by_name.setdefault(row["compositor"], []).append(row)
                rows = {name: {"median_s": statistics.median(r["median_s"] for r in rs),
                               "max_abs_error": max(r["max_abs_error"] for r in rs),
                               "bytes_sent_max": rs[0]["bytes_sent_max"],
                               "parameters": rs[0].get("parameters", "")} for name, rs in by_name.items()}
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
                if args.focus and args.focus in rows and icet:
                    case["focus"] = args.focus
                    case["focus_ratio"] = statistics.median(
                        {row["compositor"]: row["median_s"] for row in run}[args.focus] /
                        min(row["median_s"] for row in run if row["compositor"].startswith("icet:")) for run in runs)
                if args.params:
                    case["model_s"] = {name: model(name, ranks, size, args.params) for name in MODELLED if name in rows}
                cases.append(case)
                print(f"{source:6s} {size:5d}² P={ranks}: best scrim {best_ours} {1e3 * ours[best_ours]['median_s']:.1f} ms"
                      + (f", best IceT {best_icet} {1e3 * icet[best_icet]['median_s']:.1f} ms, ratio {case['ratio']:.2f}"
                         if best_icet else ""), flush=True)
                if "focus_ratio" in case:
                    f = rows[args.focus]
                    print(f"    {args.focus} {1e3 * f['median_s']:.1f} ms ({f['parameters']}), "
                          f"/ IceT best {case['focus_ratio']:.2f}", flush=True)
                for name, t in case.get("model_s", {}).items():
                    # P ranks on os.cpu_count() cores: each rank gets cores/P of a core at best.
                    share = max(1.0, ranks / os.cpu_count())
                    print(f"    model {name}: {1e3 * t:.1f} ms (x{share:g} for oversubscription: {1e3 * t * share:.1f}), "
                          f"measured {1e3 * rows[name]['median_s']:.1f} ms", flush=True)
    for path in [folder.file("cases.json", "every case (source, size, ranks): each compositor's median over the repeats, "
                                           "max error, bytes sent, parameters; the best of scrim and of IceT, their ratio")] + \
            ([args.json] if args.json else []):
        with open(path, "w") as f:
            json.dump(cases, f, indent=2)


if __name__ == "__main__":
    sys.exit(main())
