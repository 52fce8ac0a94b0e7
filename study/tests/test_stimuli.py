#!/usr/bin/env python3
"""Tests of the stimulus generator: python3 study/tests/test_stimuli.py [--scrim PATH]

1. The contrast rule (eq. 3.3-3.4) on constructed images whose luminances are known, with the
   greys worked out by hand in the comments.
2. The camera: known points (centres of small bright blobs in a raw volume written here) land
   where scrim renders them, for scrim's own orbit camera and for the explicit camera the
   generator passes, perspective and orthographic.
3. A whole generation on that volume (features given as the blob centres, and found
   automatically): the ellipses of every trial sit on the blob centres measured in the rendered
   stimulus; the front side agrees with scrim's own focal depths; every separation lies in 5-60 %
   of the volume's depth (scrim's sweep range) with its Table 3.3 bin; depth of field on the
   front feature makes the front blob sharper than depth of field on the back one; the key-colour
   render scrim wrote equals the composite the rule computed.
4. Pair selection: separations outside 5-60 % refused, Table 3.3 apportioned exactly.
Exit status 0 only if every check passes. Needs build/bin/scrim (or --scrim / $SCRIM).
"""
import json
import os
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
STUDY = os.path.dirname(HERE)
sys.path.insert(0, STUDY)
import _python  # noqa: E402

_python.ensure(("numpy", "scipy", "PIL"))
import numpy as np  # noqa: E402

from dofkit import contrast as C, features as F, overlay, volume as V  # noqa: E402
from dofkit.camera import Camera  # noqa: E402
from dofkit.generate import generate  # noqa: E402
from dofkit.scrim import DEFAULT_SCRIM, sweep_times  # noqa: E402

SCRIM = os.environ.get("SCRIM", DEFAULT_SCRIM)
if "--scrim" in sys.argv:
    SCRIM = sys.argv[sys.argv.index("--scrim") + 1]

passed = failed = 0


def check(cond, what):
    global passed, failed
    if cond:
        passed += 1
    else:
        failed += 1
        print(f"FAIL: {what}", file=sys.stderr)


def premult(rgb, a):
    return [rgb[0] * a, rgb[1] * a, rgb[2] * a, a]


# --- 1. the contrast rule ---------------------------------------------------------------------------
def test_contrast():
    check(abs(C.luminance([1, 0, 0]) - 0.2126) < 1e-12 and abs(C.luminance([0, 1, 0]) - 0.7152) < 1e-12 and
          abs(C.luminance([0, 0, 1]) - 0.0722) < 1e-12 and abs(C.luminance([1, 1, 1]) - 1.0) < 1e-12,
          "eq. 3.4 weights")
    check(abs(C.michelson([0.2, 0.6, 0.4]) - 0.5) < 1e-12, "eq. 3.3: (0.6 - 0.2) / (0.6 + 0.2) = 0.5")
    # An opaque dataset of luminances 0.2 and 0.6 (bytes 51 and 153) on an empty background.
    img = np.zeros((4, 4, 4), np.float32)
    img[1, 1] = premult([0.2, 0.2, 0.2], 1.0)
    img[2, 2] = premult([0.6, 0.6, 0.6], 1.0)
    key_render = C.composite_bytes(img, C.GREEN)
    check(int(C.dataset_mask(key_render, C.GREEN).sum()) == 2, "only the dataset's two pixels differ from the key")
    check(abs(C.contrast_alone(key_render, C.GREEN) - 0.5) < 1e-12, "contrast of the dataset alone over the key = 0.5")
    rule = C.background_for(img)
    # Every grey from 51/255 to 153/255 keeps 0.5; the middle of that run is 102/255 = 0.4.
    check(rule["grey_range"] == [51 / 255, 153 / 255], f"admissible greys 0.2..0.6 (got {rule['grey_range']})")
    check(abs(rule["background"][0] - 102 / 255) < 1e-12 and rule["background"][0] == rule["background"][2],
          f"the grey is 0.4 (got {rule['background']})")
    check(abs(rule["contrast_with_background"] - 0.5) < 1e-12, "the contrast with the background is unchanged")
    check(abs(C.contrast_over_grey(img, 0.1) - (0.6 - 0.1) / 0.7) < 1e-2, "a darker grey would raise the contrast")
    # A translucent pixel, premultiplied 0.05 grey at alpha 0.5: over grey i/255 its byte is
    # round(12.75 + 0.5 i), at least 51 only for i >= 76; so the greys 76..153 keep 0.5, middle 115.
    img[3, 0] = premult([0.1, 0.1, 0.1], 0.5)
    check(abs(C.contrast_alone(C.composite_bytes(img, C.GREEN), C.GREEN) - 0.5) < 1e-12,
          "over green the translucent pixel (L 0.41) stays inside 0.2..0.6")
    rule = C.background_for(img)
    check(rule["grey_range"] == [76 / 255, 153 / 255] and abs(rule["background"][0] - 115 / 255) < 1e-12,
          f"with the translucent pixel the greys are 76..153/255, the middle 115/255 (got {rule['grey_range']}, "
          f"{rule['background'][0] * 255:.1f})")
    # Mode straight: the translucent pixel counts with its own colour (0.1): contrast alone
    # (0.6 - 0.1) / 0.7; that needs the darkest pixel at 0.1, so the grey about 0.1.
    rule = C.background_for(img, mode="straight")
    check(abs(rule["contrast_alone"] - 0.5 / 0.7) < 0.01, f"straight: contrast alone 0.714 (got {rule['contrast_alone']:.3f})")
    check(abs(rule["background"][0] - 0.1) <= 1.5 / 255 and abs(rule["contrast_with_background"] - 0.5 / 0.7) < 0.01,
          f"straight: grey about 0.1 keeps 0.714 (got {rule['background'][0]:.3f}, {rule['contrast_with_background']:.3f})")
    rule = C.background_for(img, override=0.3)
    check(rule["rule"] == "override" and rule["background"] == [0.3, 0.3, 0.3], "a per-dataset override replaces the rule")
    # The key: a dataset with pure green in it must not be keyed on green.
    g = np.zeros((3, 3, 4), np.float32)
    g[0, 0] = premult([0, 1, 0], 1.0)
    g[1, 1] = premult([0.5, 0.5, 0.5], 1.0)
    key, _ = C.choose_key(g)
    check(key == C.BLUE, f"a green dataset is keyed on blue (got {key})")
    key, _ = C.choose_key(img)
    check(key in (C.GREEN, C.BLUE), "a key is chosen")


