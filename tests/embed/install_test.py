#!/usr/bin/env python3
"""The installed scrim, as a simulation code uses it (issue 38):

  1. `cmake --install BUILD --prefix TMP` puts the libraries (libscrim.so with its SONAME,
     libscrim.a), the headers, the scrim command, the CMake package, the pkg-config files and
     the Fortran module there;
  2. the ABI check (tests/embed/abi_check.c) built against the installed header runs with the
     shared library (its NEEDED entry is the SONAME) and with the static one;
  3. the C++ heat-diffusion mini-app (CMake, find_package(scrim)) and the Fortran advection one
     (make, pkg-config) build in their own trees against the prefix and run on 4 and 3 ranks,
     each twice: once into a folder of PNG frames, where each frame equals, within one 8-bit
     level, `scrim render` of the field the mini-app dumped at that step; once into an MP4, whose
     decoded frames are as many, each close to its step's `scrim render` (H.264 is lossy) and
     closer to it than to any other step's.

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


def references(prefix, dump_dir, name, dims, args):
    """`scrim render` of every field NAME_STEP.raw the mini-app dumped, in step order."""
    raws = sorted(dump_dir.glob(f"{name}_*.raw"))
    check(len(raws) >= 2, f"{name}: {len(raws)} fields dumped")
    refs = []
    for raw in raws:
        ref = raw.with_name(raw.stem + "_reference.png")
        run(prefix / "bin" / "scrim", "render", raw, "--dims", ",".join(map(str, dims)), "--type", "float64", *args,
            "-o", ref)
        refs.append(np.asarray(Image.open(ref).convert("RGB"), dtype=np.int32))
    return refs


def compare_frames(frames_dir, name, refs):
    """Every PNG frame_NNNN.png of the movie folder against its step's `scrim render`."""
    frames = sorted(frames_dir.glob("frame_*.png"))
    check(len(frames) == len(refs) and len(frames) >= 2, f"{name}: {len(frames)} PNG frames for {len(refs)} steps")
    check(sorted(p.name for p in frames_dir.iterdir()) == [p.name for p in frames], f"{name}: the folder holds the frames only")
    for frame, b in zip(frames, refs):
        a = np.asarray(Image.open(frame).convert("RGB"), dtype=np.int32)
        drawn = (b.max(axis=2) > 8).mean()
        diff = int(np.abs(a - b).max()) if a.shape == b.shape else 999
        check(a.shape == b.shape and diff <= 1 and drawn > 0.02,
              f"{name}: {frame.name} equals scrim render of the dumped field (max diff {diff} levels, {drawn:.0%} drawn)")


def compare_movie(movie, name, refs, work):
    """The MP4's frames, decoded by ffmpeg, against the steps' `scrim render`: as many, each within
    a few levels on average of its own step's image (H.264, yuv420p) and nearer it than any other."""
    check(movie.is_file() and not list(movie.parent.glob(".scrim-frames-*")), f"{name}: {movie.name} written, no scratch left")
    decoded = work / f"{name}-decoded"
    decoded.mkdir()
    run("ffmpeg", "-loglevel", "error", "-i", movie, decoded / "%04d.png")
    frames = sorted(decoded.glob("*.png"))
    check(len(frames) == len(refs), f"{name}: {movie.name} holds {len(frames)} frames for {len(refs)} steps")
    for i, frame in enumerate(frames[:len(refs)]):
        a = np.asarray(Image.open(frame).convert("RGB"), dtype=np.int32)
        a = a[:refs[i].shape[0], :refs[i].shape[1]]  # ffmpeg pads odd sizes to even ones
        means = [float(np.abs(a - b).mean()) if a.shape == b.shape else 999.0 for b in refs]
        mine = means[i]
        others = min([m for j, m in enumerate(means) if j != i], default=999.0)
        check(mine <= 2.0 and mine < others,
              f"{name}: MP4 frame {i} is its step's scrim render (mean diff {mine:.2f} levels; nearest other step {others:.2f})")


