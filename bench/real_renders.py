#!/usr/bin/python3
"""scrim's compositors against IceT's ordered strategies on real renders (issue 30's targets): for
each volume, image size and rank count, one composite-bench run of every compositor and encoding
and every ordered IceT strategy on the same rendered partial images (tight rects), frame by frame
(--interleave), repeated --rounds times; the medians of the rounds' medians, and the ratios
scrim's best / IceT's best and tod-tree's best / IceT's best, each taken round by round (their
median is printed). Every image is checked against the serial reference (max error).

  /usr/bin/python3 bench/real_renders.py --volumes data/headsq/quarter.nhdr,synthetic:combustion:128 \\
      --sizes 1024,2048 --ranks 4,8 --rounds 3 --frames 10

What it prints goes into a new bench/results/<date>_real-renders/ (table.md, rounds.json, with
its manifest.md), or into --out DIR.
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
ICET = "icet:direct,icet:reduce,icet:sequential-automatic,icet:sequential-radixkr,icet:sequential-bswap"
SCRIM_COMPOSITORS = "tod-tree,radix-k,direct-send,binary-swap,auto"


def one_run(volume, size, ranks, frames, extra):
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "r.json")
        env = dict(os.environ, OMP_NUM_THREADS="1", OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
        cmd = ["mpirun", "--oversubscribe", "--bind-to", "none", "-np", str(ranks), SCRIM, "composite-bench",
               "--size", f"{size}x{size}", "--source", f"render:{volume}", "--compositors", f"{SCRIM_COMPOSITORS},{ICET}",
               "--encodings", "dense,sparse,auto", "--frames", str(frames), "--interleave", "--json", out] + extra
        subprocess.run(cmd, check=True, env=env, stdout=subprocess.DEVNULL, stdin=subprocess.DEVNULL, timeout=1800)
        return json.load(open(out))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--volumes", default="data/headsq/quarter.nhdr,data/stent/stent.nhdr,data/neghip/neghip.nhdr,"
                                         "data/hydrogen/hydrogen.nhdr,synthetic:combustion:128")
    ap.add_argument("--sizes", default="1024,2048")
    ap.add_argument("--ranks", default="4,8")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--frames", type=int, default=10)
    ap.add_argument("--extra", default="", help="more composite-bench options, e.g. --encode-in-frame")
    run_folder.add_options(ap, "real-renders")
    args = ap.parse_args()
    folder = run_folder.RunFolder("real-renders", args.out, args.force)
    folder.tee("table.md", "the table the script printed: per case, medians of the rounds' medians and the ratios")
    everything = []
    print("| volume | size | P | IceT best (strategy) | scrim best (compositor) | scrim / IceT | tod-tree best | tod-tree / IceT "
          "| IceT sent max MB | scrim best sent max MB | max error |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for volume in args.volumes.split(","):
        for size in map(int, args.sizes.split(",")):
            for ranks in map(int, args.ranks.split(",")):
                rounds = [one_run(volume, size, ranks, args.frames, args.extra.split()) for _ in range(args.rounds)]
                everything.append({"volume": volume, "size": size, "ranks": ranks, "rounds": rounds})
                median = {}
                for row in rounds[0]:
                    median[row["label"]] = statistics.median(r["median_s"] for rr in rounds for r in rr if r["label"] == row["label"])
                sent = {r["label"]: r["bytes_sent_max"] for r in rounds[0]}
                error = max(r["max_abs_error"] or 0 for rr in rounds for r in rr)
                icet = min((l for l in median if l.startswith("icet:")), key=median.get)
                scrim = min((l for l in median if not l.startswith("icet:")), key=median.get)
                tod = min((l for l in median if l.startswith("tod-tree")), key=median.get)

                def ratio(label):  # round by round, against that round's best IceT strategy
                    per_round = []
                    for rr in rounds:
                        t = {r["label"]: r["median_s"] for r in rr}
                        per_round.append(t[label] / min(v for k, v in t.items() if k.startswith("icet:")))
                    return statistics.median(per_round)

                print(f"| {volume} | {size}² | {ranks} | {1e3 * median[icet]:.2f} ms ({icet}) | {1e3 * median[scrim]:.2f} ms "
                      f"({scrim}) | {ratio(scrim):.2f} | {1e3 * median[tod]:.2f} ms ({tod}) | {ratio(tod):.2f} | "
                      f"{sent[icet] / 1e6:.1f} | {sent[scrim] / 1e6:.1f} | {error:.1e} |", flush=True)
    with open(folder.file("rounds.json", "every round's composite-bench JSON, by case"), "w") as f:
        json.dump(everything, f)


if __name__ == "__main__":
    main()