# --- 2. the camera against scrim ------------------------------------------------------------------------
BLOBS = [(15, 21, 8), (11, 15, 31), (35, 41, 54), (55, 53, 26), (12, 51, 42)]  # apart in the test views
N = 64
OPACITY = "0,0,1,0.1"


def write_blob_volume(path):
    z, y, x = np.mgrid[0:N, 0:N, 0:N].astype(np.float32)
    vol = np.zeros((N, N, N), np.float32)
    for bx, by, bz in BLOBS:
        vol = np.maximum(vol, np.exp(-((x - bx) ** 2 + (y - by) ** 2 + (z - bz) ** 2) / (2 * 1.6 ** 2)))
    vol.astype("<f4").tofile(path)


def scrim(*args):
    return subprocess.run([SCRIM, *args], capture_output=True, text=True, check=True)


def centroid(weight, x0, y0, r=5):
    """Weighted centroid of the pixels whose centres lie within r of (x0, y0) (a window
    symmetric about the point, so a truncated blob is not pulled towards a window's edge),
    re-centred on its own result a few times."""
    h, w = weight.shape
    ys, xs = np.mgrid[0:h, 0:w]
    cx, cy = float(x0), float(y0)
    for _ in range(4):
        m = (np.abs(xs + 0.5 - cx) <= r) & (np.abs(ys + 0.5 - cy) <= r)
        wsum = weight[m].sum()
        if not wsum > 0:
            return float("nan"), float("nan")
        cx, cy = float((weight[m] * (xs[m] + 0.5)).sum() / wsum), float((weight[m] * (ys[m] + 0.5)).sum() / wsum)
    return cx, cy


