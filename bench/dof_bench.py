#!/usr/bin/env python3
"""Depth of field (issue 6): how long each way of rendering a frame takes, and how close the
slice-based method comes to the thin-lens reference.

  /usr/bin/python3 bench/dof_bench.py [--volume data/headsq/quarter.nhdr] [--tf CT-Bone]
      [--sizes 512,1024] [--runs 3] [--lens 16,64] [--reference 256] [--json out.json]

Times: `scrim render --timings` frame_s (from loaded data to the final image; the volume load
and the PNG write are left out), for plain ray casting, view-aligned slices, slices with
depth of field, and the thin-lens reference with N lens samples; the modes alternate run by run
and each figure is the median over the runs, the ratio dof / slices the median of the per-run
ratios. Quality: PSNR and SSIM (luminance over black, Gaussian window σ = 1.5) of the
slice-based image against the thin-lens reference with --reference samples, for a table of
apertures (× the default) and focal depths (fractions of the volume's depth range), at the
first size.

Results: what it prints and every figure (results.json) go into a new
bench/results/<date>_dof-bench/ with its manifest.md, or into --out DIR; --json FILE too.
"""
import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile

import numpy as np
from scipy.ndimage import gaussian_filter

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import run_folder  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIM = os.path.join(HERE, "..", "build", "bin", "scrim")


def render(args, out_dir, name):
    out = os.path.join(out_dir, name + ".npy")
    timings = os.path.join(out_dir, name + ".json")
    cmd = [SCRIM, "render"] + args + ["-o", out, "--timings", timings]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"failed: {' '.join(cmd)}\n{r.stdout}{r.stderr}")
    with open(timings) as f:
        t = json.load(f)
    return t["frame_s"], out, r.stdout


def luminance(img):
    rgb = img[..., :3]  # premultiplied: over black as it is
    return 0.2126 * rgb[..., 0] + 0.7152 * rgb[..., 1] + 0.0722 * rgb[..., 2]


def psnr(a, b):
    mse = float(np.mean((a - b) ** 2))
    return float("inf") if mse == 0 else 10 * np.log10(1.0 / mse)


