#!/usr/bin/env python3
"""--compositor auto against the best fixed compositor and IceT's best, case by case.

Runs `scrim composite-bench` for every case of a matrix (ranks × source × render delay), with
the fixed compositors and `auto` in the same run on the same images, and prints a Markdown table:
the best fixed compositor's median, auto's median over all timed frames (its exploration
included) and over the second half (settled), and their ratios.

This machine's speed drifts by tens of per cent over minutes, and composite-bench runs the
compositors one after another (unless --interleave: frame by frame through them); so each case
runs --repeats times with the compositors' order rotated, and every figure is the median over
the repeats of each run's median.

    bench/auto_matrix.py [--ranks 2,4,8] [--size 1024x1024] [--frames 24] [--repeats 3] [--json-dir DIR]
    bench/auto_matrix.py --from-json DIR     # the table again from a run's kept JSON
    bench/auto_matrix.py --from-json DIR1,DIR2,DIR3   # several runs' repeats pooled (3 runs × 3 repeats: 9)

A run writes its table (table.md), every case's composite-bench JSON (unless --json-dir puts them
elsewhere) and a manifest.md into a new bench/results/<date>_auto-matrix/, or into --out DIR;
--from-json only prints, unless --out names a folder for the table.

"best spread" is the best fixed compositor's largest over least median among the repeats: the
resolution of this machine for that case (a ratio to auto closer to 1 than that is noise).
"paired" (runs with --interleave only): per repeat, the median over the second half of the frames of
auto's frame time over the best fixed compositor's in the same round of frames (the two ran
within one round, so the machine's drift over minutes divides out), then the median over the
repeats. The same best fixed compositor as the unpaired ratio's; auto's exploration is not in it.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import run_folder  # noqa: E402

FIXED = ["binary-swap", "radix-k", "tod-tree", "dsrb"]
TABLE = ("the Markdown table the script printed: per case (P, source, delay) the best fixed compositor's median and its "
         "spread between the repeats, auto's medians over all frames and settled, their ratios, the paired ratio, IceT's "
         "best, auto's last choice; then the counts within 10 %")
JSONS = ("`composite-bench --json` of each case and repeat (`auto_P<P>_<source>_<delay>_<repeat>.json`); "
         "`bench/auto_matrix.py --from-json` on this folder prints the table again")
ICET = ["icet:sequential-radixkr", "icet:direct"]


def run_case(ranks, size, source, delay, frames, out, names, reuse=False, interleave=False):
    if reuse:
        with open(out) as f:
            return json.load(f)
    env = dict(os.environ, OMP_NUM_THREADS="1", OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    cmd = ["mpirun", "--oversubscribe", "--bind-to", "none", "-np", str(ranks), "build/bin/scrim", "composite-bench",
           "--size", size, "--source", source, "--frames", str(frames), "--render-delay", delay,
           "--scheduler", "colocated", "--compositors", ",".join(names), "--json", out]
    if interleave:
        cmd.append("--interleave")
    subprocess.run(cmd, check=True, env=env, stdout=subprocess.DEVNULL, timeout=900)
    with open(out) as f:
        return json.load(f)


def paired_ratio(runs, best):
    """Median over repeats of the median, over the second half of the rounds, of auto's frame over
    `best`'s frame of the same round; None unless every repeat ran the two interleaved (read from
    the frames' start times, so that a kept JSON of a run without --interleave gets no pairs)."""
    per_repeat = []
    for run in runs:
        a, b = run.get("auto"), run.get(best)
        if not a or not b or len(a["times_s"]) != len(b["times_s"]):
            return None
        sa, sb = a["frame_starts_s"], b["frame_starts_s"]
        if not (sa[0] < sb[-1] and sb[0] < sa[-1]):  # one ran all its frames before the other
            return None
        half = len(a["times_s"]) // 2
        per_repeat.append(statistics.median(x / y for x, y in zip(a["times_s"][half:], b["times_s"][half:])))
    return statistics.median(per_repeat) if per_repeat else None


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ranks", default="2,4,8")
    ap.add_argument("--size", default="1024x1024")
    ap.add_argument("--frames", type=int, default=24)
    ap.add_argument("--sources", default="dense,brick,render:data/neghip/neghip.nhdr")
    ap.add_argument("--delays", default="none;skewed:0.25,30", help="separated by ;")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json-dir", default=None, help="keep each case's composite-bench JSON here")
    ap.add_argument("--interleave", action="store_true",
                    help="composite-bench --interleave: frame by frame through the compositors, so that the "
                         "machine's drift falls on all of them alike")
    ap.add_argument("--from-json", default=None,
                    help="print the table from the JSON a --json-dir run kept (several runs' directories separated "
                         "by commas: their repeats pooled); runs nothing")
    run_folder.add_options(ap, "auto-matrix")
    a = ap.parse_args()
    if a.from_json:
        kept = a.from_json.split(",")
        missing = [k for k in kept if not os.path.isdir(k)]
        if missing:
            run_folder.fail(f"--from-json {missing[0]}: no such folder; name the folder a run kept its JSON in")
        if a.out:
            folder = run_folder.RunFolder("auto-matrix", a.out, a.force, notes=[
                "printed from the JSON of " + ", ".join(f"`{run_folder.shown(k)}`" for k in kept)])
            folder.tee("table.md", TABLE)
    else:
        run_folder.refuse_tracked_folder(a.json_dir, a.force)
        folder = run_folder.RunFolder("auto-matrix", a.out, a.force)
        folder.tee("table.md", TABLE)
        kept = [a.json_dir or folder.path]
        if a.json_dir:
            folder.note(f"the JSON of every case went to `{run_folder.shown(a.json_dir)}` (--json-dir)")
            os.makedirs(a.json_dir, exist_ok=True)
        else:
            folder.file("auto_P*.json", JSONS)
    print("| P | source | delay | best fixed (ms) | best spread | auto all frames (ms) | ratio | auto settled (ms) | ratio | paired | IceT best (ms) | auto's last choice |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    ratios = []  # auto settled over the best fixed, case by case
    paired_ratios = []  # the same, frame by frame within a round (--interleave)
    for p in a.ranks.split(","):
        for source in a.sources.split(","):
            for delay in a.delays.split(";"):
                names = FIXED + ["auto"] + ICET
                medians, settled, last, runs = {}, [], "", []
                for keep, rep in ((k, r) for k in kept for r in range(a.repeats)):
                    order = names[rep % len(names):] + names[:rep % len(names)]
                    tag = f"{source.replace(':', '_').replace('/', '_')}_{delay.replace(':', '_').replace(',', '_')}_{rep}"
                    rows = run_case(int(p), a.size, source, delay, a.frames, os.path.join(keep, f"auto_P{p}_{tag}.json"), order,
                                    reuse=a.from_json is not None, interleave=a.interleave)
                    runs.append({r["compositor"]: r for r in rows})
                    for r in rows:
                        medians.setdefault(r["compositor"], []).append(r["median_s"])
                        if r["compositor"] == "auto":
                            settled.append(statistics.median(r["times_s"][len(r["times_s"]) // 2:]))
                            last = r["parameters"].removeprefix("chose ")
                med = {c: statistics.median(v) for c, v in medians.items()}
                best = min(FIXED, key=lambda c: med[c])
                icet = min((c for c in ICET if c in med), key=lambda c: med[c])
                auto, calm = med["auto"], statistics.median(settled)
                label = source.split("/")[-1] if source.startswith("render:") else source
                spread = max(medians[best]) / min(medians[best])
                paired = paired_ratio(runs, best)
                if paired is not None:
                    paired_ratios.append(paired)
                print(f"| {p} | {label} | {delay} | {best} {1e3 * med[best]:.2f} | {spread:.2f} | {1e3 * auto:.2f} | {auto / med[best]:.2f} | "
                      f"{1e3 * calm:.2f} | {calm / med[best]:.2f} | {'' if paired is None else f'{paired:.2f}'} | {icet} {1e3 * med[icet]:.2f} | {last} |",
                      flush=True)
                ratios.append(calm / med[best])
    print(f"\nauto settled within 10 % of the best fixed compositor in {sum(r <= 1.1 for r in ratios)} of {len(ratios)} cases; "
          f"worst {max(ratios):.3f}")
    if paired_ratios:
        print(f"paired (frame by frame within a round): within 10 % in {sum(r <= 1.1 for r in paired_ratios)} of "
              f"{len(paired_ratios)} cases; worst {max(paired_ratios):.3f}")


if __name__ == "__main__":
    sys.exit(main())
