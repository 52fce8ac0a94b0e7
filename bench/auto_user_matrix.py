#!/usr/bin/env python3
"""--compositor auto on the matrix a user would run, against every fixed compositor, one command.

Every case (source × image size × P × render delay) is one `scrim composite-bench --interleave
--warmup 0` run with every fixed compositor and `auto` on the same partial images, frame by frame
through them (so that this shared machine's drift falls on all alike). With the dedicated
scheduler (--schedulers), a second run of the case gives DSRB a rank of its own (that rank holds
no image, so its images differ: reported apart). Per case it prints the best fixed compositor over
frames 6+ (the steady state) and over every frame, auto's medians over frames 1–5, 6+ and every
frame, the ratios the targets of issue 32 name, and auto's last choice; then how many cases meet
each target:

    steady state (frames 6+): auto within 10 % of the best fixed compositor
    every frame:              within 15 %
    against the default:      never more than 5 % slower than radix-k (over every frame)

    bench/auto_user_matrix.py                   # the whole matrix (hours on 2 cores)
    bench/auto_user_matrix.py --quick           # a few cases: P = 3, 4; dense and brick; 1024²
    bench/auto_user_matrix.py --ranks 5,9 --sizes 2048x2048 --sources brick --delays 'skewed:0.25,50'
    bench/auto_user_matrix.py --dry-run         # the commands, run nothing

Sources: dense, brick, `render:` of every volume under data/ (its .nhdr) and
`render:synthetic:combustion`; sizes 1024² and 2048²; P = 2…9; delays none, skewed:0.25,50,
uniform:0,40 and measured (render: sources only: it is their own render time). The simulated
64–1,024-rank cases are `scripts/simulate auto` (deterministic time; bench/README.md).

A run writes table.md (what it prints), cases.json (every case's figures) and each case's
composite-bench JSON into a new bench/results/<date>_auto-user-matrix/, or into --out DIR.
"""
import argparse
import glob
import json
import os
import statistics
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import run_folder  # noqa: E402

ROOT = run_folder.ROOT
FIRST = 5  # frames 1–5 are the first a user waits for; 6+ the steady state
TABLE = ("the Markdown table the script printed: per case the best fixed compositor (frames 6+ and every frame), "
         "auto's medians over frames 1–5, 6+ and every frame, its ratios to the best and to radix-k, its last choice; "
         "then the counts of cases that meet each target")
CASES = "every case's figures (the table's, with every compositor's medians), one object per case"
JSONS = "`composite-bench --json` of every case (`<P>_<size>_<source>_<delay>_<scheduler>.json`)"


def data_volumes():
    return [f"render:{os.path.relpath(p, ROOT)}" for p in sorted(glob.glob(os.path.join(ROOT, "data", "*", "*.nhdr")))]


def all_sources():
    return ["dense", "brick"] + data_volumes() + ["render:synthetic:combustion"]


def label(source):
    return source.split("/")[-1].removesuffix(".nhdr") if source.startswith("render:") else source


def tag(p, size, source, delay, scheduler):
    return "_".join(x.replace(":", "-").replace(",", "-") for x in (str(p), size, label(source), delay, scheduler))


def command(p, size, source, delay, scheduler, frames, compositors, out):
    return ["mpirun", "--oversubscribe", "--bind-to", "none", "-np", str(p), os.path.join(ROOT, "build", "bin", "scrim"),
            "composite-bench", "--size", size, "--source", source, "--render-delay", delay, "--scheduler", scheduler,
            "--frames", str(frames), "--warmup", "0", "--interleave", "--compositors", compositors, "--json", out]


def frames_of(row):
    every = row.get("every_frame_times_s") or row["times_s"]
    return every[:FIRST], every[FIRST:], every


def median_or_none(values):
    return statistics.median(values) if values else None