def test_camera(tmp, vol):
    # Translucent blobs (opacity 0.1 at the peak): the image is then nearly the projected density,
    # whose opacity-weighted centroid is the projected centre to a few hundredths of a pixel.
    raw = ["--dims", f"{N},{N},{N}", "--type", "float32", "--tf", "Grayscale", "--opacity", OPACITY, "--threads", "1"]
    lo, hi = np.zeros(3), np.full(3, N - 1.0)
    for ortho in (False, True):
        for az, el, w, h in ((40, 25, 128, 96), (-70, 10, 96, 128)):
            out = os.path.join(tmp, "cam.npy")
            scrim("render", vol, *raw, "--size", f"{w}x{h}", "--azimuth", str(az), "--elevation", str(el),
                  *(["--ortho"] if ortho else []), "-o", out)
            alpha = np.load(out)[..., 3]
            cam = Camera.orbit(lo, hi, az, el, 1.0, (0, 1, 0), w, h, 30.0, ortho)
            # The same view through the explicit camera the generator passes.
            scrim("render", vol, *raw, *cam.scrim_args(), *(["--ortho"] if ortho else []), "-o", out)
            alpha2 = np.load(out)[..., 3]
            check(np.abs(alpha - alpha2).max() < 1e-4,
                  f"explicit --eye/--at/--up camera renders scrim's orbit view (ortho={ortho}, az={az})")
            proj = [cam.project(np.array(b, float)) for b in BLOBS]
            for b, (px, py, _) in zip(BLOBS, proj):
                if not (6 <= px <= w - 6 and 6 <= py <= h - 6):
                    continue
                if any(0 < np.hypot(px - q[0], py - q[1]) < 14 for q in proj):
                    continue  # overlapping another blob in this view: no clean centroid
                cx, cy = centroid(alpha, px, py, 6)
                check(abs(cx - px) < 0.06 and abs(cy - py) < 0.06,
                      f"blob {b} projects to ({px:.2f}, {py:.2f}), rendered at ({cx:.2f}, {cy:.2f}) "
                      f"(ortho={ortho}, az={az})")


_alpha_cache = {}


def rendered_alpha(png, tmp):
    if png not in _alpha_cache:
        with open(png + ".args.json") as f:
            command = json.load(f)
        npy = os.path.join(tmp, "check.npy")
        scrim(*command, "-o", npy)
        _alpha_cache[png] = np.load(npy)[..., 3]
    return _alpha_cache[png]


