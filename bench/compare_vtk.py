#!/usr/bin/python3
"""scrim's CPU ray caster against VTK's vtkFixedPointVolumeRayCastMapper, side by side.

For each case (volume, image size, threads) both renderers get the same volume, transfer
function (grey ramp colour, linear 0→1 opacity over the data range), camera, image size and
sample distance (0.5 × the smallest voxel spacing, in world units). The two are run in turn,
round after round, so that drift in the machine's speed hits both; the script prints each
renderer's median frame time and the median of the per-round ratios VTK/scrim.

  /usr/bin/python3 bench/compare_vtk.py [--rounds 5] [--frames 7] [--sizes 512,1024]
      [--threads 1,2] [--volumes neghip,stent,combustion] [--json out.json]
      [--baseline OTHER/raycast_bench] [--oneshot] [--session]

--baseline also times another build's raycast_bench in every round (an A/B of two versions of
scrim, interleaved with VTK); --oneshot also times the one-shot `scrim render` of the same scene
(its --timings frame_s: from the loaded volume to the final image, the frame a user waits for)
against VTK's warm frames; --session also times warm frames of one loaded session (`scrim render
--frames N --orbit 0`: the same view again and again, each frame's --timings frame_s, the first
left out) against VTK's warm frames.

Needs build/bin/raycast_bench (the release build) and python3-vtk9 + xvfb (scripts/setup).
Results: what it prints and every case (cases.json) go into a new bench/results/<date>_compare-vtk/
with its manifest.md, or into --out DIR; --json FILE writes the cases there too.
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
BENCH = os.path.join(ROOT, "build", "bin", "raycast_bench")
SCRIM = os.path.join(ROOT, "build", "bin", "scrim")
VOLUMES = {
    "neghip": os.path.join(ROOT, "data", "neghip", "neghip.nhdr"),
    "stent": os.path.join(ROOT, "data", "stent", "stent.nhdr"),
    "headsq": os.path.join(ROOT, "data", "headsq", "quarter.nhdr"),
    "combustion": "synthetic:combustion",
}
SMALLEST_SPACING = {"headsq": 1.5}


def scrim_run(volume, size, threads, frames, skip, extra=(), bench=BENCH):
    cmd = [bench, volume, "--size", f"{size}x{size}", "--threads", str(threads), "--frames", str(frames)] + (["--no-skip"] if not skip else []) + list(extra)
    return json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)


def oneshot_run(volume, size, threads, extra, tmp):
    """frame_s of one `scrim render` of the benchmark's scene (orbit azimuth 0, elevation 0)."""
    timings = os.path.join(tmp, "oneshot.json")
    cmd = [SCRIM, "render", volume, "--azimuth", "0", "--elevation", "0", "--tf", "Grayscale", "--opacity", "ramp",
           "--size", f"{size}x{size}", "--threads", str(threads), "-o", os.path.join(tmp, "oneshot.png"),
           "--timings", timings] + list(extra)
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    with open(timings) as f:
        return json.load(f)["frame_s"]


def session_run(volume, size, threads, frames, extra, tmp):
    """The median frame_s of a warm session's frames 2..frames+1 (the benchmark's scene, again and again)."""
    timings, out = os.path.join(tmp, "session.json"), os.path.join(tmp, "session-frames")
    subprocess.run(["rm", "-rf", out], check=True)
    cmd = [SCRIM, "render", volume, "--azimuth", "0", "--elevation", "0", "--tf", "Grayscale", "--opacity", "ramp",
           "--size", f"{size}x{size}", "--threads", str(threads), "--frames", str(frames + 1), "--orbit", "0",
           "-o", out, "--timings", timings] + list(extra)
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    with open(timings) as f:
        return statistics.median(t["frame_s"] for t in json.load(f)["frames"][1:])


