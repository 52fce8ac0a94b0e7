#!/usr/bin/env python3
"""Runs icet_probe on ParaView's IceT and on scrim's drop-in and checks that they agree.

    compare_with_icet.py --probe BIN --icet DIR --ours DIR --ranks P [--mpiexec mpirun]

Both runs use the same probe binary; LD_LIBRARY_PATH picks the libraries. Every line of every
rank's transcript must be the same in both, except image lines: those name files that are
compared pixel by pixel — bytes within the tolerance the probe wrote down, floats within 1e-5,
depths exactly. Exits 1 and names the first difference when they disagree.
"""
import argparse
import os
import subprocess
import sys
import tempfile

import numpy as np


def run(probe, libs, ranks, mpiexec, out):
    env = dict(os.environ)
    env["LD_LIBRARY_PATH"] = libs + (":" + env["LD_LIBRARY_PATH"] if env.get("LD_LIBRARY_PATH") else "")
    cmd = [mpiexec, "--oversubscribe", "--bind-to", "none", "-np", str(ranks), "-x", "LD_LIBRARY_PATH", probe, out]
    done = subprocess.run(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=300,
                          stdin=subprocess.DEVNULL)
    if done.returncode != 0:
        sys.exit(f"icet_probe failed with the libraries in {libs} (exit {done.returncode}):\n{done.stdout[-4000:]}")


def compare_images(a_dir, b_dir, fields, where):
    """fields: the image line's words after 'image NAME'. Returns a message, or None."""
    words = dict(zip(fields[2::2], fields[3::2]))
    stem, tolerance = words["file"], int(words["tolerance"])
    color, depth = int(words["color"]), int(words["depth"])
    problems = []
    if color == 0xC001:  # RGBA ubyte
        a = np.fromfile(os.path.join(a_dir, stem + ".ubyte"), np.uint8).astype(int)
        b = np.fromfile(os.path.join(b_dir, stem + ".ubyte"), np.uint8).astype(int)
        d = np.abs(a - b)
        if d.size and d.max() > tolerance:
            i = int(np.argmax(d))
            problems.append(f"bytes differ by {d.max()} > {tolerance} (pixel {i // 4}, channel {i % 4}: IceT {a[i]}, "
                            f"scrim {b[i]}; {int((d > tolerance).sum())} values)")
    elif color != 0xC000:
        a = np.fromfile(os.path.join(a_dir, stem + ".float"), np.float32)
        b = np.fromfile(os.path.join(b_dir, stem + ".float"), np.float32)
        d = np.abs(a - b)
        if d.size and d.max() > 1e-5:
            i = int(np.argmax(d))
            problems.append(f"floats differ by {d.max():.3g} (value {i}: IceT {a[i]}, scrim {b[i]})")
    if depth == 0xD001:
        a = np.fromfile(os.path.join(a_dir, stem + ".depth"), np.float32)
        b = np.fromfile(os.path.join(b_dir, stem + ".depth"), np.float32)
        if not np.array_equal(a, b):
            i = int(np.argmax(a != b))
            problems.append(f"depths differ (pixel {i}: IceT {a[i]}, scrim {b[i]})")
    return f"{where}: {'; '.join(problems)}" if problems else None


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--probe", required=True)
    p.add_argument("--icet", required=True, help="folder of ParaView's libvtkIceT*-pv5.11.so.1")
    p.add_argument("--ours", required=True, help="folder of scrim's drop-in libraries")
    p.add_argument("--ranks", type=int, required=True)
    p.add_argument("--mpiexec", default="mpirun")
    a = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        icet_dir, ours_dir = os.path.join(tmp, "icet"), os.path.join(tmp, "scrim")
        os.mkdir(icet_dir)
        os.mkdir(ours_dir)
        run(a.probe, a.icet, a.ranks, a.mpiexec, icet_dir)
        run(a.probe, a.ours, a.ranks, a.mpiexec, ours_dir)
        failures, images, lines = [], 0, 0
        for rank in range(a.ranks):
            name = f"transcript.{rank}.txt"
            ref = open(os.path.join(icet_dir, name)).read().splitlines()
            got = open(os.path.join(ours_dir, name)).read().splitlines()
            if len(ref) != len(got):
                failures.append(f"rank {rank}: {len(ref)} lines from IceT, {len(got)} from scrim")
            for n, (x, y) in enumerate(zip(ref, got), 1):
                lines += 1
                xs, ys = x.split(), y.split()
                if xs[:1] == ["image"] and ys[:1] == ["image"] and xs[:2] == ys[:2] and "file" in xs:
                    if xs[2:-4] != ys[2:-4] or "file" not in ys:
                        failures.append(f"rank {rank}, line {n}: IceT '{x}' / scrim '{y}'")
                        continue
                    images += 1
                    m = compare_images(icet_dir, ours_dir, xs[1:], f"rank {rank}, image {xs[1]}")
                    if m:
                        failures.append(m)
                elif x != y:
                    failures.append(f"rank {rank}, line {n}:\n  IceT:  {x}\n  scrim: {y}")
        if failures:
            print(f"scrim's IceT disagrees with ParaView's IceT on {a.ranks} rank(s), {len(failures)} difference(s):")
            for f in failures[:20]:
                print(" ", f)
            sys.exit(1)
        print(f"{a.ranks} rank(s): {lines} transcript lines and {images} images agree with ParaView's IceT")


if __name__ == "__main__":
    main()
