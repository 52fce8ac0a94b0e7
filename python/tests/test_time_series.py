"""Time series in the Python module (issue 36): scrim.render(SERIES, time=T) is the render of
that step's own file over the series' range, and read_volume(SERIES, time=T) reads that step."""
import json
import os
import subprocess
import sys
from pathlib import Path

import netCDF4
import numpy as np
import pytest

import scrim


def step(t, n=16):
    z, y, x = np.mgrid[0:n, 0:n, 0:n].astype(np.float32)
    return (np.exp(-((x - 3 - 3 * t) ** 2 + (y - 8) ** 2 + (z - 8) ** 2) / 12) * (1 + t)).astype(np.float32)


def write_nrrd(path, a):
    z, y, x = a.shape
    header = f"NRRD0004\ntype: float\ndimension: 3\nsizes: {x} {y} {z}\nencoding: raw\nendian: little\n\n"
    path.write_bytes(header.encode() + a.astype("<f4").tobytes())


@pytest.fixture
def series(tmp_path):
    for t in range(3):
        write_nrrd(tmp_path / f"s_{t:02d}.nrrd", step(t))
    (tmp_path / "s.series").write_text(json.dumps({"files": [{"name": f"s_{t:02d}.nrrd", "time": 0.25 * t} for t in range(3)]}))
    return tmp_path


def test_render_of_a_step_equals_its_own_file_over_the_series_range(series):
    lo, hi = min(float(step(t).min()) for t in range(3)), max(float(step(t).max()) for t in range(3))
    image = scrim.render(str(series / "s_%02d.nrrd"), time=1, size=(40, 32))
    alone = scrim.render(str(series / "s_01.nrrd"), range=(lo, hi), size=(40, 32))
    np.testing.assert_array_equal(image, alone)
    by_time = scrim.render(str(series / "s.series"), time=0.25, size=(40, 32))
    np.testing.assert_array_equal(by_time, alone)
    assert not np.array_equal(scrim.render(str(series / "s.series"), time=0.5, size=(40, 32)), alone)


def test_read_volume_reads_the_step_asked_for(series, tmp_path):
    np.testing.assert_array_equal(scrim.read_volume(str(series / "s.series"), time=0.5).array, step(2))
    np.testing.assert_array_equal(scrim.read_volume(str(series / "s_%02d.nrrd")).array, step(0))
    d = netCDF4.Dataset(tmp_path / "r.nc", "w", format="NETCDF4")
    d.createDimension("time", None)
    for axis in "zyx":
        d.createDimension(axis, 16)
    v = d.createVariable("rho", "f4", ("time", "z", "y", "x"))
    for t in range(3):
        v[t] = step(t)
    d.close()
    got = scrim.read_volume(f"{tmp_path / 'r.nc'}:rho", time=1, box=(0, 0, 4, 16, 16, 12))
    np.testing.assert_array_equal(got.array, step(1)[4:12])


def test_a_movie_is_the_command_lines(series):
    with pytest.raises(scrim.Error, match="--times"):
        scrim.render(str(series / "s.series"), times="0:2", size=(40, 32))


def test_a_session_steps_through_time_and_renders_what_a_fresh_render_of_the_step_does(series):
    pattern = str(series / "s.series")
    with scrim.Session(pattern, size=(40, 32)) as session:
        first = session.render()
        assert session.set_time(0.5) == ["time step"]
        np.testing.assert_array_equal(session.render(), scrim.render(pattern, time=0.5, size=(40, 32)))
        session.set_camera(azimuth=30)  # the step stays
        np.testing.assert_array_equal(session.render(), scrim.render(pattern, time=0.5, size=(40, 32), azimuth=30))
        session.set(time=None, azimuth=None)
        np.testing.assert_array_equal(session.render(), first)
        with pytest.raises(scrim.Error, match="no step|time"):
            session.set_time(7.0)


def test_a_distributed_session_keeps_its_step_when_a_change_rereads_the_bricks(series):
    # DSRB sets a rank aside and shading widens the ghost margin: both re-read each rank's brick,
    # which must stay the step set_time chose (it used to fall back to the step the session opened).
    script = Path(__file__).with_name("mpi_series_session.py")
    env = dict(os.environ, OMP_NUM_THREADS="1", OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    r = subprocess.run(["mpirun", "--oversubscribe", "--bind-to", "none", "-np", "2", sys.executable, str(script),
                        str(series)], capture_output=True, text=True, timeout=240, env=env, stdin=subprocess.DEVNULL)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "2 ranks, series session: ok" in r.stdout
