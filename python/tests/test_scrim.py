"""The Python module: numpy in and out, the same images as the `scrim` command line, the same
errors as exceptions, and the distributed render through mpi4py (under mpirun).

Run by CTest (python_module) with PYTHONPATH=build/python and SCRIM_BINARY set; by hand:
    PYTHONPATH=build/python SCRIM_BINARY=build/bin/scrim python3 -m pytest python/tests
"""
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest

import scrim

ROOT = Path(__file__).resolve().parents[2]
SCRIM = os.environ.get("SCRIM_BINARY", str(ROOT / "build" / "bin" / "scrim"))
NEGHIP = ROOT / "data" / "neghip" / "neghip.nhdr"


def field(shape=(40, 36, 44), dtype=np.float32):
    z, y, x = np.mgrid[0:shape[0], 0:shape[1], 0:shape[2]]
    return (np.sin(x / 5.0) * np.cos(y / 4.0) + z / shape[0]).astype(dtype)


def cli_npy(tmp_path, *args):
    """The image `scrim render ARGS -o FILE.npy` writes."""
    out = tmp_path / "cli.npy"
    subprocess.run([SCRIM, "render", *map(str, args), "-o", str(out)], check=True, capture_output=True,
                   env=dict(os.environ, OMP_NUM_THREADS="1"))
    return np.load(out)


def cli_error(*args):
    """The message of a `scrim render ARGS` that fails (into a folder of its own: outputs are checked first)."""
    with tempfile.TemporaryDirectory() as d:
        r = subprocess.run([SCRIM, "render", *map(str, args), "-o", os.path.join(d, "x.npy")], capture_output=True,
                           text=True)
        assert r.returncode != 0 and not os.listdir(d)
    return r.stderr.strip().removeprefix("scrim: error: ")


# --- numpy in and out -----------------------------------------------------------------------

def test_read_volume_equals_the_raw_bytes():
    v = scrim.read_volume(NEGHIP)
    raw = np.fromfile(NEGHIP.with_suffix(".raw"), dtype=np.uint8).reshape(66, 66, 66)
    assert v.array.dtype == np.uint8 and v.array.shape == (66, 66, 66)
    np.testing.assert_array_equal(v.array, raw)
    assert v.spacing == (1.0, 1.0, 1.0) and v.origin == (0.0, 0.0, 0.0)


def test_read_volume_box_is_the_slice_of_the_whole():
    whole = scrim.read_volume(NEGHIP).array
    part = scrim.read_volume(NEGHIP, box=(3, 10, 20, 30, 41, 66))  # x0, y0, z0, x1, y1, z1
    np.testing.assert_array_equal(part.array, whole[20:66, 10:41, 3:30])
    assert part.offset == (20, 10, 3) and part.shape == (66, 66, 66)


def test_volume_reads_a_contiguous_array_in_place():
    a = field()
    assert np.shares_memory(scrim.Volume(a).array, a)
    strided = a[:, :, ::2]
    v = scrim.Volume(strided)  # one contiguous copy
    assert v.array.flags["C_CONTIGUOUS"] and not np.shares_memory(v.array, a)
    np.testing.assert_array_equal(v.array, strided)


def test_render_returns_float_rgba_rows_top_to_bottom():
    img = scrim.render(field(), size=(96, 64))
    assert img.shape == (64, 96, 4) and img.dtype == np.float32
    assert img[..., 3].max() > 0.5 and (img[..., :3] <= img[..., 3:] + 1e-6).all()  # premultiplied


@pytest.mark.parametrize("dtype", [np.uint8, np.int16, np.uint16, np.float32, np.float64])
def test_render_of_an_array_equals_the_cli_on_the_same_raw_file(tmp_path, dtype):
    a = (field() * 40 + 50).astype(dtype)
    path = tmp_path / "f.raw"
    a.tofile(path)
    opts = dict(size=(96, 80), tf="Cool to Warm", azimuth=35, elevation=20, shade=True)
    img = scrim.render(scrim.Volume(a, spacing=(1.0, 1.5, 0.75)), **opts)
    ref = cli_npy(tmp_path, path, "--dims", "44,36,40", "--type", np.dtype(dtype).name, "--spacing", "1,1.5,0.75",
                  *scrim.render_args(opts))
    np.testing.assert_array_equal(img, ref)


def test_render_of_a_file_equals_the_cli(tmp_path):
    opts = dict(size=(80, 80), azimuth=120, zoom=1.3, ortho=True, tf="Viridis (matplotlib)", step=0.25)
    np.testing.assert_array_equal(scrim.render(NEGHIP, **opts), cli_npy(tmp_path, NEGHIP, *scrim.render_args(opts)))


def test_depth_of_field_equals_the_cli(tmp_path):
    opts = dict(size=(64, 64), dof=True, aperture=4.0, focus_depth=180.0)
    np.testing.assert_array_equal(scrim.render(NEGHIP, **opts), cli_npy(tmp_path, NEGHIP, *scrim.render_args(opts)))


