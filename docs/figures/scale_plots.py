#!/usr/bin/python3
"""The plots of the simulation studies (docs/scale.md's figures), from their CSV files.

  /usr/bin/python3 docs/figures/scale_plots.py [OUT_DIR]     # docs/images/scale/*.png again

draws docs/scale.md's figures into OUT_DIR (default docs/images/scale/) from the result folders
in SOURCES: one plot per `tod_tree_<platform>_<sizes>.csv`, one of `dsrb.csv`, and one of every
`encodings*.csv` together. `scripts/simulate` draws the same plots into a study's own folder when
it ends, and `scripts/simulate plot --from DIR` from any folder's CSV files. Needs matplotlib
(scripts/setup --bench installs it).
"""
import csv
import glob
import math
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
RESULTS = os.path.join(ROOT, "bench", "results")
# The result folders docs/images/scale/ is drawn from (each folder's manifest.md says how it was run).
SOURCES = ["2026-12-15_simulate-tod-tree_edison_2048", "2026-12-15_simulate-tod-tree_edison_4096",
           "2026-12-15_simulate-tod-tree_edison_8192", "2026-12-15_simulate-dsrb", "2026-12-15_simulate-encodings",
           "2026-12-15_simulate-encodings_512", "2026-12-15_simulate-encodings_1024_4096"]
DOCS_IMAGES = os.path.join(ROOT, "docs", "images", "scale")


def pyplot():
    """matplotlib's pyplot, or None (and a note) where it is not installed."""
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        return plt
    except ImportError:
        print("(no matplotlib: scripts/setup --bench installs it; CSV written, no plot)")
        return None


def panels_by_size(rows):
    """A figure with one panel a size (the rows' sizes, smallest first), and (panel, size) pairs;
    (None, None) without matplotlib."""
    plt = pyplot()
    if not plt:
        return None, None
    sizes = sorted({r["size"] for r in rows})
    fig, axes = plt.subplots(1, len(sizes), figsize=(5.5 * len(sizes), 4), squeeze=False)
    return fig, zip(axes[0], sizes)


def plot_encodings(rows, out_dir):
    fig, panels = panels_by_size(rows)
    if not fig:
        return None
    for ax, size in panels:
        for comp in ("tod-tree", "dsrb"):
            for enc, style in (("dense", "-"), ("sparse", "--"), ("auto", ":")):
                pts = sorted((r["ranks"], r["seconds"]) for r in rows if r["size"] == size and r["compositor"] == comp and r["encoding"] == enc)
                if pts:
                    ax.plot([x for x, _ in pts], [1e3 * y for _, y in pts], style, marker="o", label=f"{comp} {enc}")
        ax.set_xscale("log", base=2)
        ax.set_xlabel("simulated ranks (Edison-like dragonfly)")
        ax.set_ylabel("compositing time (ms)")
        ax.set_title(f"{size}², pieces {rows[0]['active_fraction']:.0%} active (modelled)")
        ax.legend(fontsize=7)
    fig.tight_layout()
    return save(fig, os.path.join(out_dir, "encodings.png"), 120)


def plot_tod_tree(rows, platform, tag, out_dir):
    fig, panels = panels_by_size(rows)
    if not fig:
        return None
    for ax, size in panels:
        rs = [r for r in rows if r["size"] == size]
        ps = [r["ranks"] for r in rs]
        for key, label, style in (("tod-tree_s", "TOD-Tree (Edison preset)", "o-"), ("radix-k_s", "radix-k", "s-"),
                                  ("binary-swap_s", "binary swap", "^-"), ("model_integer_s", "eq. 4.4, integer rounds", "k--"),
                                  ("model_s", "eq. 4.4 as printed", "k:")):
            ax.plot(ps, [1e3 * r[key] for r in rs], style, label=label, markersize=4)
        ax.set_xscale("log", base=2)
        ax.set_xlabel("simulated ranks")
        ax.set_ylabel("compositing time (ms)")
        ax.set_title(f"{size}×{size}, {platform}")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    return save(fig, os.path.join(out_dir, f"tod_tree_{platform}_{tag}.png"), 110)


def plot_dsrb(rows, out_dir):
    plt = pyplot()
    if not plt:
        return None
    sources = ["box", "sphere", "combustion"]
    fig, axes = plt.subplots(1, 3, figsize=(15, 4))
    for ax, source in zip(axes, sources):
        for delay, style in (("none", "-"), (None, "--")):
            rs = [r for r in rows if r["source"] == source and ((r["render_delay"] == "none") == (delay == "none"))]
            if not rs:
                continue
            tag = "balanced" if delay == "none" else rs[0]["render_delay"]
            ps = [r["ranks"] for r in rs]
            ax.plot(ps, [1e3 * r["dsrb_s"] for r in rs], "o" + style, label=f"DSRB, {tag}")
            ax.plot(ps, [1e3 * r["tod_tree_s"] for r in rs], "s" + style, label=f"TOD-Tree, {tag}")
        ax.set_xscale("log", base=2)
        ax.set_xlabel("simulated ranks")
        ax.set_ylabel("compositing time after the slowest render (ms)")
        ax.set_title(source)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    return save(fig, os.path.join(out_dir, "dsrb.png"), 110)


def save(fig, path, dpi):
    fig.savefig(path, dpi=dpi)
    inside = os.path.abspath(path).startswith(ROOT + os.sep)
    print(f"wrote {os.path.relpath(path, ROOT) if inside else path}")
    return path


def read(path, text_columns):
    """A study's CSV: numbers as floats (an empty cell, a compositor not run there, as NaN: a gap in
    the plot), ranks and size as ints."""
    with open(path) as f:
        rows = [{k: (v if k in text_columns else float(v) if v else math.nan) for k, v in r.items()} for r in csv.DictReader(f)]
    for r in rows:
        r["size"], r["ranks"] = int(r["size"]), int(r["ranks"])
    return rows


def plot_folders(folders, out_dir):
    """Every plot the CSV files of these result folders give, into out_dir; the paths written."""
    written = []
    csvs = sorted(p for folder in folders for p in glob.glob(os.path.join(folder, "*.csv")))
    for path in (p for p in csvs if os.path.basename(p).startswith("tod_tree_")):
        tag = os.path.basename(path)[len("tod_tree_"):-len(".csv")]
        platform, sizes = tag.split("_", 1)
        written.append(plot_tod_tree(read(path, ("platform", "link_bw", "tod_tree_parameters")), platform, sizes, out_dir))
    dsrb = [r for p in csvs if os.path.basename(p) == "dsrb.csv" for r in read(p, ("source", "render_delay", "link_bw"))]
    if dsrb:
        written.append(plot_dsrb(dsrb, out_dir))
    # Every encodings*.csv (runs side by side, and single runs added by hand) in one plot.
    encodings = [r for p in csvs if os.path.basename(p).startswith("encodings")
                 for r in read(p, ("platform", "link_bw", "compositor", "encoding"))]
    if encodings:
        written.append(plot_encodings(encodings, out_dir))
    return [w for w in written if w]


def main():
    out_dir = sys.argv[1] if len(sys.argv) > 1 else DOCS_IMAGES
    os.makedirs(out_dir, exist_ok=True)
    plot_folders([os.path.join(RESULTS, s) for s in SOURCES], out_dir)


if __name__ == "__main__":
    main()
