"""Running scrim: `render`, `sweep` and `info`, one process at a time, with a render cache.

Every output file gets a sidecar `FILE.args.json` holding the exact command; a file whose
sidecar matches the command is not rendered again (re-running the generator after changing
one dataset re-renders only that dataset).
"""
from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import tempfile

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DEFAULT_SCRIM = os.path.join(REPO, "build", "bin", "scrim")


class ScrimError(RuntimeError):
    pass


class Scrim:
    def __init__(self, binary: str | None = None, log=None):
        self.binary = binary or os.environ.get("SCRIM", DEFAULT_SCRIM)
        if not (os.path.isfile(self.binary) and os.access(self.binary, os.X_OK)):
            raise ScrimError(f"scrim executable '{self.binary}' not found; build it (cmake --build --preset release) "
                             "or give --scrim PATH / SCRIM=PATH")
        self.log = log or (lambda msg: None)
        self.renders = 0
        self.cached = 0

    def _run(self, args, cwd=None):
        proc = subprocess.run([self.binary, *args], capture_output=True, text=True, cwd=cwd or REPO)
        if proc.returncode != 0:
            raise ScrimError(f"scrim {' '.join(args)} failed (exit {proc.returncode}):\n{proc.stderr.strip()}")
        return proc

    def info(self, volume: str, extra=()) -> dict:
        out = self._run(["info", volume, *extra]).stdout
        info = {}
        m = re.search(r"^dims:\s+(\d+) x (\d+) x (\d+)", out, re.M)
        info["dims"] = [int(x) for x in m.groups()]
        m = re.search(r"^spacing:\s+(\S+) (\S+) (\S+)", out, re.M)
        info["spacing"] = [float(x) for x in m.groups()]
        m = re.search(r"^bounds:\s+\[(\S+), (\S+)\] x \[(\S+), (\S+)\] x \[(\S+), (\S+)\]", out, re.M)
        b = [float(x) for x in m.groups()]
        info["bounds"] = [[b[0], b[2], b[4]], [b[1], b[3], b[5]]]
        m = re.search(r"^range:\s+(\S+) \.\. (\S+)", out, re.M)
        info["range"] = [float(m.group(1)), float(m.group(2))]
        return info

    @staticmethod
    def _fresh(path, command):
        side = path + ".args.json"
        if not os.path.exists(path) or not os.path.exists(side):
            return False
        try:
            with open(side) as f:
                return json.load(f) == command
        except (OSError, ValueError):
            return False

    @staticmethod
    def _stamp(path, command, stderr=""):
        with open(path + ".args.json", "w") as f:
            json.dump(command, f)
        if stderr:
            with open(path + ".log", "w") as f:
                f.write(stderr)

    def render(self, args, out: str) -> str:
        """`scrim render ARGS -o OUT`; returns scrim's messages (stderr), cached or new."""
        command = ["render", *args]
        if self._fresh(out, command):
            self.cached += 1
            log = out + ".log"
            return open(log).read() if os.path.exists(log) else ""
        os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
        self.log(f"  render {os.path.relpath(out)}")
        proc = self._run([*command, "-o", os.path.abspath(out)])
        self.renders += 1
        self._stamp(out, command, proc.stderr + proc.stdout)
        return proc.stderr + proc.stdout

    def render_array(self, args, out_npy: str) -> np.ndarray:
        self.render(args, out_npy)
        return np.load(out_npy)

    def sweep(self, args, out_video: str, frames: int, fps: float, video_format="webm", keep_poster=True) -> dict:
        """`scrim sweep ARGS` into PNG frames, then one video (webm: VP8, or mp4: H.264) by ffmpeg.

        Returns {near, far, aperture, frames, fps, duration_s, poster}."""
        command = ["sweep", *args, "--frames", str(frames), "--fps", repr(float(fps)), "video:" + video_format]
        meta_path = out_video + ".meta.json"
        if self._fresh(out_video, command) and os.path.exists(meta_path):
            self.cached += 1
            with open(meta_path) as f:
                return json.load(f)
        if shutil.which("ffmpeg") is None:
            raise ScrimError("ffmpeg is needed for the sweep videos (apt-get install ffmpeg)")
        os.makedirs(os.path.dirname(os.path.abspath(out_video)), exist_ok=True)
        self.log(f"  sweep  {os.path.relpath(out_video)} ({frames} frames)")
        with tempfile.TemporaryDirectory(dir=os.path.dirname(os.path.abspath(out_video))) as tmp:
            frames_dir = os.path.join(tmp, "frames")
            proc = self._run(["sweep", *args, "--frames", str(frames), "--fps", repr(float(fps)), "--out", frames_dir])
            m = re.search(r"focal depth (\S+) → (\S+) → \S+, aperture (\S+)", proc.stdout)
            if not m:
                raise ScrimError(f"scrim sweep printed no focal-depth range:\n{proc.stdout}")
            near, far, aperture = (float(x) for x in m.groups())
            pattern = os.path.join(frames_dir, "frame_%04d.png")
            if video_format == "webm":
                codec = ["-c:v", "libvpx", "-b:v", "0", "-crf", "4", "-qmin", "0", "-qmax", "10", "-auto-alt-ref", "0"]
            elif video_format == "mp4":
                codec = ["-c:v", "libx264", "-crf", "12", "-pix_fmt", "yuv420p", "-movflags", "+faststart"]
            else:
                raise ScrimError(f"video format '{video_format}': choose webm or mp4")
            tmp_video = os.path.join(tmp, "video." + video_format)
            ff = subprocess.run(["ffmpeg", "-y", "-loglevel", "error", "-framerate", repr(float(fps)), "-i", pattern,
                                 "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", *codec, "-an", tmp_video],
                                capture_output=True, text=True)
            if ff.returncode != 0:
                raise ScrimError(f"ffmpeg failed making {out_video}:\n{ff.stderr}")
            os.replace(tmp_video, out_video)
            poster = None
            if keep_poster:
                poster = os.path.splitext(out_video)[0] + "_poster.png"
                shutil.copyfile(os.path.join(frames_dir, "frame_0000.png"), poster)
        self.renders += 1
        meta = {"near": near, "far": far, "aperture": aperture, "frames": frames, "fps": fps,
                "duration_s": frames / fps, "poster": poster}
        with open(meta_path, "w") as f:
            json.dump(meta, f)
        self._stamp(out_video, command, proc.stderr + proc.stdout)
        return meta


def focal_depth_of(messages: str):
    m = re.search(r"focal depth (\S+)", messages)
    return float(m.group(1)) if m else None


def sweep_times(depth, near, far, frames, fps):
    """When the sweep's focal plane (front -> back -> front over `frames` frames, scrim's
    triangle wave u = 1 - |1 - 2 i / (frames - 1)|) is nearest `depth`: the two frame times, s."""
    u = (depth - near) / max(far - near, 1e-12)
    u = min(max(u, 0.0), 1.0)
    i1 = u * (frames - 1) / 2
    i2 = (frames - 1) - i1
    return [round(i1) / fps, round(i2) / fps]