def summarise(rows):
    """Per compositor: medians over frames 1–5, 6+ and every frame."""
    out = {}
    for r in rows:
        first, steady, every = frames_of(r)
        out[r["compositor"]] = {"compositor": r["compositor"], "first_s": median_or_none(first),
                           "steady_s": median_or_none(steady), "all_s": median_or_none(every),
                           "parameters": r.get("parameters", ""), "max_abs_error": r.get("max_abs_error")}
    return out


def ms(s):
    return "" if s is None else f"{1e3 * s:.2f}"


def ratio(a, b):
    return None if a is None or b is None or b <= 0 else a / b


def shown_ratio(r):
    return "" if r is None else f"{r:.2f}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ranks", default="2,3,4,5,6,7,8,9")
    ap.add_argument("--sizes", default="1024x1024,2048x2048")
    ap.add_argument("--sources", default=None, help="comma-separated (default: dense, brick, render: of every data/ "
                                                    "volume and render:synthetic:combustion)")
    ap.add_argument("--delays", default="none;skewed:0.25,50;uniform:0,40;measured", help="separated by ;")
    ap.add_argument("--schedulers", default="colocated,dedicated",
                    help="DSRB's: colocated runs every compositor; dedicated a second run of DSRB, DSRB-TOD and auto "
                         "with a rank set aside")
    ap.add_argument("--frames", type=int, default=20)
    ap.add_argument("--compositors", default="all", help="composite-bench --compositors of the colocated run (all: "
                                                         "every ordered one, auto and IceT's included)")
    ap.add_argument("--quick", action="store_true", help="a few cases: --ranks 3,4 --sizes 1024x1024 --sources "
                                                         "dense,brick --delays 'none;skewed:0.25,50' --schedulers "
                                                         "colocated --frames 12 (options given as well win)")
    ap.add_argument("--dry-run", action="store_true", help="print the commands; run nothing, write nothing")
    ap.add_argument("--timeout", type=int, default=1800, help="seconds a case may take")
    run_folder.add_options(ap, "auto-user-matrix")
    given = {a.split("=")[0] for a in sys.argv[1:] if a.startswith("--")}
    a = ap.parse_args()
    if a.quick:
        for option, value in (("ranks", "3,4"), ("sizes", "1024x1024"), ("sources", "dense,brick"),
                              ("delays", "none;skewed:0.25,50"), ("schedulers", "colocated"), ("frames", 12)):
            if f"--{option}" not in given:
                setattr(a, option, value)
    sources = a.sources.split(",") if a.sources else all_sources()
    schedulers = a.schedulers.split(",")
    bad = [s for s in schedulers if s not in ("colocated", "dedicated")]
    if bad:
        run_folder.fail(f"--schedulers {bad[0]}: must be colocated or dedicated")
    cases = [(int(p), size, source, delay) for source in sources for size in a.sizes.split(",")
             for p in a.ranks.split(",") for delay in a.delays.split(";")
             if delay != "measured" or source.startswith("render:")]  # measured: a render's own time
    if a.dry_run:
        for p, size, source, delay in cases:
            for s in schedulers:
                names = a.compositors if s == "colocated" else "dsrb,dsrb-tod,auto"
                print(" ".join(command(p, size, source, delay, s, a.frames, names, f"{tag(p, size, source, delay, s)}.json")))
        return 0
    if not os.path.exists(os.path.join(ROOT, "build", "bin", "scrim")):
        run_folder.fail("build/bin/scrim not found; build first: cmake --preset release && cmake --build --preset release")
    folder = run_folder.RunFolder("auto-user-matrix", a.out, a.force)
    folder.tee("table.md", TABLE)
    folder.file("*.json", JSONS)
    cases_path = folder.file("cases.json", CASES)
    env = dict(os.environ, OMP_NUM_THREADS="1", OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    print(f"{len(cases)} cases, {a.frames} frames each, interleaved; times in ms; the machine is shared (see the manifest's load)\n")
    print("| P | size | source | delay | best fixed 6+ | best fixed all | auto 1–5 | auto 6+ | 6+ ratio | auto all | all ratio "
          "| radix-k all | auto / radix-k | DSRB dedicated 6+ | auto dedicated 6+ | auto's last choice |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    kept = []
    for p, size, source, delay in cases:
        case = {"ranks": p, "size": size, "source": source, "delay": delay, "runs": {}}
        for s in schedulers:
            out = os.path.join(folder.path, f"{tag(p, size, source, delay, s)}.json")
            names = a.compositors if s == "colocated" else "dsrb,dsrb-tod,auto"
            try:
                subprocess.run(command(p, size, source, delay, s, a.frames, names, out), check=True, env=env,
                               stdout=subprocess.DEVNULL, stdin=subprocess.DEVNULL, timeout=a.timeout, cwd=ROOT)
                with open(out) as f:
                    case["runs"][s] = summarise(json.load(f))
            except (subprocess.CalledProcessError, subprocess.TimeoutExpired, OSError, ValueError) as e:
                case["runs"][s] = {"error": str(e)}
        kept.append(case)
        with open(cases_path, "w") as f:
            json.dump(kept, f, indent=1)
        colocated = case["runs"].get("colocated", {})
        dedicated = case["runs"].get("dedicated", {})
        if "error" in colocated or "auto" not in colocated:
            print(f"| {p} | {size} | {label(source)} | {delay} | failed: {colocated.get('error', 'no auto row')} |||||||||||")
            continue
        fixed = {k: v for k, v in colocated.items() if v["compositor"] != "auto"}
        auto = colocated["auto"]
        best_steady = min(fixed, key=lambda k: fixed[k]["steady_s"] or fixed[k]["all_s"])
        best_all = min(fixed, key=lambda k: fixed[k]["all_s"])
        radix = fixed.get("radix-k", {}).get("all_s")
        steady_ratio = ratio(auto["steady_s"], fixed[best_steady]["steady_s"])
        all_ratio = ratio(auto["all_s"], fixed[best_all]["all_s"])
        default_ratio = ratio(auto["all_s"], radix)
        case.update(best_steady=best_steady, best_all=best_all, steady_ratio=steady_ratio, all_ratio=all_ratio,
                    radix_ratio=default_ratio)
        ded_dsrb = dedicated.get("dsrb", {}).get("steady_s") if "error" not in dedicated else None
        ded_auto = dedicated.get("auto", {}).get("steady_s") if "error" not in dedicated else None
        print(f"| {p} | {size} | {label(source)} | {delay} | {best_steady} {ms(fixed[best_steady]['steady_s'])} | "
              f"{best_all} {ms(fixed[best_all]['all_s'])} | {ms(auto['first_s'])} | {ms(auto['steady_s'])} | "
              f"{shown_ratio(steady_ratio)} | {ms(auto['all_s'])} | {shown_ratio(all_ratio)} | {ms(radix)} | "
              f"{shown_ratio(default_ratio)} | {ms(ded_dsrb)} | {ms(ded_auto)} | {auto['parameters'].removeprefix('chose ')} |",
              flush=True)
    with open(cases_path, "w") as f:
        json.dump(kept, f, indent=1)

    def count(key, bound):
        values = [c[key] for c in kept if c.get(key) is not None]
        worst = f"; worst {max(values):.3f}" if values else ""
        return f"{sum(v <= bound for v in values)} of {len(values)}{worst}"
    print(f"\nsteady state (frames 6+) within 10 % of the best fixed compositor: {count('steady_ratio', 1.10)}")
    print(f"every frame within 15 % of the best fixed compositor: {count('all_ratio', 1.15)}")
    print(f"never more than 5 % slower than radix-k (every frame): {count('radix_ratio', 1.05)}")
    failed = sum("error" in r for c in kept for r in c["runs"].values())
    if failed:
        print(f"{failed} composite-bench runs failed (cases.json has their errors)")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
