#!/usr/bin/env python3
"""Time series (issue 36) through the scrim binary: every form of series (file pattern, glob,
.series, .pvd, HDF5 datasets per step and 4-D, NetCDF-3 and -4 with a time dimension) renders
the step asked for, with its spacing, the same as the single file of that step; a movie over
--times equals frame by frame the renders of each step alone (with and without prefetch, one
rank and two); a missing, corrupt or mismatched step stops every rank naming it, and leaves no
movie behind. Written with numpy, h5py and netCDF4 here."""
import filecmp
import json
import os
import subprocess
import sys
import tempfile
import unittest

import h5py
import netCDF4
import numpy as np

SCRIM = os.environ.get("SCRIM_BINARY", "build/bin/scrim")
N, STEPS = 20, 4
SIZE = ["--size", "48x40"]
# Spacing (x, y, z) and origin of the NetCDF grid, from its coordinate variables.
NC_SPACING, NC_ORIGIN = (0.5, 1.0, 2.0), (10.0, -3.0, 7.0)


def field(t):
    """A blob that moves along x and grows brighter with t: every step differs."""
    z, y, x = np.mgrid[0:N, 0:N, 0:N].astype(np.float32)
    return (np.exp(-((x - 4 - 3 * t) ** 2 + (y - 10) ** 2 + (z - 9) ** 2) / 20) * (1 + t)).astype(np.float32)


def write_nrrd(path, a, spacing=(1, 1, 1), origin=(0, 0, 0)):
    z, y, x = a.shape
    header = (f"NRRD0004\ntype: float\ndimension: 3\nsizes: {x} {y} {z}\nspacings: {spacing[0]} {spacing[1]} "
              f"{spacing[2]}\naxis mins: {origin[0]} {origin[1]} {origin[2]}\nencoding: raw\nendian: little\n\n")
    with open(path, "wb") as f:
        f.write(header.encode() + a.astype("<f4").tobytes())


def write_netcdf(path, fmt, timed=True, irregular=False, actual_range=None, descending=""):
    """`descending`: axes ("x", "y", "z") stored in descending order — coordinates and voxels
    reversed, the same field on the same grid (as latitude from north to south is)."""
    d = netCDF4.Dataset(path, "w", format=fmt)
    if timed:
        d.createDimension("time", None)
        d.createVariable("time", "f8", ("time",))
    for axis in "zyx":
        d.createDimension(axis, N)
    for axis, s, o in zip("xyz", NC_SPACING, NC_ORIGIN):
        c = o + s * np.arange(N)
        if irregular and axis == "y":
            c[5:] += 0.25
        if axis in descending:
            c = c[::-1]
        d.createVariable(axis, "f8", (axis,))[:] = c
    def stored(a):
        for axis in descending:
            a = np.flip(a, axis="zyx".index(axis))
        return a
    v = d.createVariable("density", "f4", ("time", "z", "y", "x") if timed else ("z", "y", "x"))
    if actual_range:
        v.actual_range = np.array(actual_range, dtype="f4")
    if timed:
        for t in range(STEPS):
            v[t] = stored(field(t))
            d["time"][t] = 100 + 10 * t
    else:
        v[:] = stored(field(2))
    d.close()


def run(*args, np_=1, timeout=120):
    cmd = [SCRIM, *args]
    if np_ > 1:
        cmd = ["mpirun", "--oversubscribe", "--bind-to", "none", "-np", str(np_), *cmd]
    env = dict(os.environ, OMP_NUM_THREADS="1", OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env, stdin=subprocess.DEVNULL)


class TimeSeriesTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        d = cls.dir = cls.tmp.name
        os.makedirs(f"{d}/run")
        for t in range(STEPS):
            write_nrrd(f"{d}/run/run_{t:04d}.nrrd", field(t))
            # The NetCDF grid's steps as single files: the references for its spacing and origin.
            write_nrrd(f"{d}/nc_step_{t}.nrrd", field(t), NC_SPACING, NC_ORIGIN)
        with open(f"{d}/run/run.series", "w") as f:
            names = ", ".join(f'{{"name": "run_{t:04d}.nrrd", "time": {0.5 * t}}}' for t in range(STEPS))
            f.write(f'{{"file-series-version": "1.0", "files": [{names}]}}')
        with open(f"{d}/run/run.pvd", "w") as f:
            sets = "".join(f'<DataSet timestep="{2 * t}" part="0" file="run_{t:04d}.nrrd"/>' for t in range(STEPS))
            f.write(f'<?xml version="1.0"?><VTKFile type="Collection"><Collection>{sets}</Collection></VTKFile>')
        with h5py.File(f"{d}/run.h5", "w") as f:
            for t in range(STEPS):
                f[f"/step_{t:04d}/density"] = field(t)
            f["all"] = np.stack([field(t) for t in range(STEPS)])
        write_netcdf(f"{d}/run3.nc", "NETCDF3_CLASSIC")
        write_netcdf(f"{d}/run4.nc", "NETCDF4")
        # The series' range over every step: the transfer function of every frame.
        cls.range = f"{min(field(t).min() for t in range(STEPS))},{max(field(t).max() for t in range(STEPS))}"

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def render(self, volume, out, *args, np_=1):
        r = run("render", volume, "-o", out, *SIZE, *args, np_=np_)
        self.assertEqual(r.returncode, 0, r.stderr)
        return r

    def reference(self, step, nc=False):
        """Step `step` rendered as a single file, over the series' range."""
        out = f"{self.dir}/ref_{'nc' if nc else 'run'}_{step}.png"
        if not os.path.exists(out):
            src = f"{self.dir}/nc_step_{step}.nrrd" if nc else f"{self.dir}/run/run_{step:04d}.nrrd"
            self.render(src, out, "--range", self.range)
        return out

    def assertSameImage(self, a, b):
        self.assertTrue(filecmp.cmp(a, b, shallow=False), f"{a} differs from {b}")

    def test_every_form_renders_the_step_asked_for_as_its_single_file_does(self):
        d = self.dir
        forms = [(f"{d}/run/run_%04d.nrrd", "2", False), (f"{d}/run/run_*.nrrd", "2", False),
                 (f"{d}/run/run.series", "1.0", False),  # time 1.0 is step 2
                 (f"{d}/run/run.pvd", "4", False),  # timestep 4 is step 2
                 (f"{d}/run.h5:/step_%04d/density", "2", False), (f"{d}/run.h5:/all", "2", False),
                 (f"{d}/run3.nc:density", "120", True), (f"{d}/run4.nc:density", "120", True)]  # time 120: step 2
        for i, (volume, time, nc) in enumerate(forms):
            with self.subTest(volume=volume):
                out = f"{d}/form_{i}.png"
                self.render(volume, out, "--time", time)
                self.assertSameImage(out, self.reference(2, nc))
                # And not the neighbouring step's image.
                self.assertFalse(filecmp.cmp(out, self.reference(1, nc), shallow=False))

    def test_netcdf_spacing_and_origin_come_from_the_coordinates(self):
        for name in ("run3.nc", "run4.nc:density"):
            r = run("info", f"{self.dir}/{name}")
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertIn("NetCDF (time, z, y, x), 4 steps", r.stdout)
            self.assertIn("time 130", r.stdout)
            self.assertIn("spacing:  0.5 1 2", r.stdout)
            self.assertIn("origin:   10 -3 7", r.stdout)

    def test_a_netcdf_file_without_time_is_a_plain_volume(self):
        for fmt in ("NETCDF3_64BIT_OFFSET", "NETCDF4"):
            path = f"{self.dir}/still_{fmt}.nc"
            write_netcdf(path, fmt, timed=False)
            out = f"{self.dir}/still_{fmt}.png"
            self.render(path, out, "--range", self.range)
            self.assertSameImage(out, self.reference(2, nc=True))

    def test_descending_coordinates_render_as_the_ascending_file(self):
        # Latitude from north to south, levels from the top: the same grid and field, reversed in
        # the file. On one rank and on two (each reads only its brick, mirrored).
        for fmt, axes in (("NETCDF4", "y"), ("NETCDF3_CLASSIC", "xz")):
            path = f"{self.dir}/descending_{axes}.nc"
            write_netcdf(path, fmt, descending=axes)
            r = run("info", f"{path}:density")
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertIn("spacing:  0.5 1 2", r.stdout)
            self.assertIn("origin:   10 -3 7", r.stdout)
            for ranks in (1, 2):
                with self.subTest(axes=axes, ranks=ranks):
                    out = f"{self.dir}/descending_{axes}_{ranks}.png"
                    self.render(f"{path}:density", out, "--time", "120", np_=ranks)
                    ascending = f"{self.dir}/ascending_{ranks}.png"
                    if not os.path.exists(ascending):
                        self.render(f"{self.dir}/run4.nc:density", ascending, "--time", "120", np_=ranks)
                    self.assertSameImage(out, ascending)
                    if ranks == 1:
                        self.assertSameImage(out, self.reference(2, nc=True))

    def test_a_scene_file_names_a_series_and_its_step(self):
        # "volume": {"path": SERIES, "time": T} renders step T as --time does (the path relative to
        # the scene's folder; T a time value, else an index); without "time" the first step; --time
        # overrides it; a step the series lacks is refused naming the scene's key.
        d = self.dir
        scene = f"{d}/run/series_scene.json"
        cases = (({"path": "run_%04d.nrrd", "time": 2}, 2), ({"path": "run.series", "time": "0.5"}, 1),
                 ({"path": "run.series"}, 0))
        for volume, step in cases:
            with self.subTest(volume=volume):
                with open(scene, "w") as f:
                    json.dump({"volume": volume}, f)
                out = f"{d}/scene_{step}.png"
                r = run("render", "--scene", scene, "-o", out, *SIZE)
                self.assertEqual(r.returncode, 0, r.stderr)
                self.assertSameImage(out, self.reference(step))
        r = run("render", "--scene", scene, "--time", "1.5", "-o", f"{d}/scene_override.png", *SIZE)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertSameImage(f"{d}/scene_override.png", self.reference(3))
        with open(scene, "w") as f:
            json.dump({"volume": {"path": "run.series", "time": 99}}, f)
        r = run("render", "--scene", scene, "-o", f"{d}/scene_bad.png", *SIZE)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("the scene's volume \"time\"", r.stderr)
        self.assertFalse(os.path.exists(f"{d}/scene_bad.png"))

    def test_irregular_coordinates_are_refused(self):
        path = f"{self.dir}/irregular.nc"
        write_netcdf(path, "NETCDF4", irregular=True)
        r = run("render", f"{path}:density", "-o", f"{self.dir}/irregular.png", *SIZE)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("coordinate 'y' is irregular", r.stderr)
        self.assertFalse(os.path.exists(f"{self.dir}/irregular.png"))

    def test_stored_actual_range_sets_the_transfer_function(self):
        path = f"{self.dir}/ranged.nc"
        write_netcdf(path, "NETCDF3_CLASSIC", actual_range=(0, 8))
        r = run("info", f"{path}:density")
        self.assertIn("series range: 0 .. 8 (stored in the file", r.stdout)
        out, ref = f"{self.dir}/ranged.png", f"{self.dir}/ranged_ref.png"
        self.render(f"{path}:density", out, "--time", "110")
        self.render(f"{self.dir}/nc_step_1.nrrd", ref, "--range", "0,8")
        self.assertSameImage(out, ref)

    def test_info_lists_steps_times_and_the_series_range(self):
        r = run("info", f"{self.dir}/run/run.series")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("ParaView .series, 4 steps", r.stdout)
        self.assertIn("time 1.5", r.stdout)
        lo, hi = (float(v) for v in self.range.split(","))
        line = next(l for l in r.stdout.splitlines() if l.startswith("series range:"))
        self.assertAlmostEqual(float(line.split()[2]), lo, places=5)
        self.assertAlmostEqual(float(line.split()[4]), hi, places=5)

    def check_movie(self, volume, np_, *args, times=None):
        """`times`: what --time calls each step (default: its index)."""
        out = f"{self.dir}/movie_{len(os.listdir(self.dir))}"
        self.render(volume, out, "--times", "0:3", *args, np_=np_)
        frames = sorted(os.listdir(out))
        self.assertEqual(frames, [f"frame_{i:04d}.png" for i in range(STEPS)])
        for t in range(STEPS):
            alone = f"{out}_alone_{t}.png"
            self.render(volume, alone, "--time", str(times[t] if times else t), np_=np_)
            self.assertSameImage(f"{out}/frame_{t:04d}.png", alone)
        if np_ == 1:
            self.assertSameImage(f"{out}/frame_0002.png", self.reference(2))

    def test_a_movie_equals_the_renders_of_each_step_alone(self):
        self.check_movie(f"{self.dir}/run/run_%04d.nrrd", 1)
        self.check_movie(f"{self.dir}/run/run_%04d.nrrd", 1, "--prefetch", "0")
        self.check_movie(f"{self.dir}/run.h5:/all", 1, "--prefetch", "3")

    def test_a_movie_under_mpirun_equals_the_renders_of_each_step_alone(self):
        self.check_movie(f"{self.dir}/run4.nc:density", 2, times=[100 + 10 * t for t in range(STEPS)])
        r = run("render", f"{self.dir}/run/run_%04d.nrrd", "--times", "1:3:2", "-o", f"{self.dir}/strided", *SIZE,
                np_=2)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(sorted(os.listdir(f"{self.dir}/strided")), ["frame_0000.png", "frame_0001.png"])

    def test_a_gap_in_the_numbers_names_the_missing_step(self):
        os.makedirs(f"{self.dir}/gap")
        for t in (0, 1, 3):
            write_nrrd(f"{self.dir}/gap/g_{t:03d}.nrrd", field(t))
        r = run("render", f"{self.dir}/gap/g_%03d.nrrd", "--times", "0:2", "-o", f"{self.dir}/gap_movie", *SIZE)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("g_002.nrrd' is missing", r.stderr)
        self.assertFalse(os.path.exists(f"{self.dir}/gap_movie"))

    def test_a_collection_naming_a_missing_file_is_refused(self):
        path = f"{self.dir}/run/missing.series"
        with open(path, "w") as f:
            f.write('{"files": [{"name": "run_0000.nrrd", "time": 0}, {"name": "nope.nrrd", "time": 1}]}')
        r = run("render", path, "-o", f"{self.dir}/missing.png", *SIZE)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("step 1 (", r.stderr)
        self.assertIn("nope.nrrd') does not exist", r.stderr)

    def test_a_corrupt_step_stops_every_rank_and_leaves_no_movie(self):
        os.makedirs(f"{self.dir}/bad")
        for t in range(STEPS):
            write_nrrd(f"{self.dir}/bad/b_{t}.nrrd", field(t))
        with open(f"{self.dir}/bad/b_2.nrrd", "r+b") as f:  # truncated in its data
            f.truncate(os.path.getsize(f"{self.dir}/bad/b_2.nrrd") // 2)
        for np_, out in ((1, "bad.mp4"), (2, "bad_frames")):
            with self.subTest(ranks=np_):
                r = run("render", f"{self.dir}/bad/b_%d.nrrd", "--times", "0:3", "--range", self.range, "-o",
                        f"{self.dir}/{out}", *SIZE, np_=np_)
                self.assertNotEqual(r.returncode, 0)
                self.assertIn("b_2.nrrd", r.stderr)
                self.assertNotIn("Segmentation", r.stderr)
                self.assertFalse(os.path.exists(f"{self.dir}/{out}"))
                self.assertEqual([n for n in os.listdir(self.dir) if n.startswith(".scrim-frames")], [])

    def test_steps_of_another_grid_are_refused_naming_the_step(self):
        os.makedirs(f"{self.dir}/mixed")
        write_nrrd(f"{self.dir}/mixed/m_0.nrrd", field(0))
        write_nrrd(f"{self.dir}/mixed/m_1.nrrd", field(1)[:, :, :10])
        r = run("render", f"{self.dir}/mixed/m_%d.nrrd", "--times", "0:1", "--range", self.range, "-o",
                f"{self.dir}/mixed_movie", *SIZE)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("step 1 (", r.stderr)
        self.assertIn("m_1.nrrd') is 10×20×20", r.stderr)
        self.assertFalse(os.path.exists(f"{self.dir}/mixed_movie"))

    def test_bad_time_options_are_refused(self):
        cases = [(["--time", "7"], "has steps 0 … 3"), (["--times", "2:9"], "give 0 ≤ A ≤ B ≤ 3"),
                 (["--time", "1", "--times", "0:1"], "give one of them"), (["--times", "0:1"], "--times renders a movie")]
        for args, message in cases:
            with self.subTest(args=args):
                r = run("render", f"{self.dir}/run/run_%04d.nrrd", *args, "-o", f"{self.dir}/bad.png", *SIZE)
                self.assertNotEqual(r.returncode, 0)
                self.assertIn(message, r.stderr)
        r = run("render", f"{self.dir}/run/run.series", "--time", "0.7", "-o", f"{self.dir}/bad.png", *SIZE)
        self.assertIn("no step at that time; the nearest is step 1 at time 0.5", r.stderr)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=1)
