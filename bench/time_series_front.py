#!/usr/bin/env python3
"""A time series for the movie benchmark (BENCHMARKS.md, "Time series"): STEPS steps of an N³
float32 field, a combustion-like front — a wrinkled flame sheet that sweeps through the box
along z, with hot burnt gas behind it and small-scale turbulence on the sheet — as raw NRRD
files DIR/front_0000.nrrd, ... (every step 64 MiB at N = 256).

    /usr/bin/python3 bench/time_series_front.py DIR [--steps 100] [--size 256]
"""
import argparse
import os

import numpy as np


def step_field(t, steps, n):
    z, y, x = np.meshgrid(*(np.linspace(0, 1, n, dtype=np.float32),) * 3, indexing="ij")
    phase = 2 * np.pi * t / steps
    # The sheet's height over (x, y): a slow sweep from z = 0.1 to 0.9 with moving wrinkles.
    sheet = (0.1 + 0.8 * t / max(1, steps - 1) + 0.05 * np.sin(6 * np.pi * x[0] + phase) * np.cos(4 * np.pi * y[0] - phase)
             + 0.02 * np.sin(17 * np.pi * (x[0] + y[0]) + 3 * phase))
    d = (z - sheet[None, :, :]) / 0.02
    burnt = 0.5 * (1 - np.tanh(d))  # 1 behind the front, 0 ahead of it
    flame = np.exp(-d * d)  # the reaction zone
    turbulence = 0.3 * np.sin(23 * np.pi * x + phase) * np.sin(19 * np.pi * y) * np.sin(29 * np.pi * z - phase)
    return (burnt * (0.6 + 0.2 * turbulence) + flame * (1 + turbulence)).astype("<f4")


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("dir")
    p.add_argument("--steps", type=int, default=100)
    p.add_argument("--size", type=int, default=256)
    a = p.parse_args()
    os.makedirs(a.dir, exist_ok=True)
    n = a.size
    header = (f"NRRD0004\ntype: float\ndimension: 3\nsizes: {n} {n} {n}\nspacings: 1 1 1\n"
              "encoding: raw\nendian: little\n\n").encode()
    for t in range(a.steps):
        path = os.path.join(a.dir, f"front_{t:04d}.nrrd")
        with open(path + ".part", "wb") as f:
            f.write(header)
            f.write(step_field(t, a.steps, n).tobytes())
        os.replace(path + ".part", path)
    print(f"wrote {a.steps} steps of {n}³ float32 to {a.dir}/front_%04d.nrrd")


if __name__ == "__main__":
    main()