def test_a_paraview_preset_given_as_a_dict_equals_the_same_preset_file(tmp_path):
    preset = [{"Name": "Two", "ColorSpace": "RGB", "RGBPoints": [0, 0.1, 0.2, 0.9, 255, 1.0, 0.8, 0.1],
               "Points": [0, 0, 0.5, 0, 255, 0.8, 0.5, 0]}]
    (tmp_path / "two.json").write_text(json.dumps(preset))
    img = scrim.render(NEGHIP, size=(64, 64), tf=preset)
    np.testing.assert_array_equal(img, cli_npy(tmp_path, NEGHIP, "--size", "64x64", "--tf", tmp_path / "two.json"))


def test_a_scene_file_and_output(tmp_path):
    scene = {"volume": {"path": str(NEGHIP)}, "image": {"width": 48, "height": 40}}
    (tmp_path / "scene.json").write_text(json.dumps(scene))
    img = scrim.render(scene=tmp_path / "scene.json", output=tmp_path / "out.npy")
    np.testing.assert_array_equal(img, np.load(tmp_path / "out.npy"))
    np.testing.assert_array_equal(img, scrim.render(scene=scene))
    assert img.shape == (40, 48, 4)


def test_version_and_arrays_of_volumes():
    assert scrim.__version__.count(".") == 2
    head = np.asarray(scrim.read_volume(ROOT / "data" / "headsq" / "quarter.nhdr"))
    assert head.dtype == np.int16 and head.shape == (93, 64, 64)
    assert np.asarray(scrim.Volume(field((4, 5, 6))), dtype=np.float64).dtype == np.float64


def test_the_readme_snippet_runs_as_written(tmp_path):
    """The README's first Python block, run from the repository's folder under this Python."""
    readme = (ROOT / "README.md").read_text()
    snippet = readme.split("```python\n", 1)[1].split("```", 1)[0]
    r = subprocess.run([sys.executable, "-c", snippet], cwd=ROOT, capture_output=True, text=True, timeout=120,
                       env=dict(os.environ, OMP_NUM_THREADS="1"))
    assert r.returncode == 0, r.stderr
    assert "(600, 800, 4) (93, 64, 64) int16" in r.stdout


def test_presets_and_compositors():
    assert "Cool to Warm" in scrim.presets()
    names = [c["name"] for c in scrim.compositors()]
    for name in ("radix-k", "tod-tree", "dsrb", "binary-swap", "direct-send"):
        assert name in names


# --- errors ---------------------------------------------------------------------------------

def test_bad_options_raise_the_cli_message():
    for opts, cli in [(dict(size="12"), ["--size", "12"]), (dict(tf="no such preset"), ["--tf", "no such preset"]),
                      (dict(compositor="nope"), ["--compositor", "nope"])]:
        with pytest.raises(scrim.Error) as e:
            scrim.render(NEGHIP, **opts)
        assert str(e.value) == cli_error(NEGHIP, *cli)


def test_missing_file_raises():
    with pytest.raises(scrim.Error, match="does not exist"):
        scrim.render("/no/such/volume.nrrd")
    with pytest.raises(scrim.Error, match="does not exist"):
        scrim.read_volume("/no/such/volume.nrrd")


def test_bad_arrays_raise():
    with pytest.raises(TypeError, match="astype"):
        scrim.Volume(np.zeros((4, 4, 4), dtype=np.complex64))
    with pytest.raises(ValueError, match="3-D"):
        scrim.Volume(np.zeros((4, 4)))
    with pytest.raises(ValueError, match="does not fit"):
        scrim.Volume(np.zeros((4, 4, 4)), offset=(2, 0, 0), shape=(5, 4, 4))
    with pytest.raises(scrim.Error, match="not both"):  # an array and a file at once
        scrim._scrim.render([str(NEGHIP)], field(), [40, 36, 44], [0, 0, 0], [1, 1, 1], [0, 0, 0], None, False)


def test_output_never_overwrites_the_input(tmp_path):
    raw = tmp_path / "f.raw"
    field().tofile(raw)
    before = raw.read_bytes()
    npy = tmp_path / "f.npy"
    np.save(npy, np.zeros(3))
    with pytest.raises(scrim.Error, match="extension"):
        scrim.render(raw, dims=(44, 36, 40), type="float32", output=raw)
    scene = tmp_path / "s.json"
    scene.write_text(json.dumps({"volume": {"path": str(NEGHIP)}}))
    with pytest.raises(scrim.Error, match="overwrite|input"):
        scrim.render(scene=scene, output=tmp_path / "s.json.npy", timings=scene)
    assert json.loads(scene.read_text()) == {"volume": {"path": str(NEGHIP)}}
    assert raw.read_bytes() == before


