#!/usr/bin/python3
"""An older scrim binary against this build, alternated run by run (issue 31: a restructuring must
stay within the noise): each compositor's median over frames per run, the median over rounds of
new / old. --balance rows on the new side, the only behaviour the old one had.

    /usr/bin/python3 bench/ab_binaries.py OLD_SCRIM [ROUNDS]
"""
import json, os, statistics, subprocess, sys, tempfile
OLD = sys.argv[1]
NEW = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "build", "bin", "scrim")
env = dict(os.environ, OMP_NUM_THREADS="1", OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
def run(binary, P, args):
    with tempfile.NamedTemporaryFile(suffix=".json") as f:
        subprocess.run(["mpirun", "--oversubscribe", "--bind-to", "none", "-np", str(P), binary, "composite-bench",
                        "--json", f.name] + args, check=True, env=env, stdout=subprocess.DEVNULL, stdin=subprocess.DEVNULL)
        return {r["label"]: r["median_s"] for r in json.load(open(f.name))}
cases = [(4, ["--size", "2048x2048", "--source", "dense", "--balance", "rows"]),
         (4, ["--size", "2048x2048", "--source", "brick", "--balance", "rows"]),
         (8, ["--size", "1024x1024", "--source", "brick", "--balance", "rows"])]
common = ["--compositors", "tod-tree,dsrb,radix-k,direct-send,binary-swap", "--frames", "10", "--interleave"]
rounds = int(sys.argv[2]) if len(sys.argv) > 2 else 5
for P, args in cases:
    ratios, olds, news = {}, {}, {}
    for _ in range(rounds):
        o = run(OLD, P, args[:-2] + common) ; n = run(NEW, P, args + common)
        for k in o:
            ratios.setdefault(k, []).append(n[k] / o[k]); olds.setdefault(k, []).append(o[k]); news.setdefault(k, []).append(n[k])
    print(f"P={P} {' '.join(args)}")
    for k in ratios:
        print(f"  {k:14s} old {1e3*statistics.median(olds[k]):8.2f} ms  new {1e3*statistics.median(news[k]):8.2f} ms  new/old {statistics.median(ratios[k]):.3f}  (rounds {' '.join(f'{r:.2f}' for r in ratios[k])})", flush=True)
