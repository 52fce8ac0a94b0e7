#!/usr/bin/python3
"""TOD-Tree's frame against the memory-bandwidth bound (issue 30's memory-traffic target): round by
round, memcpy's rate on the same threads (build/bin/blend_bench, read and write counted), then
composite-bench's TOD-Tree with the node window and without (--tod-no-window), so that every
frame is set against the rate measured minutes around it. The bound is what any exact compositor
must move — every rank's image read once, the final image written once: (P + 1) images of
16-byte pixels — at memcpy's rate. Prints each round and the medians of the per-round ratios.

  /usr/bin/python3 bench/memory_traffic.py [--ranks 4] [--size 2048] [--source dense] [--rounds 5]

What it prints goes into a new bench/results/<date>_memory-traffic/ (output.txt, rounds.json, with
its manifest.md), or into --out DIR.
"""
import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import run_folder  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.join(ROOT, "build", "bin")


def memcpy_rate(size, threads):
    out = subprocess.run([os.path.join(BIN, "blend_bench"), "--size", f"{size}x{size}", "--threads", str(threads),
                          "--rounds", "5"], check=True, capture_output=True, text=True, stdin=subprocess.DEVNULL).stdout
    return float(re.findall(r"memcpy ([0-9.]+) GB/s", out)[-1]) * 1e9


def tod_tree(ranks, size, source, frames, extra):
    with tempfile.NamedTemporaryFile(suffix=".json") as out:
        env = dict(os.environ, OMP_NUM_THREADS="1", OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
        cmd = ["mpirun", "--oversubscribe", "--bind-to", "none", "-np", str(ranks), os.path.join(BIN, "scrim"),
               "composite-bench", "--size", f"{size}x{size}", "--source", source, "--compositors", "tod-tree",
               "--frames", str(frames), "--json", out.name] + extra
        subprocess.run(cmd, check=True, env=env, stdout=subprocess.DEVNULL, stdin=subprocess.DEVNULL, timeout=900)
        return json.load(open(out.name))[0]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ranks", type=int, default=4)
    ap.add_argument("--size", type=int, default=2048)
    ap.add_argument("--source", default="dense")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--frames", type=int, default=10)
    ap.add_argument("--threads", type=int, default=2, help="memcpy's threads: the machine's cores, which the ranks share")
    run_folder.add_options(ap, "memory-traffic")
    args = ap.parse_args()
    folder = run_folder.RunFolder("memory-traffic", args.out, args.force)
    folder.tee("output.txt", "what the script printed: every round and the medians of the ratios")
    bound_bytes = (args.ranks + 1) * 16 * args.size * args.size
    print(f"P = {args.ranks}, {args.size}², source {args.source}: the bound moves {bound_bytes / 1e6:.0f} MB")
    print("| round | memcpy GB/s | bound ms | window ms | window / bound | no window ms | no window / bound |")
    print("|---|---|---|---|---|---|---|")
    rounds = []
    for i in range(args.rounds):
        rate = memcpy_rate(args.size, args.threads)
        window = tod_tree(args.ranks, args.size, args.source, args.frames, [])
        through_mpi = tod_tree(args.ranks, args.size, args.source, args.frames, ["--tod-no-window"])
        rate = (rate + memcpy_rate(args.size, args.threads)) / 2  # around both runs
        bound = bound_bytes / rate
        rounds.append({"memcpy_bytes_per_s": rate, "bound_s": bound, "window": window, "no_window": through_mpi})
        print(f"| {i + 1} | {rate / 1e9:.1f} | {1e3 * bound:.1f} | {1e3 * window['median_s']:.1f} | "
              f"{window['median_s'] / bound:.2f} | {1e3 * through_mpi['median_s']:.1f} | {through_mpi['median_s'] / bound:.2f} |",
              flush=True)
    med = lambda key: statistics.median(r[key]["median_s"] / r["bound_s"] for r in rounds)  # noqa: E731
    print(f"| median | {statistics.median(r['memcpy_bytes_per_s'] for r in rounds) / 1e9:.1f} | | | **{med('window'):.2f}** | | "
          f"**{med('no_window'):.2f}** |")
    with open(folder.file("rounds.json", "every round: memcpy's rate, the bound, and both composite-bench records"), "w") as f:
        json.dump(rounds, f)


if __name__ == "__main__":
    main()