def test_nan_voxels_leave_the_callers_array_untouched():
    a = field()
    a[3, 4, 5] = np.nan
    scrim.render(a, size=(32, 32))
    assert np.isnan(a[3, 4, 5])


# --- distributed (mpi4py) and the examples -----------------------------------------------------

def mpirun(np_, *args, timeout=240):
    env = dict(os.environ, OMP_NUM_THREADS="1", OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMPI_MCA_rmaps_base_oversubscribe="1")
    return subprocess.run(["mpirun", "--oversubscribe", "--bind-to", "none", "-np", str(np_), sys.executable, *args],
                          capture_output=True, text=True, timeout=timeout, env=env)


def test_distributed_render_with_mpi4py_equals_the_single_process_one():
    r = mpirun(3, str(ROOT / "python" / "tests" / "mpi_render.py"))
    assert r.returncode == 0, r.stdout + r.stderr
    assert "3 ranks, 6 compositors: ok" in r.stdout


def test_blocks_rendered_in_place_equal_the_single_process_render():
    r = mpirun(3, str(ROOT / "python" / "tests" / "mpi_blocks.py"))
    assert r.returncode == 0, r.stdout + r.stderr
    assert "3 ranks, blocks: ok" in r.stdout


def test_example_numpy_field(tmp_path):
    r = subprocess.run([sys.executable, str(ROOT / "examples" / "render_numpy.py"), str(tmp_path / "field.png")],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "field.png").stat().st_size > 1000
    # The coverage it reports is the volume's (alpha kept), not the background's 100 %.
    covered = float(r.stdout.rsplit(", ", 1)[1].split(" %")[0])
    assert 5 < covered < 95, r.stdout


def test_examples_run_under_a_python_without_numpy(tmp_path):
    """A python3 without numpy first (a venv, pyenv): the example re-runs itself under Debian's."""
    subprocess.run(["/usr/bin/python3", "-m", "venv", "--without-pip", str(tmp_path / "venv")], check=True)
    bare = str(tmp_path / "venv" / "bin" / "python3")
    assert subprocess.run([bare, "-c", "import numpy"], capture_output=True).returncode != 0
    r = subprocess.run([bare, str(ROOT / "examples" / "render_numpy.py"), str(tmp_path / "f.png")],
                       capture_output=True, text=True, timeout=120, env={"PATH": os.environ["PATH"], "OMP_NUM_THREADS": "1"})
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "f.png").exists()


def test_example_in_situ_mpi4py(tmp_path):
    r = mpirun(3, str(ROOT / "examples" / "in_situ_mpi4py.py"), str(tmp_path / "insitu.png"))
    assert r.returncode == 0, r.stdout + r.stderr
    assert (tmp_path / "insitu.png").stat().st_size > 1000


# --- the formats simulation users have ----------------------------------------------------------

def test_hdf5_written_by_h5py_reads_back_as_the_same_array(tmp_path):
    import h5py
    a = field((12, 10, 14), np.float32)
    with h5py.File(tmp_path / "f.h5", "w") as f:
        d = f.create_dataset("/sim/step_0/density", data=a, chunks=(4, 5, 7), compression="gzip", shuffle=True)
        d.attrs["spacing"] = [0.5, 1.0, 2.0]
    v = scrim.read_volume(f"{tmp_path}/f.h5:/sim/step_0/density")
    np.testing.assert_array_equal(v.array, a)
    assert v.spacing == (0.5, 1.0, 2.0)
    part = scrim.read_volume(f"{tmp_path}/f.h5:/sim/step_0/density", box=(2, 3, 4, 9, 10, 12))
    np.testing.assert_array_equal(part.array, a[4:12, 3:10, 2:9])
    np.testing.assert_array_equal(scrim.render(f"{tmp_path}/f.h5", size=(48, 40)),
                                  scrim.render(scrim.Volume(a, spacing=(0.5, 1.0, 2.0)), size=(48, 40)))


def test_vti_written_by_vtk_reads_back_as_the_same_array(tmp_path):
    import vtk
    from vtk.util import numpy_support
    a = (field((9, 11, 13), np.float32) * 100).astype(np.int16)
    image = vtk.vtkImageData()
    image.SetDimensions(13, 11, 9)
    image.SetSpacing(1.0, 0.5, 2.0)
    image.SetOrigin(3.0, -1.0, 0.5)
    arr = numpy_support.numpy_to_vtk(a.ravel(), deep=True)
    arr.SetName("pressure")
    image.GetPointData().AddArray(arr)
    writer = vtk.vtkXMLImageDataWriter()
    writer.SetFileName(str(tmp_path / "f.vti"))
    writer.SetInputData(image)
    writer.SetCompressorTypeToZLib()
    writer.Write()
    v = scrim.read_volume(f"{tmp_path}/f.vti:pressure")
    np.testing.assert_array_equal(v.array, a)
    assert v.spacing == (1.0, 0.5, 2.0) and v.origin == (3.0, -1.0, 0.5)