def ssim(a, b):
    x, y = luminance(a).astype(np.float64), luminance(b).astype(np.float64)
    c1, c2 = (0.01) ** 2, (0.03) ** 2
    mx, my = gaussian_filter(x, 1.5), gaussian_filter(y, 1.5)
    sxx = gaussian_filter(x * x, 1.5) - mx * mx
    syy = gaussian_filter(y * y, 1.5) - my * my
    sxy = gaussian_filter(x * y, 1.5) - mx * my
    s = ((2 * mx * my + c1) * (2 * sxy + c2)) / ((mx * mx + my * my + c1) * (sxx + syy + c2))
    return float(np.mean(s))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--volume", default=os.path.join(HERE, "..", "data", "headsq", "quarter.nhdr"))
    ap.add_argument("--tf", default="CT-Bone")
    ap.add_argument("--sizes", default="512,1024")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--lens", default="16,64", help="thin-lens sample counts to time")
    ap.add_argument("--reference", type=int, default=256, help="lens samples of the quality reference")
    ap.add_argument("--no-quality", action="store_true", help="times only")
    ap.add_argument("--json")
    run_folder.add_options(ap, "dof-bench")
    args = ap.parse_args()
    run_folder.refuse_tracked(args.json, args.force)
    args.folder = run_folder.RunFolder("dof-bench", args.out, args.force)
    args.folder.tee("output.txt", "what the script printed: per size each mode's median time and dof / slices; per "
                                  "aperture and focal depth PSNR and SSIM against the thin-lens reference")
    base = [args.volume, "--tf", args.tf]
    results = {"timing": [], "quality": []}
    with tempfile.TemporaryDirectory() as tmp:
        for size in map(int, args.sizes.split(",")):
            common = base + ["--size", f"{size}x{size}"]
            modes = [("ray casting", []), ("slices", ["--renderer", "slice"]), ("slices + dof", ["--dof"])]
            modes += [(f"thin lens N={n}", ["--dof-reference", str(n)]) for n in map(int, args.lens.split(","))]
            times = {name: [] for name, _ in modes}
            ratios = []
            for run in range(args.runs):
                this = {}
                for name, extra in modes:
                    this[name], _, _ = render(common + extra, tmp, "t")
                    times[name].append(this[name])
                ratios.append(this["slices + dof"] / this["slices"])
            row = {"size": size, "median_s": {k: statistics.median(v) for k, v in times.items()},
                   "dof_over_slices": statistics.median(ratios), "ratios": ratios}
            results["timing"].append(row)
            print(f"{size}²: " + ", ".join(f"{k} {1e3 * v:.0f} ms" for k, v in row["median_s"].items()) +
                  f"; dof / slices {row['dof_over_slices']:.2f} (runs {' '.join(f'{r:.2f}' for r in ratios)})",
                  flush=True)

        if args.no_quality:
            return finish(args, results)
        size = int(args.sizes.split(",")[0])
        common = base + ["--size", f"{size}x{size}", "--ert-threshold", "1"]
        # The volume's depth range and the default aperture, from one run that prints them.
        _, _, text = render(common + ["--dof"], tmp, "probe")
        default_aperture = float(re.search(r"aperture ([0-9.e+-]+) \(default\)", text).group(1))
        focal_mid = float(re.search(r"focal depth ([0-9.e+-]+)", text).group(1))
        sweep = subprocess.run([SCRIM, "sweep"] + base + ["--size", "16x16", "--frames", "2", "--out",
                                                         os.path.join(tmp, "probe-sweep")],
                               capture_output=True, text=True)
        near, far = map(float, re.search(r"focal depth ([0-9.e+-]+) → ([0-9.e+-]+)", sweep.stdout).groups())
        for scale in (0.5, 1.0, 2.0):
            aperture = default_aperture * scale
            for fraction in (0.25, 0.5, 0.75):
                depth = near + fraction * (far - near)
                lens = ["--aperture", f"{aperture:.6g}", "--focus-depth", f"{depth:.6g}"]
                t_ref, ref_path, _ = render(common + lens + ["--dof-reference", str(args.reference)], tmp, "ref")
                ref = np.load(ref_path)
                t_dof, dof_path, _ = render(common + lens + ["--dof"], tmp, "dof")
                _, none_path, _ = render(common + ["--renderer", "slice"], tmp, "none")
                _, half_path, _ = render(common + lens + ["--dof-reference", str(args.reference // 4)], tmp, "half")
                dof, none, half = np.load(dof_path), np.load(none_path), np.load(half_path)
                q = {"aperture": aperture, "aperture_scale": scale, "focal_depth": depth, "depth_fraction": fraction,
                     "psnr_dof": psnr(dof, ref), "ssim_dof": ssim(dof, ref),
                     "psnr_no_dof": psnr(none, ref), "ssim_no_dof": ssim(none, ref),
                     "psnr_reference_quarter": psnr(half, ref), "dof_s": t_dof, "reference_s": t_ref}
                results["quality"].append(q)
                print(f"aperture {aperture:.4g} (x{scale}), focus at {fraction:.2f} of the depth ({depth:.4g}): "
                      f"slice-based PSNR {q['psnr_dof']:.1f} dB SSIM {q['ssim_dof']:.4f}; no dof {q['psnr_no_dof']:.1f} dB "
                      f"SSIM {q['ssim_no_dof']:.4f}; thin lens N={args.reference // 4} {q['psnr_reference_quarter']:.1f} dB; "
                      f"time {1e3 * t_dof:.0f} ms vs {1e3 * t_ref:.0f} ms", flush=True)
    finish(args, results)


def finish(args, results):
    for path in [args.folder.file("results.json", "`timing`: per size each mode's median and the dof / slices ratios; "
                                                  "`quality`: per aperture and focal depth PSNR, SSIM and times")] + \
            ([args.json] if args.json else []):
        with open(path, "w") as f:
            json.dump(results, f, indent=2)


if __name__ == "__main__":
    main()
