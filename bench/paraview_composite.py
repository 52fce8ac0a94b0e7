#!/usr/bin/python3
"""ParaView's own COMPOSITE timer with scrim's drop-in IceT against ParaView's IceT: the same
pvbatch, scene and frames, the two runs of each configuration one after the other (IceT first,
then scrim, repeated), so that a shared machine's slow spells fall on both.

    bench/paraview_composite.py [--sizes 1024,2048] [--ranks 2,3,4,5,6,7,8] [--frames 4]
                                [--repeats 2] [--scenes volume,surface] [--compositor auto]

For each configuration: the median over frames and repeats of COMPOSITE on the rank that rendered
longest (ParaView's IceT counts the wait for slower renders as compositing; that rank waits for
none), its minimum (the frame the shared cores were kindest), the median on the display rank, and
scrim's over IceT's. Prints a Markdown table.

Results: what it prints (output.txt) and every frame's COMPOSITE samples (samples.json) go into a
new bench/results/<date>_paraview-composite/ with its manifest.md, or into --out DIR; --json FILE
writes the samples there too.
"""
import argparse
import json
import os
import statistics
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "scripts", "paraview"))
sys.path.insert(0, os.path.join(ROOT, "bench"))
import run_folder  # noqa: E402
import runner  # noqa: E402


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--sizes", default="1024,2048")
    p.add_argument("--ranks", default="2,3,4,5,6,7,8")
    p.add_argument("--frames", type=int, default=4)
    p.add_argument("--repeats", type=int, default=2)
    p.add_argument("--scenes", default="volume,surface")
    p.add_argument("--compositor", default=None)
    p.add_argument("--timeout", type=int, default=1800)
    p.add_argument("--json", default=None, help="also write every frame's COMPOSITE samples here")
    run_folder.add_options(p, "paraview-composite")
    a = p.parse_args()
    run_folder.refuse_tracked(a.json, a.force)
    pvbatch, pythonpath = runner.find_paraview()
    scenes = a.scenes.split(",")
    folder = run_folder.RunFolder("paraview-composite", a.out, a.force)
    folder.tee("output.txt", "what the script printed: its Markdown table, one row a scene, size and rank count")
    samples_path = folder.file("samples.json", "every frame's COMPOSITE (s) per size and rank count, keyed "
                                               "scene/library/rank (critical: the rank that rendered longest; "
                                               "display: rank 0)")
    print(f"{runner.version(pvbatch)}; frames {a.frames} (+1 warm-up) × repeats {a.repeats}; scrim: "
          f"{a.compositor or os.environ.get('SCRIM_ICET_COMPOSITOR', 'auto')}")
    print("| scene | size | ranks | IceT ms | scrim ms | scrim / IceT | IceT min | scrim min | IceT ms (display) | "
          "scrim ms (display) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    kept = []
    with runner.Xvfb() as x:
        for size in [int(s) for s in a.sizes.split(",")]:
            for n in [int(r) for r in a.ranks.split(",")]:
                samples = {(s, lib, who): [] for s in scenes for lib in ("icet", "scrim") for who in ("critical", "display")}
                for _ in range(a.repeats):
                    for lib, dropin in (("icet", None), ("scrim", runner.DROPIN)):
                        runner.wait_while_quiet()
                        runs, folder = runner.run(pvbatch, pythonpath, x.display, scenes, n, size, a.frames, dropin,
                                                  a.timeout, a.compositor)
                        for s, r in runs.items():
                            for frame in range(len(r.timers[0])):
                                ranks = [t[frame] for t in r.timers]
                                samples[(s, lib, "critical")].append(max(ranks, key=lambda t: t["RENDER"])["COMPOSITE"])
                                samples[(s, lib, "display")].append(ranks[0]["COMPOSITE"])
                        runner.remove(folder)
                for s in scenes:
                    m = {k: 1e3 * statistics.median(v) for k, v in samples.items() if k[0] == s}
                    low = {k: 1e3 * min(v) for k, v in samples.items() if k[0] == s}
                    print(f"| {s} | {size}² | {n} | {m[(s, 'icet', 'critical')]:.1f} | {m[(s, 'scrim', 'critical')]:.1f} | "
                          f"{m[(s, 'scrim', 'critical')] / m[(s, 'icet', 'critical')]:.2f} | "
                          f"{low[(s, 'icet', 'critical')]:.1f} | {low[(s, 'scrim', 'critical')]:.1f} | "
                          f"{m[(s, 'icet', 'display')]:.1f} | {m[(s, 'scrim', 'display')]:.1f} |", flush=True)
                kept.append({"size": size, "ranks": n, "samples": {"/".join(k): v for k, v in samples.items()}})
                for path in [samples_path] + ([a.json] if a.json else []):
                    with open(path, "w") as f:
                        json.dump(kept, f)


if __name__ == "__main__":
    main()