def vtk_run(volume_args, size, threads, frames, camera, sample_distance):
    c = camera
    cmd = ["xvfb-run", "-a", "/usr/bin/python3", os.path.join(ROOT, "bench", "vtk_raycast.py")] + volume_args + [
        "--size", f"{size}x{size}", "--sample-distance", str(sample_distance), "--threads", str(threads),
        "--frames", str(frames), "--eye", ",".join(map(str, c["eye"])), "--at", ",".join(map(str, c["at"])),
        "--up", ",".join(map(str, c["up"])), "--fov", str(c["fov"])]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out[out.index("{"):])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--frames", type=int, default=7)
    ap.add_argument("--sizes", default="512,1024")
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--volumes", default="neghip,stent,combustion")
    ap.add_argument("--json")
    ap.add_argument("--baseline", help="another build's raycast_bench, timed in every round too")
    ap.add_argument("--oneshot", action="store_true", help="also time one-shot `scrim render` frames")
    ap.add_argument("--session", action="store_true", help="also time a warm session's frames (scrim render --frames)")
    run_folder.add_options(ap, "compare-vtk")
    args = ap.parse_args()
    run_folder.refuse_tracked(args.json, args.force)
    folder = run_folder.RunFolder("compare-vtk", args.out, args.force)
    folder.tee("output.txt", "what the script printed: one line per volume, size and thread count (scrim with and "
                             "without empty-space skipping, VTK, VTK over scrim)")
    tmp = tempfile.mkdtemp(prefix="scrim-vtk-")
    rows = []
    for name in args.volumes.split(","):
        volume = VOLUMES[name]
        step_world = 0.5 * SMALLEST_SPACING.get(name, 1.0)
        # scrim's steps are in units of the smallest spacing; VTK's in world units.
        scrim_extra = ["--step", str(step_world / SMALLEST_SPACING.get(name, 1.0))]
        probe = scrim_run(volume, 64, 1, 1, True, scrim_extra)
        if volume.startswith("synthetic:"):
            raw = os.path.join(tmp, name + ".raw")
            scrim_run(volume, 64, 1, 1, True, scrim_extra + ["--dump-raw", raw])
            vtk_volume = [raw, "--raw-dims", ",".join(map(str, probe["dims"])), "--raw-type", probe["type"]]
        else:
            vtk_volume = [volume]
        for size in map(int, args.sizes.split(",")):
            for threads in map(int, args.threads.split(",")):
                ours, ours_noskip, theirs, ratios = [], [], [], []
                base, base_ratios, oneshot, oneshot_ratios = [], [], [], []
                warm, warm_ratios = [], []
                for _ in range(args.rounds):
                    a = scrim_run(volume, size, threads, args.frames, True, scrim_extra)
                    b = vtk_run(vtk_volume, size, threads, args.frames, a["camera"], step_world)
                    c = scrim_run(volume, size, threads, args.frames, False, scrim_extra)
                    ours.append(a["median_s"])
                    ours_noskip.append(c["median_s"])
                    theirs.append(b["median_s"])
                    ratios.append(b["median_s"] / a["median_s"])
                    if args.baseline:
                        d = scrim_run(volume, size, threads, args.frames, True, scrim_extra, args.baseline)
                        base.append(d["median_s"])
                        base_ratios.append(d["median_s"] / a["median_s"])
                    if args.oneshot:
                        o = oneshot_run(volume, size, threads, scrim_extra, tmp)
                        oneshot.append(o)
                        oneshot_ratios.append(b["median_s"] / o)
                    if args.session:
                        w = session_run(volume, size, threads, args.frames, scrim_extra, tmp)
                        warm.append(w)
                        warm_ratios.append(b["median_s"] / w)
                row = {"volume": name, "size": size, "threads": threads, "rounds": args.rounds,
                       "scrim_median_s": statistics.median(ours), "scrim_noskip_median_s": statistics.median(ours_noskip),
                       "vtk_median_s": statistics.median(theirs), "vtk_over_scrim": statistics.median(ratios),
                       "scrim_samples_per_s": a["samples_per_s"]}
                extra_text = ""
                if args.baseline:
                    row.update(baseline_median_s=statistics.median(base), baseline_over_scrim=statistics.median(base_ratios))
                    extra_text += (f"  baseline {1e3 * row['baseline_median_s']:7.1f} ms "
                                   f"(baseline/scrim {row['baseline_over_scrim']:.2f})")
                if args.oneshot:
                    row.update(oneshot_frame_median_s=statistics.median(oneshot),
                               vtk_over_oneshot=statistics.median(oneshot_ratios))
                    extra_text += (f"  one-shot frame {1e3 * row['oneshot_frame_median_s']:7.1f} ms "
                                   f"(VTK warm/one-shot {row['vtk_over_oneshot']:.2f})")
                if args.session:
                    row.update(session_frame_median_s=statistics.median(warm),
                               vtk_over_session=statistics.median(warm_ratios))
                    extra_text += (f"  session frame {1e3 * row['session_frame_median_s']:7.1f} ms "
                                   f"(VTK warm/session warm {row['vtk_over_session']:.2f})")
                rows.append(row)
                print(f"{name:10s} {size:5d}² {threads} thr  scrim {1e3 * row['scrim_median_s']:7.1f} ms "
                      f"(no skip {1e3 * row['scrim_noskip_median_s']:7.1f})  VTK {1e3 * row['vtk_median_s']:7.1f} ms  "
                      f"VTK/scrim {row['vtk_over_scrim']:.2f}" + extra_text, flush=True)
    for path in [folder.file("cases.json", "every case: scrim's and VTK's median frame times over the rounds, the "
                                           "median of the per-round ratios VTK / scrim, scrim's samples per second")] + \
            ([args.json] if args.json else []):
        with open(path, "w") as f:
            json.dump(rows, f, indent=2)


if __name__ == "__main__":
    sys.exit(main())
