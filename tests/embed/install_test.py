#!/usr/bin/env python3
"""The installed scrim, as a simulation code uses it (issue 38):

  1. `cmake --install BUILD --prefix TMP` puts the libraries (libscrim.so with its SONAME,
     libscrim.a), the headers, the scrim command, the CMake package, the pkg-config files and
     the Fortran module there;
  2. the ABI check (tests/embed/abi_check.c) built against the installed header runs with the
     shared library (its NEEDED entry is the SONAME) and with the static one;
  3. the C++ heat-diffusion mini-app (CMake, find_package(scrim)) and the Fortran advection one
     (make, pkg-config) build in their own trees against the prefix, run on 4 and 3 ranks, and
     write their frames; each frame equals, within one 8-bit level, `scrim render` of the field
     the mini-app dumped at that step.

    install_test.py BUILD_DIR SOURCE_DIR
"""
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from PIL import Image

BUILD, SOURCE = Path(sys.argv[1]).resolve(), Path(sys.argv[2]).resolve()
ENV = dict(os.environ, OMP_NUM_THREADS="1", OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           OMPI_MCA_rmaps_base_oversubscribe="1")
failures = []


def run(*args, cwd=None, env=None, timeout=120):
    r = subprocess.run([str(a) for a in args], cwd=cwd, env=env or ENV, capture_output=True, text=True, timeout=timeout)
    if r.returncode != 0:
        sys.exit(f"install_test: {' '.join(map(str, args))} failed ({r.returncode}):\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}")
    return r.stdout


def check(condition, what):
    print(("ok   " if condition else "FAIL ") + what)
    if not condition:
        failures.append(what)


def soname(path):
    m = re.search(r"SONAME\)?\s+Library soname: \[(.+?)\]", run("readelf", "-d", path))
    return m.group(1) if m else None


def needed(path):
    return re.findall(r"\(NEEDED\)\s+Shared library: \[(.+?)\]", run("readelf", "-d", path))


def mpirun(n, *args, cwd):
    session = cwd / f"ompi-{n}"
    session.mkdir(exist_ok=True)
    return run("mpirun", "--oversubscribe", "--bind-to", "none", "-np", n, *args, cwd=cwd,
               env=dict(ENV, OMPI_MCA_orte_tmpdir_base=str(session)), timeout=120)


def compare_frames(prefix, frames_dir, name, dims, args):
    """Every frame NAME_STEP.png against `scrim render` of NAME_STEP.raw."""
    frames = sorted(frames_dir.glob(f"{name}_*.png"))
    check(len(frames) >= 2, f"{name}: {len(frames)} frames written")
    for frame in frames:
        raw = frame.with_suffix(".raw")
        check(raw.exists(), f"{name}: field dumped beside {frame.name}")
        if not raw.exists():
            continue
        ref = frame.with_name(frame.stem + "_reference.png")
        run(prefix / "bin" / "scrim", "render", raw, "--dims", ",".join(map(str, dims)), "--type", "float64", *args,
            "-o", ref)
        a = np.asarray(Image.open(frame).convert("RGBA"), dtype=np.int32)
        b = np.asarray(Image.open(ref).convert("RGBA"), dtype=np.int32)
        drawn = (b[..., :3].max(axis=2) > 8).mean()
        diff = int(np.abs(a - b).max()) if a.shape == b.shape else 999
        check(a.shape == b.shape and diff <= 1 and drawn > 0.02,
              f"{name}: {frame.name} equals scrim render of the dumped field (max diff {diff} levels, {drawn:.0%} drawn)")


