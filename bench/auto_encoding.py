#!/usr/bin/env python3
"""`--encoding auto` against `dense` (issue 12's "no case slower than dense by more than 5 %").

Each case (P, source) is one `composite-bench --interleave` run of every scrim compositor with
`--encodings dense,sparse,auto`: frame by frame through the twelve pairs, so that the shared
machine's slow spells fall on all of them alike. The run is repeated --runs times; a case's
figure is the median over runs of (auto's median frame / dense's median frame) from the same run.

  bench/auto_encoding.py [--runs 3] [--frames 15] [--ranks 4,8] [--json-dir DIR]
  bench/auto_encoding.py --from-json DIR      # the table again from saved runs

A run writes its table (table.md), every run's composite-bench JSON (unless --json-dir puts them
elsewhere) and a manifest.md into a new bench/results/<date>_auto-encoding/, or into --out DIR;
--from-json only prints, unless --out names a folder for the table.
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

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCRIM = os.path.join(ROOT, "build", "bin", "scrim")
SOURCES = {"neghip": "render:data/neghip/neghip.nhdr", "combustion": "render:synthetic:combustion", "brick": "brick"}
COMPOSITORS = ("binary-swap", "radix-k", "tod-tree", "dsrb")
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMP_NUM_THREADS="1")


TABLE = ("the Markdown table the script printed: per case (P, source) each compositor's dense / sparse / auto medians, "
         "auto over dense (median over runs, their range) and auto's bytes over dense")


def run_case(p, source, frames, path):
    cmd = ["timeout", "600", "mpirun", "--oversubscribe", "--bind-to", "none", "-np", str(p), SCRIM, "composite-bench",
           "--size", "1024x1024", "--source", SOURCES[source], "--frames", str(frames), "--interleave", "--encodings",
           "dense,sparse,auto", "--compositors", ",".join(COMPOSITORS), "--json", path]
    r = subprocess.run(cmd, capture_output=True, text=True, env=ENV, cwd=ROOT)
    if r.returncode != 0:
        sys.exit(f"auto_encoding: failed: {' '.join(cmd)}\n{r.stdout[-2000:]}{r.stderr[-2000:]}")


def table(json_dir):
    cases = {}  # (P, source) → {compositor: {encoding: [median per run]}, "wire": {...}}
    for path in sorted(glob.glob(os.path.join(json_dir, "*.json"))):
        p, source, _ = os.path.basename(path)[:-5].split("_")
        case = cases.setdefault((int(p), source), {})
        for row in json.load(open(path)):
            c = case.setdefault(row["compositor"], {})
            c.setdefault(row["encoding"], []).append(row["median_s"])
            c.setdefault("wire_" + row["encoding"], []).append(row["wire_over_dense"])
    print("| P | source | " + " | ".join(f"{c} dense / sparse / auto ms, auto÷dense" for c in COMPOSITORS) + " |")
    print("|---|---|" + "---|" * len(COMPOSITORS))
    worst = []
    for (p, source), case in sorted(cases.items()):
        cells = []
        for c in COMPOSITORS:
            e = case[c]
            ratios = [a / d for a, d in zip(e["auto"], e["dense"])]
            ratio = statistics.median(ratios)
            worst.append((ratio, p, source, c))
            med = {k: 1e3 * statistics.median(e[k]) for k in ("dense", "sparse", "auto")}
            cells.append(f"{med['dense']:.1f} / {med['sparse']:.1f} / {med['auto']:.1f}, **{ratio:.2f}** "
                         f"(runs {min(ratios):.2f}–{max(ratios):.2f}; wire {statistics.median(e['wire_auto']):.2f})")
        print(f"| {p} | {source} | " + " | ".join(cells) + " |")
    worst.sort(reverse=True)
    over = [w for w in worst if w[0] > 1.05]
    print(f"\n{len(over)} of {len(worst)} cases over 1.05; worst {worst[0][0]:.2f} ({worst[0][3]}, P = {worst[0][1]}, "
          f"{worst[0][2]})")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--frames", type=int, default=15)
    ap.add_argument("--ranks", default="4,8")
    ap.add_argument("--json-dir", help="keep each run's composite-bench JSON here (default: the results folder)")
    ap.add_argument("--from-json", help="only print the table of runs saved in this folder")
    run_folder.add_options(ap, "auto-encoding")
    a = ap.parse_args()
    if a.from_json:
        if not os.path.isdir(a.from_json):
            run_folder.fail(f"--from-json {a.from_json}: no such folder; name the folder a run kept its JSON in")
        if a.out:
            folder = run_folder.RunFolder("auto-encoding", a.out, a.force,
                                          notes=[f"printed from the JSON of `{run_folder.shown(a.from_json)}`"])
            folder.tee("table.md", TABLE)
        return table(a.from_json)
    run_folder.refuse_tracked_folder(a.json_dir, a.force)
    folder = run_folder.RunFolder("auto-encoding", a.out, a.force)
    folder.tee("table.md", TABLE)
    if a.json_dir:
        folder.note(f"the JSON of every run went to `{run_folder.shown(a.json_dir)}` (--json-dir)")
        os.makedirs(a.json_dir, exist_ok=True)
    else:
        a.json_dir = folder.path
        folder.file("*_*_*.json", "`composite-bench --json` of each case and run (`<P>_<source>_<run>.json`); "
                                  "`bench/auto_encoding.py --from-json` on this folder prints the table again")
    for run in range(a.runs):
        for p in map(int, a.ranks.split(",")):
            for source in SOURCES:
                run_case(p, source, a.frames, os.path.join(a.json_dir, f"{p}_{source}_{run}.json"))
                print(f"run {run + 1}/{a.runs}: P = {p}, {source}", file=sys.stderr, flush=True)
    table(a.json_dir)


if __name__ == "__main__":
    main()
