#!/usr/bin/python3
"""TOD-Tree's cost model against the number of ranks with the dissertation's Edison figures and
r per rank count (one tree round) — the sawtooth of Fig. 4.9 — next to radix-k's model.

  /usr/bin/python3 docs/figures/tod_tree_model.py [build/bin/scrim] [out.png]

Each curve comes from `scrim model --edison --sweep-ranks 32:4096`; nothing is hand-entered.
"""
import csv
import io
import os
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
scrim = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "build", "bin", "scrim")
out = sys.argv[2] if len(sys.argv) > 2 else os.path.join(ROOT, "docs", "images", "tod_tree_model.png")


def sweep(*args):
    text = subprocess.run([scrim, "model", "--edison", "--sweep-ranks", "32:4096", *args], check=True,
                          capture_output=True, text=True).stdout
    return list(csv.DictReader(io.StringIO(text)))


fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
for ax, size in zip(axes, ["2048x2048", "4096x4096"]):
    tod = sweep("--algorithm", "tod-tree", "--tod-preset", "edison", "--size", size)
    radix = sweep("--algorithm", "radix-k", "--size", size)
    ranks = [int(r["ranks"]) for r in tod]
    ax.plot(ranks, [1e3 * float(r["equation_s"]) for r in tod], "o-", label="TOD-Tree, eq. 4.4 as printed")
    ax.plot(ranks, [1e3 * float(r["stages_s"]) for r in tod], "s--", label="TOD-Tree, sum of stages 4.1–4.3")
    ax.plot(ranks, [1e3 * float(r["equation_s"]) for r in radix], "^:", label="radix-k, eq. 4.7 (IceT's k)")
    for r in tod:
        ax.annotate(f"r={r['r']}\nk={r['k']}", (int(r["ranks"]), 1e3 * float(r["equation_s"])),
                    textcoords="offset points", xytext=(0, 8), ha="center", fontsize=7)
    ax.set_xscale("log", base=2)
    ax.set_xticks(ranks)
    ax.set_xticklabels([str(p) for p in ranks])
    ax.set_xlabel("ranks (nodes)")
    ax.set_ylabel("modelled compositing time (ms)")
    ax.set_title(f"{size} on Edison (α 0.25 µs, β 1.86 ns, γ 8.1 ps)")
    ax.grid(alpha=0.3)
    ax.margins(y=0.18)
    ax.legend(fontsize=8, loc="center right")
fig.suptitle("TOD-Tree cost model with the dissertation's r per rank count and one tree round (cf. Fig. 4.9)")
fig.tight_layout()
fig.savefig(out, dpi=110)
print(out)
