#!/usr/bin/python3
"""Draws a per-rank timeline from a `--trace` file (Chrome trace JSON), coloured by phase as in
the dissertation's Fig. 4.2: buffer setup yellow, receive/wait blue, blend red, send green, final
gather dark.

  /usr/bin/python3 docs/figures/trace_timeline.py trace.json out.png [--category tod-tree]
"""
import argparse
import json

import matplotlib

matplotlib.use("Agg")
import matplotlib.patches as mpatches  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

COLOURS = [("setup", "#f2c21b", "buffer setup"), ("blend buffer", "#f2c21b", None), ("wait", "#3b6fd1", "receive / wait"),
           ("completion", "#9bb7ea", "send completion"), ("blend", "#d13b3b", "blend"), ("opaque", "#e48a8a", None),
           ("background", "#e48a8a", "background, strip alpha"), ("send", "#2f9e44", "send"),
           ("gather", "#173b2b", "final gather"), ("render", "#aaaaaa", "load / render"), ("load", "#cccccc", None),
           ("write", "#666666", None)]


def colour(name):
    for key, c, _ in COLOURS:
        if key in name:
            return c
    return "#dddddd"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("trace")
    ap.add_argument("out")
    ap.add_argument("--category", help="only events of this category (a compositor's name)")
    ap.add_argument("--title", default="")
    args = ap.parse_args()
    events = [e for e in json.load(open(args.trace))["traceEvents"] if e.get("ph") == "X"]
    if args.category:
        events = [e for e in events if e["cat"] == args.category]
    # A compositor's enclosing frame event spans everything: leave it out of the bars.
    events = [e for e in events if e["name"] != e["cat"]]
    start = min(e["ts"] for e in events)
    ranks = sorted({e["pid"] for e in events})
    fig, ax = plt.subplots(figsize=(10, 0.45 * len(ranks) + 1.4))
    for e in events:
        ax.barh(e["pid"], e["dur"] / 1e3, left=(e["ts"] - start) / 1e3, color=colour(e["name"]), edgecolor="none", height=0.7)
    ax.set_yticks(ranks)
    ax.set_yticklabels([f"rank {r}" for r in ranks])
    ax.invert_yaxis()
    ax.set_xlabel("time (ms)")
    ax.set_title(args.title)
    ax.legend(handles=[mpatches.Patch(color=c, label=label) for _, c, label in COLOURS if label], fontsize=8,
              loc="upper center", bbox_to_anchor=(0.5, -0.18), ncol=4)
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print(args.out)


if __name__ == "__main__":
    main()