def main():
    tmp = Path(tempfile.mkdtemp(prefix="scrim-install-"))
    try:
        prefix = tmp / "prefix"
        run("cmake", "--install", BUILD, "--prefix", prefix)
        lib = prefix / "lib"
        version = re.search(r"CMAKE_PROJECT_VERSION:STATIC=(\S+)", (BUILD / "CMakeCache.txt").read_text()).group(1)
        shared = lib / f"libscrim.so.{version}"
        for path in (shared, lib / "libscrim.so", lib / "libscrim.a", prefix / "include" / "scrim.h",
                     prefix / "include" / "scrim" / "renderer.hpp", prefix / "bin" / "scrim",
                     lib / "cmake" / "scrim" / "scrimConfig.cmake", lib / "cmake" / "scrim" / "scrimConfigVersion.cmake",
                     lib / "pkgconfig" / "scrim.pc", lib / "pkgconfig" / "scrim-fortran.pc",
                     prefix / "include" / "scrim" / "fortran" / "scrim.mod"):
            check(path.exists(), f"installed {path.relative_to(prefix)}")
        abi = re.search(r"#define SCRIM_ABI_VERSION (\d+)", (prefix / "include" / "scrim.h").read_text()).group(1)
        check(soname(shared) == f"libscrim.so.{abi}", f"SONAME {soname(shared)} is libscrim.so.{abi}")
        exported = run("nm", "-D", "--defined-only", shared)
        check(" T scrim_render" in exported and "RayCaster" not in exported,
              "libscrim.so exports the C API and keeps the parts inside")
        out = run(prefix / "bin" / "scrim", "--version")
        check(version in out, f"installed scrim --version says {out.strip()}")
        site = list((lib).glob("python3*/site-packages"))
        if (BUILD / "python" / "scrim").exists():
            check(len(site) == 1, "the Python module is installed into PREFIX/lib/python3.X/site-packages")
            if site:
                out = run(sys.executable, "-c", "import scrim; print(scrim.__version__)",
                          env=dict(ENV, PYTHONPATH=str(site[0])), cwd=tmp)
                check(out.strip() == version, f"the installed Python module imports ({out.strip()})")

        pc_env = dict(ENV, PKG_CONFIG_PATH=str(lib / "pkgconfig"))
        cflags = shlex.split(run("pkg-config", "--cflags", "scrim", env=pc_env))
        libs = shlex.split(run("pkg-config", "--libs", "scrim", env=pc_env))
        static_libs = shlex.split(run("pkg-config", "--static", "--libs-only-other", "--libs-only-l", "scrim", env=pc_env))
        work = tmp / "work"
        work.mkdir()
        # The ABI check: shared (through the SONAME), then static.
        run("mpicc", *cflags, SOURCE / "tests" / "embed" / "abi_check.c", "-o", work / "abi_shared", *libs,
            f"-Wl,-rpath,{lib}")
        check(f"libscrim.so.{abi}" in needed(work / "abi_shared"), "a program linked with -lscrim needs the SONAME")
        check("abi ok" in run(work / "abi_shared", cwd=work), "the ABI check runs with libscrim.so")
        static = [a for a in static_libs if a != "-lscrim"]
        run("mpicxx", *cflags, "-x", "c", SOURCE / "tests" / "embed" / "abi_check.c", "-x", "none", "-o", work / "abi_static",
            lib / "libscrim.a", *static)
        check(not any("libscrim" in n for n in needed(work / "abi_static")), "the static ABI check needs no libscrim.so")
        check("abi ok" in run(work / "abi_static", cwd=work), "the ABI check runs with libscrim.a")

        # The C++ mini-app: CMake, find_package(scrim), its own build tree; 4 ranks in pencils.
        heat_build = tmp / "heat-build"
        run("cmake", "-S", SOURCE / "examples" / "heat", "-B", heat_build, f"-DCMAKE_PREFIX_PATH={prefix}",
            "-DCMAKE_BUILD_TYPE=Release", timeout=180)
        run("cmake", "--build", heat_build, timeout=180)
        frames = work / "heat"
        mpirun(4, heat_build / "heat_diffusion", "--n", 24, "--steps", 20, "--every", 10, "--out", frames, "--dump",
               cwd=work)
        args = (frames / "render_args.txt").read_text().split("\n")
        compare_frames(prefix, frames, "heat", (24, 24, 24), [a for a in args if a])

        # The Fortran mini-app: make, pkg-config scrim-fortran; 3 ranks in slabs.
        adv_build = tmp / "advection-build"
        adv_build.mkdir()
        run("make", "-C", SOURCE / "examples" / "advection", f"BUILD={adv_build}", env=pc_env, timeout=180)
        frames = work / "advection"
        frames.mkdir()
        mpirun(3, adv_build / "advection", 24, 20, 10, frames, 1, cwd=work)
        compare_frames(prefix, frames, "advection", (24, 24, 24),
                       ["--size", "200x160", "--azimuth", "30", "--elevation", "20", "--zoom", "1", "--tf", "Cool to Warm",
                        "--range", "0,1", "--exact"])
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    if failures:
        sys.exit(f"install_test: {len(failures)} check(s) failed: {failures}")
    print("install_test: all checks passed")


main()
