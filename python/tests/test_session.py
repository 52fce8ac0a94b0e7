"""scrim.Session: a session that stays loaded renders the same images as fresh renders (scrim.render,
which is `scrim render`'s code path) after any sequence of changes, re-doing only what a change
needs; under mpirun too (mpi_session.py)."""
import os
import random
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import scrim

ROOT = Path(__file__).resolve().parents[2]

z, y, x = np.mgrid[0:40, 0:36, 0:44]
FIELD = (np.sin(x / 5.0) * np.cos(y / 4.0) + z / 40.0).astype(np.float32)
BASE = dict(size=(72, 60), tf="Cool to Warm")

# Each change, and what the session must redo for it at most (None: anything may be redone).
CHANGES = [
    (dict(azimuth=75, elevation=-10), {"camera"}),
    (dict(zoom=1.6), {"camera"}),
    (dict(eye=(60.0, 30.0, 90.0), at=(20.0, 18.0, 22.0)), {"camera"}),
    (dict(eye=None, at=None), {"camera"}),
    (dict(tf="Viridis (matplotlib)"), {"classification"}),
    (dict(opacity="0,0,0.5,0.1,1,0.8"), {"classification"}),
    (dict(range=(0.1, 1.2)), {"classification"}),
    (dict(tf="Inferno (matplotlib)", opacity=None, range=None), {"classification"}),
    (dict(size=(64, 48)), {"size"}),
    (dict(size=(80, 64)), {"size"}),
    (dict(shade=True), None),
    (dict(shade=None), None),
    (dict(step=0.35), None),
    (dict(dof=True), {"focus"}),
    (dict(dof=True, focus_pixel=(30, 25)), {"focus"}),
    (dict(dof=None, focus_pixel=None), {"focus"}),
    (dict(background=(0.2, 0.3, 0.4)), {"background"}),
    (dict(compositor="binary-swap"), {"compositor"}),
]


def fresh(options):
    return scrim.render(FIELD, **options)


def test_a_new_session_renders_what_render_renders():
    with scrim.Session(FIELD, **BASE) as session:
        assert np.array_equal(session.render(), fresh(BASE))


def test_after_any_sequence_of_changes_the_session_renders_the_fresh_image():
    rng = random.Random(35)
    session = scrim.Session(FIELD, **BASE)
    for step in range(24):
        change, allowed = rng.choice(CHANGES)
        redone = session.set(**change)
        if allowed is not None:
            assert set(redone) <= allowed, (change, redone)
        image = session.render()
        expected = fresh(session.options)
        assert image.shape == expected.shape
        assert np.array_equal(image, expected), (step, change, float(np.abs(image - expected).max()))
    session.close()


def test_a_camera_change_redoes_nothing_but_the_camera():
    session = scrim.Session(FIELD, **BASE)
    assert session.set_camera(azimuth=10) == ["camera"]
    assert session.set_transfer_function("Viridis (matplotlib)") == ["classification"]
    assert session.set_size((40, 30)) == ["size"]


def test_update_replaces_the_data_in_place():
    session = scrim.Session(FIELD, **BASE)
    session.render()
    step2 = np.ascontiguousarray(FIELD[::-1] * 3)
    session.update(step2)
    assert np.array_equal(session.render(), scrim.render(step2, **BASE))


def test_bad_changes_raise_and_leave_the_session_as_it_was():
    session = scrim.Session(FIELD, **BASE)
    with pytest.raises(scrim.Error, match="--step"):
        session.set(step=-1)
    with pytest.raises(TypeError, match="set_camera"):
        session.set_camera(tf="Viridis (matplotlib)")
    with pytest.raises(scrim.Error, match="another grid"):
        session.update(FIELD[:20])
    with pytest.raises(scrim.Error, match="writes no files"):
        scrim.Session(FIELD, output="x.png")
    assert np.array_equal(session.render(), fresh(BASE))


def test_a_file_session_refuses_another_volume(tmp_path):
    session = scrim.Session("synthetic:sphere:24", size=(32, 32))
    with pytest.raises(scrim.Error, match="update"):
        session.update(FIELD)


def test_under_mpirun_every_rank_holds_its_session():
    env = dict(os.environ, OMP_NUM_THREADS="1", OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMPI_MCA_rmaps_base_oversubscribe="1")
    r = subprocess.run(["mpirun", "--oversubscribe", "--bind-to", "none", "-np", "3", sys.executable,
                        str(ROOT / "python" / "tests" / "mpi_session.py")],
                       capture_output=True, text=True, timeout=240, stdin=subprocess.DEVNULL, env=env)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "session frames equal" in r.stdout
    # The sequence reached the changes that reload: another decomposition (dsrb sets a rank aside)
    # and shading's wider margin.
    assert "decomposition" in r.stdout and "brick" in r.stdout