# --- 3. a whole generation ------------------------------------------------------------------------------
def test_generation(tmp, vol):
    cfg = {
        "name": "test", "image_size": [128, 128], "seed": 5, "threads": 1,
        "counts": {"static": 12, "training_static": {"dof_front": 1, "dof_back": 0, "none": 1},
                   "dynamic": 1, "training_dynamic": 0},
        "ellipse": {"rx": 0.05, "ry": 0.04, "margin": 0.01, "gap": 0.03},
        "sweep": {"frames": 5, "fps": 5, "format": "webm"},
        "datasets": [
            {"name": "blobs", "volume": vol, "raw": {"dims": [N, N, N], "type": "float32"}, "tf": "Grayscale",
             "opacity": OPACITY, "camera": {"azimuth": 35, "elevation": 20, "zoom": 1.1}, "features": [list(map(float, b)) for b in BLOBS]},
            {"name": "blobs-auto", "volume": vol, "raw": {"dims": [N, N, N], "type": "float32"}, "tf": "Grayscale",
             "opacity": OPACITY, "camera": {"azimuth": 35, "elevation": 20, "zoom": 1.1}, "static": False, "dynamic": False},
        ],
    }
    path = os.path.join(tmp, "config.json")
    with open(path, "w") as f:
        json.dump(cfg, f)
    out = os.path.join(tmp, "stimuli")
    t = time.time()
    manifest = generate(path, out, SCRIM)
    print(f"generation of the test set: {time.time() - t:.1f} s")
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    trials = manifest["trials"]
    static = [t for t in trials if t["phase"] == "static"]
    check(len(static) == 12 and manifest["counts"]["training_static"] == 2 and manifest["counts"]["dynamic"] == 1,
          f"counts from the configuration ({manifest['counts']})")
    conds = sorted(t["condition"] for t in static)
    check(conds == sorted(["ortho", "ortho-dof-front", "ortho-dof-back", "persp", "persp-dof-front",
                           "persp-dof-back"] * 2), "every pair in all six conditions")
    check(summary["backgrounds"]["blobs"]["key_render_mismatch_pixels"] == 0,
          "scrim's key-colour PNG equals the composite the contrast rule computed")
    # Scrim's own numbers: the sweep's depth range, and the focal depth it prints per focus point.
    dyn = [t for t in trials if t["phase"] == "dynamic"][0]
    with open(os.path.join(out, dyn["src"] + ".meta.json")) as f:
        meta = json.load(f)
    probe = subprocess.run(["ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0", "-show_entries",
                            "stream=nb_read_frames,width,height", "-of", "csv=p=0", os.path.join(out, dyn["src"])],
                           capture_output=True, text=True)
    check(probe.stdout.strip() == "128,128,5", f"the sweep video has its 5 frames of 128 x 128 ({probe.stdout.strip()})")
    span = meta["far"] - meta["near"]
    logs = {}
    for t in trials:
        if t["kind"] == "image" and t["dof"] != "none":
            text = open(os.path.join(out, t["src"] + ".log")).read()
            logs[(t["pair_id"], t["projection"], t["dof"])] = float(text.split("focal depth ")[1].split()[0])
    for t in static + [x for x in trials if x["phase"] != "static"]:
        tag = f"{t['id']} ({t['condition']})"
        check(0.05 <= t["separation"] <= 0.60, f"{tag}: separation {t['separation']:.3f} within 5-60 %")
        check(t["separation_bin"] == F.bin_of(t["separation"]), f"{tag}: Table 3.3 bin {t['separation_bin']}")
        check(abs(t["separation"] - (t["back_depth"] - t["front_depth"]) / span) < 2e-3,
              f"{tag}: separation = depth difference / scrim's depth range of the volume")
        if t["phase"] != "static":
            continue
        # Ellipses on the blob centres as rendered: the exact scrim command of the trial's image
        # without depth of field (its .args.json), re-run to a float image, opacity-weighted.
        nodof = next(x for x in static if x["pair_id"] == t["pair_id"] and x["projection"] == t["projection"]
                     and x["dof"] == "none")
        alpha = rendered_alpha(os.path.join(out, nodof["src"]), tmp)
        for side in ("left", "right"):
            e = t["ellipses"][side]
            cx, cy = centroid(alpha, e["cx"], e["cy"], 6)
            check(abs(cx - e["cx"]) < 0.06 and abs(cy - e["cy"]) < 0.06,
                  f"{tag}: {side} ellipse at ({e['cx']:.2f}, {e['cy']:.2f}), blob rendered at ({cx:.2f}, {cy:.2f})")
        check(t["ellipses"]["left"]["cx"] < t["ellipses"]["right"]["cx"], f"{tag}: left ellipse left of the right one")
        front_key = (t["pair_id"], t["projection"], "front")
        back_key = (t["pair_id"], t["projection"], "back")
        if front_key in logs and back_key in logs:
            check(logs[front_key] < logs[back_key], f"{tag}: scrim's focal depth of the front feature is nearer")
            check(abs(logs[front_key] - t["front_depth"]) < 0.1 and abs(logs[back_key] - t["back_depth"]) < 0.1,
                  f"{tag}: the manifest's depths are scrim's focal depths")
    # Depth of field focused on the front feature: its blob is sharper (a higher peak) than with
    # depth of field on the back feature, and the other way round.
    for t in static:
        if t["dof"] != "front":
            continue
        other = next(x for x in static if x["pair_id"] == t["pair_id"] and x["projection"] == t["projection"]
                     and x["dof"] == "back")
        a = C.luminance(overlay.read_png(os.path.join(out, t["src"])) / 255.0)
        b = C.luminance(overlay.read_png(os.path.join(out, other["src"])) / 255.0)
        fs, bs = t["front_side"], "right" if t["front_side"] == "left" else "left"

        def peak(img, side):  # sharpness: gradient energy around the feature
            e = t["ellipses"][side]
            x, y = int(e["cx"]), int(e["cy"])
            win = img[y - 5:y + 6, x - 5:x + 6]
            gy, gx = np.gradient(win)
            return float((gx ** 2 + gy ** 2).sum())
        check(peak(a, fs) > peak(b, fs) and peak(b, bs) > peak(a, bs),
              f"{t['id']}: the focused feature is the sharper one ({t['projection']})")
    # Previews: the ellipse is burnt in on its outline, not at its centre.
    t = static[0]
    prev = overlay.read_png(os.path.join(out, "previews", f"{t['id']}_{t['condition']}.png"))
    e = t["ellipses"]["left"]
    on = prev[int(e["cy"]), int(e["cx"] + e["rx"])]
    check(tuple(on) == overlay.ELLIPSE_COLOR and tuple(prev[int(e["cy"]), int(e["cx"])]) != overlay.ELLIPSE_COLOR,
          "the preview draws the ellipse outline at the projected position")
    # The manifest CSV: one row per trial with the ground truth.
    import csv
    with open(os.path.join(out, "manifest.csv")) as f:
        rows = list(csv.DictReader(f))
    check(len(rows) == len(trials) and all(r["front_side"] in ("left", "right") for r in rows) and
          {r["id"] for r in rows} == {t["id"] for t in trials}, "manifest.csv lists every trial with its front side")
    # The automatic features of the same view: every blob visible in the image found within 2 voxels.
    check(summary["features"]["blobs-auto"] >= 4, f"features found automatically ({summary['features']['blobs-auto']})")