def main():
    tmp = Path(tempfile.mkdtemp(prefix="scrim-install-"))
    try:
        prefix = tmp / "prefix"
        run("cmake", "--install", BUILD, "--prefix", prefix)
        lib = prefix / "lib"
        version = re.search(r"CMAKE_PROJECT_VERSION:STATIC=(\S+)", (BUILD / "CMakeCache.txt").read_text()).group(1)
        shared = lib / f"libscrim.so.{version}"
        for path in (shared, lib / "libscrim.so", lib / "libscrim.a", prefix / "include" / "scrim.h",
                     prefix / "include" / "scrim" / "renderer.hpp", prefix / "include" / "scrim" / "movie.hpp",
                     prefix / "bin" / "scrim", lib / "libscrim_fortran.a",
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
        static_libs = shlex.split(run("pkg-config", "--static", "--libs", "scrim", env=pc_env))
        # The static link list names libraries, not this machine's files (folders only as -L).
        files = [a for a in static_libs if not a.startswith("-")]
        check(not files, f"pkg-config --static --libs scrim names no library file ({files or 'none'})")
        config = (lib / "cmake" / "scrim" / "scrimConfig.cmake").read_text()
        files = re.findall(r"(?<![}\w.])/[^\s\"';]*\.(?:so|a)\b", config)  # ${_scrim_libdir}/... is the prefix
        check(not files, f"scrimConfig.cmake names no library file ({files or 'none'})")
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
        heat = [heat_build / "heat_diffusion", "--n", 24, "--steps", 20, "--every", 10]
        mpirun(4, *heat, "--movie", work / "heat.mp4", "--dump", work / "heat-fields", cwd=work)
        mpirun(4, *heat, "--movie", work / "heat-frames", cwd=work)
        # The same, linked statically through scrim::scrim_static (find_package(scrim COMPONENTS static)).
        heat_static = tmp / "heat-static-build"
        run("cmake", "-S", SOURCE / "examples" / "heat", "-B", heat_static, f"-DCMAKE_PREFIX_PATH={prefix}",
            "-DCMAKE_BUILD_TYPE=Release", "-DHEAT_STATIC=ON", timeout=180)
        run("cmake", "--build", heat_static, timeout=180)
        check(not any("libscrim" in n for n in needed(heat_static / "heat_diffusion")),
              "heat (scrim::scrim_static) needs no libscrim.so")
        mpirun(4, heat_static / "heat_diffusion", *heat[1:], "--movie", work / "heat-static-frames", cwd=work)
        args = [a for a in (work / "heat-fields" / "render_args.txt").read_text().split("\n") if a]
        refs = references(prefix, work / "heat-fields", "heat", (24, 24, 24), args)
        compare_frames(work / "heat-frames", "heat", refs)
        compare_frames(work / "heat-static-frames", "heat (static)", refs)
        compare_movie(work / "heat.mp4", "heat", refs, work)

        # The Fortran mini-app: make, pkg-config scrim-fortran; 3 ranks in slabs.
        adv_build = tmp / "advection-build"
        adv_build.mkdir()
        run("make", "-C", SOURCE / "examples" / "advection", f"BUILD={adv_build}", env=pc_env, timeout=180)
        (work / "advection-fields").mkdir()
        mpirun(3, adv_build / "advection", 24, 20, 10, work / "advection.mp4", work / "advection-fields", cwd=work)
        mpirun(3, adv_build / "advection", 24, 20, 10, work / "advection-frames", "-", cwd=work)
        # The same, linked statically with make (STATIC=1: libscrim_fortran.a, libscrim.a and
        # `pkg-config --static --libs scrim-fortran`).
        adv_static = tmp / "advection-static-build"
        adv_static.mkdir()
        run("make", "-C", SOURCE / "examples" / "advection", f"BUILD={adv_static}", "STATIC=1", env=pc_env, timeout=180)
        check(not any("libscrim" in n for n in needed(adv_static / "advection")),
              "advection (make STATIC=1) needs no libscrim.so")
        mpirun(3, adv_static / "advection", 24, 20, 10, work / "advection-static-frames", "-", cwd=work)
        refs = references(prefix, work / "advection-fields", "advection", (24, 24, 24),
                          ["--size", "200x160", "--azimuth", "30", "--elevation", "20", "--zoom", "1", "--tf",
                           "Cool to Warm", "--range", "0,1", "--exact"])
        compare_frames(work / "advection-frames", "advection", refs)
        compare_frames(work / "advection-static-frames", "advection (static)", refs)
        compare_movie(work / "advection.mp4", "advection", refs, work)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    if failures:
        sys.exit(f"install_test: {len(failures)} check(s) failed: {failures}")
    print("install_test: all checks passed")


main()
