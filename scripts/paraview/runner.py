"""Runs an unchanged ParaView's pvbatch under mpirun on a scene, with ParaView's own IceT or with
scrim's drop-in (src/icet_dropin, picked by LD_LIBRARY_PATH), headless under Xvfb. Shared by
scripts/paraview-check and bench/paraview_composite.py."""
import json
import os
import shutil
import signal
import statistics
import subprocess
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCENE = os.path.join(ROOT, "scripts", "paraview", "scene.py")
DROPIN = os.path.join(ROOT, "build", "icet-dropin")


class Unavailable(Exception):
    """ParaView (or what it needs) is not installed here."""


def find_paraview():
    """(pvbatch, PYTHONPATH entry or None). Raises Unavailable saying what is missing."""
    pvbatch = shutil.which("pvbatch")
    if not pvbatch:
        raise Unavailable("pvbatch (Debian's paraview package) is not installed; scripts/setup installs it")
    if not shutil.which("Xvfb"):
        raise Unavailable("Xvfb (Debian's xvfb package) is not installed; scripts/setup installs it")
    if os.path.exists("/usr/lib/python3/dist-packages/paraview/simple.py"):
        return pvbatch, None
    unpacked = os.path.join(ROOT, ".deps", "paraview", "usr", "lib", "python3", "dist-packages")
    if os.path.exists(os.path.join(unpacked, "paraview", "simple.py")):
        return pvbatch, unpacked
    raise Unavailable("ParaView's Python modules (python3-paraview) are missing; scripts/setup unpacks them into "
                      ".deps/paraview")


def version(pvbatch):
    out = subprocess.run([pvbatch, "--version"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                         timeout=60, stdin=subprocess.DEVNULL).stdout
    return out.strip().splitlines()[-1] if out.strip() else "pvbatch"


class Xvfb:
    """A private X server (-noreset: pvbatch's ranks connect and disconnect one after another)."""

    def __enter__(self):
        read, write = os.pipe()
        self.process = subprocess.Popen(["Xvfb", "-displayfd", str(write), "-noreset", "-nolisten", "tcp", "-screen", "0",
                                         "2560x2560x24"], pass_fds=(write,), stdout=subprocess.DEVNULL,
                                        stderr=subprocess.DEVNULL)
        os.close(write)
        with os.fdopen(read) as f:
            number = f.readline().strip()
        if not number:
            self.process.kill()
            raise Unavailable("Xvfb did not start")
        self.display = ":" + number
        return self

    def __exit__(self, *exc):
        self.process.send_signal(signal.SIGTERM)
        try:
            self.process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.process.kill()


class Run:
    """One scene of a pvbatch run: the image rank 0 saved and every rank's timers per frame."""

    def __init__(self, folder, scene, ranks):
        self.image = os.path.join(folder, f"{scene}.png")
        self.timers = [json.load(open(os.path.join(folder, f"{scene}.timers.{r}.json"))) for r in range(ranks)]

    def composite(self, who="critical"):
        """Median over frames of ParaView's COMPOSITE timer. critical: on the rank that rendered
        longest that frame, which waits for no other rank's render (IceT counts the wait for
        slower renders as compositing); display: on rank 0."""
        values = []
        for frame in range(len(self.timers[0])):
            ranks = [t[frame] for t in self.timers]
            chosen = ranks[0] if who == "display" else max(ranks, key=lambda t: t["RENDER"])
            values.append(chosen["COMPOSITE"])
        return statistics.median(values)

    def median(self, timer, rank=0):
        return statistics.median(f[timer] for f in self.timers[rank])


def run(pvbatch, pythonpath, display, scenes, ranks, size, frames, dropin, timeout, compositor=None, mpiexec="mpirun"):
    """Runs the scenes in one pvbatch; dropin: the drop-in's folder, or None for ParaView's own
    IceT. Returns {scene: Run} and the run's folder."""
    label = f"{','.join(scenes)} on {ranks} ranks with {'scrim' if dropin else 'ParaView'}'s IceT"
    folder = tempfile.mkdtemp(prefix=f"paraview-{ranks}-{'scrim' if dropin else 'icet'}-")
    env = dict(os.environ, DISPLAY=display, OMP_NUM_THREADS=os.environ.get("OMP_NUM_THREADS", "1"),
               LP_NUM_THREADS=os.environ.get("LP_NUM_THREADS", "1"), OMPI_ALLOW_RUN_AS_ROOT="1",
               OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", OMPI_MCA_rmaps_base_oversubscribe="1")
    if pythonpath:
        env["PYTHONPATH"] = pythonpath + (":" + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    env.pop("LD_LIBRARY_PATH", None)
    if dropin:
        env["LD_LIBRARY_PATH"] = dropin
    if compositor:
        env["SCRIM_ICET_COMPOSITOR"] = compositor
    # The dynamic loader says which IceT each process loaded (one file per process).
    env["LD_DEBUG"] = "libs"
    env["LD_DEBUG_OUTPUT"] = os.path.join(folder, "loader")
    cmd = [mpiexec, "--oversubscribe", "--bind-to", "none", "-np", str(ranks)]
    for var in ["DISPLAY", "PYTHONPATH", "LD_LIBRARY_PATH", "SCRIM_ICET_COMPOSITOR", "OMP_NUM_THREADS", "LP_NUM_THREADS",
                "LD_DEBUG", "LD_DEBUG_OUTPUT"]:
        if var in env:
            cmd += ["-x", var]
    cmd += [pvbatch, "--symmetric", SCENE, "--scenes", ",".join(scenes), "--size", str(size), "--frames", str(frames),
            "--out", folder]
    try:
        done = subprocess.run(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                              timeout=timeout, stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired:
        raise RuntimeError(f"pvbatch ({label}) did not finish in {timeout} s (a hang?); its folder is {folder}")
    if done.returncode != 0 or not all(os.path.exists(os.path.join(folder, f"{s}.png")) for s in scenes):
        raise RuntimeError(f"pvbatch ({label}) failed (exit {done.returncode}):\n{done.stdout[-3000:]}")
    if dropin and "ICET" in done.stdout and "ERROR" in done.stdout:
        raise RuntimeError(f"scrim's IceT reported errors under pvbatch:\n{done.stdout[-3000:]}")
    loaded = loaded_icet(folder)
    want = os.path.realpath(dropin) if dropin else None
    if len(loaded) < ranks or any((os.path.dirname(os.path.realpath(path)) == want) != bool(dropin) for path in loaded):
        raise RuntimeError(f"pvbatch ({label}) loaded {sorted(set(loaded))} as libvtkIceTCore")
    return {s: Run(folder, s, ranks) for s in scenes}, folder


def loaded_icet(folder):
    """The libvtkIceTCore every pvbatch process initialised, from the loader's log files."""
    paths = []
    for name in os.listdir(folder):
        if not name.startswith("loader."):
            continue
        for line in open(os.path.join(folder, name), errors="replace"):
            if "calling init:" in line and "libvtkIceTCore-pv5.11.so" in line:
                paths.append(line.split("calling init:", 1)[1].strip())
    return paths


def wait_while_quiet(flag="/work/QUIET"):
    """Benchmarks pause while another benchmark on this shared machine asks for quiet."""
    while os.path.exists(flag):
        time.sleep(30)


def remove(folder):
    shutil.rmtree(folder, ignore_errors=True)