def test_auto_features(vol):
    grid = V.read_raw(vol, (N, N, N), "float32")
    lo, hi = grid.bounds
    cam = Camera.orbit(lo, hi, 35, 20, 1.1, (0, 1, 0), 128, 128)
    nodes = V.opacity_nodes("Grayscale", OPACITY, (float(grid.data.min()), float(grid.data.max())))
    feats = F.find_features(grid, cam, nodes, resolution=96, ellipse_rx=0.03)
    found = 0
    for b in BLOBS:
        d = min(np.linalg.norm(f.world - np.array(b, float)) for f in feats)
        found += d < 2.0
    check(found >= 4, f"{found} of {len(BLOBS)} blobs found automatically within 2 voxels")


# --- 4. pairs and bins ------------------------------------------------------------------------------------
def test_pairs():
    check(F.apportion(150, [n for *_, n in F.TABLE_3_3]) == [12, 23, 22, 37, 49, 7], "Table 3.3 at 150 images")
    check(F.apportion(25, [n for *_, n in F.TABLE_3_3]) == [2, 4, 4, 6, 8, 1], "Table 3.3 apportioned to 25 pairs")
    check(F.bin_of(0.05) == "0-10%" and F.bin_of(0.1) == "10-20%" and F.bin_of(0.6) == "50-60%" and F.bin_of(0.61) is None,
          "bin edges")
    lo, hi = np.zeros(3), np.full(3, 100.0)
    cam = Camera.orbit(lo, hi, 0, 0, 1.0, (0, 1, 0), 256, 256)  # looking down -z: depth = 250-ish - z
    cams = {"perspective": cam, "orthographic": cam.with_projection(True, 180.0)}
    near, far = cam.depth_range(lo, hi)
    kw = dict(rx_px=12, ry_px=10, margin_px=2, gap_px=6)
    for sep, ok in ((0.04, False), (0.05, True), (0.30, True), (0.60, True), (0.61, False)):
        z1 = 80.0
        z2 = z1 - sep * (far - near)
        p, why = F.check_pair("v", "d", F.Feature(np.array([30.0, 50, z1])), F.Feature(np.array([70.0, 50, z2])), cams,
                              (lo, hi), **kw)
        check((p is not None) == ok, f"separation {sep:.2f}: {'accepted' if ok else 'refused'} ({why})")
        if p is not None:
            check(abs(p.separation - sep) < 1e-9 and p.front_side == "left", f"separation {sep:.2f} and front side")
    p, why = F.check_pair("v", "d", F.Feature(np.array([50.0, 30, 80])), F.Feature(np.array([52.0, 70, 40])), cams,
                          (lo, hi), **kw)
    check(p is None and "side by side" in why, "features above one another are refused")
    # Selection from a rich pool follows Table 3.3 exactly and balances datasets and sides.
    rng = np.random.default_rng(0)
    pool = {}
    for ds in ("a", "b", "c", "d", "e"):
        feats = [F.Feature(np.array([rng.uniform(10, 90), rng.uniform(20, 80), rng.uniform(0, 100)])) for _ in range(40)]
        pool[ds] = F.all_pairs(ds, ds, feats, cams, (lo, hi), **kw)
    chosen, report = F.select_pairs(pool, 25, seed=3)
    check(len(chosen) == 25 and report["short"] == 0, "25 pairs chosen")
    check(list(report["achieved"].values()) == [2, 4, 4, 6, 8, 1], f"bins as Table 3.3 ({report['achieved']})")
    check(all(0.05 <= p.separation <= 0.60 for p in chosen), "chosen separations within 5-60 %")
    check(all(v == 5 for v in report["per_dataset"].values()), f"five pairs per dataset ({report['per_dataset']})")
    check(abs(report["front_side"]["left"] - report["front_side"]["right"]) <= 1, f"front sides balanced ({report['front_side']})")
    check(len({F._pair_key(p) for p in chosen}) == 25, "no pair twice")
    # The sweep's times: the focal plane passes depth d twice, on the way back and on the way forth.
    check(sweep_times(10.0, 10.0, 20.0, 85, 5) == [0.0, 16.8] and sweep_times(20.0, 10.0, 20.0, 85, 5) == [8.4, 8.4],
          "sweep times of the front and the back")


def main():
    t0 = time.time()
    if not os.access(SCRIM, os.X_OK):
        print(f"test_stimuli: scrim not found at {SCRIM} (build it, or --scrim PATH)", file=sys.stderr)
        return 2
    test_contrast()
    test_pairs()
    with tempfile.TemporaryDirectory() as tmp:
        vol = os.path.join(tmp, "blobs.raw")
        write_blob_volume(vol)
        test_camera(tmp, vol)
        test_auto_features(vol)
        test_generation(tmp, vol)
    print(f"stimuli tests: {time.time() - t0:.1f} s")
    print(f"{passed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
