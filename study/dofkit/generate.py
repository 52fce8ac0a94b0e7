"""The stimulus generator: configuration in, images, videos and a manifest out.

    python3 study/generate_stimuli.py study/config/example.json [--out DIR] [--scrim PATH]

See study/README.md for the configuration.  Output (DIR, default study/out/NAME):

    images/VIEW/*.png          the static stimuli (no ellipses: the browser draws them)
    videos/VIEW_sweep.webm     the focal-sweep videos (front -> back -> front)
    previews/TRIAL.png         each static trial as a participant sees it (ellipses burnt in)
    background/VIEW_*.png|npy  the key-colour render and the float render of the contrast rule
    manifest.json              everything the experiment needs (settings and every trial)
    manifest.csv               one row per trial: image, condition, dataset, separation, front side
    summary.json               backgrounds, separation bins (target and achieved), counts
"""
from __future__ import annotations

import argparse
import copy
import csv
import datetime as _dt
import json
import os
import random
import sys

import numpy as np

from . import contrast, features as F, overlay, volume as V
from .camera import Camera
from .scrim import REPO, Scrim, ScrimError, focal_depth_of, sweep_times

# The six conditions of sec. 3.5, in the dissertation's order.
CONDITIONS = [
    ("ortho", "orthographic", "none"),
    ("ortho-dof-front", "orthographic", "front"),
    ("ortho-dof-back", "orthographic", "back"),
    ("persp", "perspective", "none"),
    ("persp-dof-front", "perspective", "front"),
    ("persp-dof-back", "perspective", "back"),
]
CONDITION_LABELS = {
    "ortho": "Orthographic", "ortho-dof-front": "Ortho DoF Front", "ortho-dof-back": "Ortho DoF Back",
    "persp": "Perspective", "persp-dof-front": "Persp DoF Front", "persp-dof-back": "Persp DoF Back",
    "dynamic": "Dynamic (sweep)",
}

DEFAULTS = {
    "name": "stimuli",
    "image_size": [512, 512],
    "seed": 1,
    "threads": None,
    "counts": {"static": 150, "training_static": {"dof_front": 2, "dof_back": 2, "none": 3},
               "dynamic": 20, "training_dynamic": 1},
    "separation": {"min": F.MIN_SEPARATION, "max": F.MAX_SEPARATION,
                   "bins": [[lo, hi, n] for lo, hi, n in F.TABLE_3_3]},
    "ellipse": {"rx": 0.06, "ry": 0.045, "margin": 0.01, "gap": 0.04, "thickness": 2},
    "dof": {"aperture": None, "slab_blur": None},
    "sweep": {"frames": 85, "fps": 5, "format": "webm", "projection": "perspective"},
    "auto_features": {"resolution": 96, "min_strength": 0.25, "max_features": 40, "smooth": 0.03},
    "previews": True,
    "contrast": {"mode": "literal", "fringe_alpha": 0.5},
    "experiment": {
        "feedback_ms": 500,
        "break_every": 50,               # a pause page after every 50 static trials (0: none)
        "display_scale": "integer",      # "integer" (largest whole magnification), "fit", or a number
        "static_order": "shuffle",       # per participant, seeded by the id; "fixed": the manifest's order
        "dynamic_order": "shuffle",
        "keys": {"left": ["ArrowLeft"], "right": ["ArrowRight"]},
        # Standard gamepad mapping: left shoulder, left trigger, select, left stick, d-pad | face
        # buttons, right shoulder, right trigger, start, right stick.
        "gamepad": {"left": [4, 6, 8, 10, 12, 13, 14], "right": [0, 1, 2, 3, 5, 7, 9, 11, 15]},
        "ellipse_color": "#ffd600", "chosen_color": "#00e5ff", "wrong_color": "#ff3b30",
        "ellipse_width": 3,
        "questionnaire": True,
    },
}


def merged(base, over):
    out = copy.deepcopy(base)
    for k, v in (over or {}).items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = merged(out[k], v)
        else:
            out[k] = v
    return out


def log(msg):
    print(msg, file=sys.stderr, flush=True)


class View:
    """One dataset seen from one camera: both projections, the render options, the features."""

    def __init__(self, ds: dict, index: int, cam_cfg: dict, cfg: dict, scrim: Scrim):
        self.dataset = ds["name"]
        self.cfg = ds
        self.name = ds["name"] if index == 0 else f"{ds['name']}-{index + 1}"
        self.volume = ds["volume"]
        volume_args = []
        raw = ds.get("raw")
        if raw:
            volume_args = ["--dims", ",".join(str(d) for d in raw["dims"]), "--type", raw.get("type", "uint8"),
                           "--endian", raw.get("endian", "little"),
                           "--spacing", ",".join(str(s) for s in raw.get("spacing", [1, 1, 1]))]
            if raw.get("header_skip"):
                volume_args += ["--header-skip", str(raw["header_skip"])]
        self.info = scrim.info(self.volume, volume_args)
        lo, hi = self.info["bounds"]
        self.bounds = (np.array(lo), np.array(hi))
        w, h = cfg["image_size"]
        fov = float(cam_cfg.get("fov", 30.0))
        up = cam_cfg.get("up", [0, 1, 0])
        if "eye" in cam_cfg:
            at = cam_cfg.get("at", ((self.bounds[0] + self.bounds[1]) / 2).tolist())
            persp = Camera(cam_cfg["eye"], at, up, w, h, fov, False)
        else:
            persp = Camera.orbit(lo, hi, cam_cfg.get("azimuth", 30.0), cam_cfg.get("elevation", 20.0),
                                 cam_cfg.get("zoom", 1.0), up, w, h, fov, False)
        if "ortho_height" in cam_cfg:
            oh = float(cam_cfg["ortho_height"])
        else:  # what scrim's orbit frames: the bounding sphere
            radius = float(np.linalg.norm(self.bounds[1] - self.bounds[0])) / 2
            oh = 2 * radius / float(cam_cfg.get("zoom", 1.0)) / min(1.0, w / h)
        self.cameras = {"orthographic": persp.with_projection(True, oh), "perspective": persp}
        near, far = persp.depth_range(*self.bounds)
        self.depth_span = far - near
        self.near, self.far = near, far
        # Render options shared by every image of the view.
        args = [self.volume, *volume_args, "--tf", ds.get("tf", "Grayscale")]
        for key, flag in (("opacity", "--opacity"), ("step", "--step"), ("opacity_unit", "--opacity-unit")):
            if ds.get(key) is not None:
                args += [flag, str(ds[key])]
        if ds.get("range") is not None:
            args += ["--range", ",".join(str(x) for x in ds["range"])]
        if ds.get("shade"):
            args += ["--shade"]
        if cfg.get("threads"):
            args += ["--threads", str(cfg["threads"])]
        args += [str(a) for a in ds.get("extra_args", [])]
        self.base_args = args
        self.features: list[F.Feature] = []
        self.explicit_pairs = []
        self.background = None

    def args(self, projection, dof=None, focus=None, background=None, cfg=None, sweep=False):
        a = list(self.base_args) + self.cameras[projection].scrim_args()
        if sweep:
            aperture = self.cfg.get("aperture", (cfg or {}).get("dof", {}).get("aperture"))
            if aperture is not None:
                a += ["--aperture", str(aperture)]
        if dof:
            a += ["--dof", "--focus-point", ",".join(repr(float(x)) for x in focus)]
            aperture = self.cfg.get("aperture", (cfg or {}).get("dof", {}).get("aperture"))
            if aperture is not None:
                a += ["--aperture", str(aperture)]
            slab = (cfg or {}).get("dof", {}).get("slab_blur")
            if slab is not None:
                a += ["--dof-slab-blur", str(slab)]
        elif not sweep:
            a += ["--renderer", "slice"]  # the renderer depth of field uses: only the blur differs
        if background is not None:
            a += ["--background", ",".join(repr(float(x)) for x in background)]
        return a


def _features_for(view: View, cfg, root):
    ds = view.cfg
    spec = ds.get("features", "auto")
    if isinstance(spec, list):
        view.features = [F.Feature(np.array(p, float), 1.0, "config") for p in spec]
    if ds.get("pairs"):
        view.explicit_pairs = [(F.Feature(np.array(a, float)), F.Feature(np.array(b, float))) for a, b in ds["pairs"]]
    if spec == "auto":
        af = merged(cfg["auto_features"], ds.get("auto_features", {}))
        grid = V.load(view.volume, ds.get("raw"), root)
        nodes = V.opacity_nodes(ds.get("tf", "Grayscale"), ds.get("opacity"), view.info["range"], ds.get("range"))
        step = float(ds["step"]) * float(np.min(grid.spacing)) if ds.get("step") else None
        view.features = F.find_features(grid, view.cameras["perspective"], nodes, resolution=af["resolution"],
                                        step=step, opacity_unit=ds.get("opacity_unit"),
                                        min_strength=af["min_strength"], max_features=af["max_features"],
                                        smooth_fraction=af["smooth"], seed=cfg["seed"],
                                        ellipse_rx=cfg["ellipse"]["rx"])
        log(f"  {view.name}: {len(view.features)} features found automatically")


def _pairs_for(view: View, cfg):
    e = cfg["ellipse"]
    w, h = cfg["image_size"]
    kw = dict(rx_px=e["rx"] * w, ry_px=e["ry"] * w, margin_px=e["margin"] * w, gap_px=e["gap"] * w,
              bins=[tuple(b) for b in cfg["separation"]["bins"]], min_sep=cfg["separation"]["min"],
              max_sep=cfg["separation"]["max"])
    pairs = []
    for a, b in view.explicit_pairs:
        p, why = F.check_pair(view.name, view.dataset, a, b, view.cameras, view.bounds, **kw)
        if p is None:
            log(f"  warning: {view.name}: configured pair {a.world.tolist()} / {b.world.tolist()} left out: {why}")
        else:
            pairs.append(p)
    pairs += F.all_pairs(view.name, view.dataset, view.features, view.cameras, view.bounds, **kw)
    return pairs


def _constrained_shuffle(items, rng, key):
    """Shuffle so that no two neighbours share key(item) where that can be avoided."""
    pool = list(items)
    rng.shuffle(pool)
    out = []
    while pool:
        prev = key(out[-1]) if out else None
        # Prefer the key with the most items left (keeps the tail mixable).
        counts = {}
        for it in pool:
            counts[key(it)] = counts.get(key(it), 0) + 1
        options = [i for i, it in enumerate(pool) if key(it) != prev] or list(range(len(pool)))
        best = max(options, key=lambda i: (counts[key(pool[i])], -i))
        out.append(pool.pop(best))
    return out


def generate(config_path: str, out_dir: str | None = None, scrim_path: str | None = None, dry_run=False) -> dict:
    with open(config_path) as f:
        user = json.load(f)
    cfg = merged(DEFAULTS, user)
    root = REPO
    out = os.path.abspath(out_dir or os.path.join(REPO, "study", "out", cfg["name"]))
    os.makedirs(out, exist_ok=True)
    scrim = Scrim(scrim_path or cfg.get("scrim"), log)
    rng = random.Random(cfg["seed"])
    w, h = cfg["image_size"]
    counts = cfg["counts"]
    if counts["static"] % len(CONDITIONS):
        raise SystemExit(f"counts.static = {counts['static']} must be a multiple of {len(CONDITIONS)} "
                         "(every pair is shown in all six conditions)")

    # --- views, backgrounds, features, pairs --------------------------------------------------
    views: list[View] = []
    backgrounds = {}
    candidates_static, candidates_dynamic = {}, {}
    for ds in cfg["datasets"]:
        cams = ds.get("cameras") or [ds.get("camera", {})]
        for i, cam in enumerate(cams):
            log(f"{ds['name']}: view {i + 1}/{len(cams)}")
            view = View(ds, i, cam, cfg, scrim)
            views.append(view)
            # The background rule on the perspective image without depth of field (sec. 3.4.1).
            if ds["name"] not in backgrounds:
                bg_dir = os.path.join(out, "background")
                npy = scrim.render_array(view.args("perspective"), os.path.join(bg_dir, f"{view.name}.npy"))
                cc = merged(cfg["contrast"], ds.get("contrast", {}))
                rule = contrast.background_for(npy, ds.get("key"), ds.get("background"), cc["mode"],
                                               cc["fringe_alpha"])
                # The literal procedure: the dataset over the key colour, rendered by scrim.
                key_png = os.path.join(bg_dir, f"{view.name}_key.png")
                scrim.render(view.args("perspective", background=rule["key"]), key_png)
                rendered = overlay.read_png(key_png)
                rule["contrast_alone_literal_rendered"] = contrast.contrast_alone(rendered, rule["key"])
                rule["key_render_mismatch_pixels"] = int(np.count_nonzero(
                    np.any(rendered != contrast.composite_bytes(npy, rule["key"]), axis=-1)))
                backgrounds[ds["name"]] = rule
                log(f"  background {rule['background'][0]:.3f} ({rule['rule']}; key {rule['key']}, "
                    f"contrast alone {rule['contrast_alone']:.3f}, with background "
                    f"{rule['contrast_with_background']:.3f})")
            view.background = backgrounds[ds["name"]]["background"]
            _features_for(view, cfg, root)
            pairs = _pairs_for(view, cfg)
            log(f"  {len(pairs)} admissible pairs")
            if ds.get("static", True):
                candidates_static.setdefault(ds["name"], []).extend(pairs)
            if ds.get("dynamic", True):
                candidates_dynamic.setdefault(ds["name"], []).extend(pairs)
    view_of = {v.name: v for v in views}
    bins = [tuple(b) for b in cfg["separation"]["bins"]]

    # --- choose the pairs -------------------------------------------------------------------
    n_static_pairs = counts["static"] // len(CONDITIONS)
    static_pairs, static_report = F.select_pairs(candidates_static, n_static_pairs, bins, cfg["seed"])
    tr = counts["training_static"]
    n_train = tr["dof_front"] + tr["dof_back"] + tr["none"]
    train_pairs, _ = F.select_pairs(candidates_static, n_train, bins, cfg["seed"] + 1, exclude=static_pairs)
    if len(train_pairs) < n_train:  # reuse rather than go without training
        more, _ = F.select_pairs(candidates_static, n_train - len(train_pairs), bins, cfg["seed"] + 2,
                                 exclude=train_pairs)
        train_pairs += more
    n_dyn = counts["dynamic"]
    dyn_pairs, dyn_report = F.select_pairs(candidates_dynamic, n_dyn, bins, cfg["seed"] + 3,
                                           exclude=static_pairs + train_pairs)
    if len(dyn_pairs) < n_dyn:
        more, _ = F.select_pairs(candidates_dynamic, n_dyn - len(dyn_pairs), bins, cfg["seed"] + 4,
                                 exclude=dyn_pairs)
        dyn_pairs += more
    n_tdyn = counts["training_dynamic"]
    tdyn_pairs, _ = F.select_pairs(candidates_dynamic, n_tdyn, bins, cfg["seed"] + 5,
                                   exclude=static_pairs + train_pairs + dyn_pairs)
    if len(tdyn_pairs) < n_tdyn:
        more, _ = F.select_pairs(candidates_dynamic, n_tdyn - len(tdyn_pairs), bins, cfg["seed"] + 6)
        tdyn_pairs += more
    problems = []
    for what, got, want in (("static pairs", len(static_pairs), n_static_pairs),
                            ("training pairs", len(train_pairs), n_train),
                            ("dynamic pairs", len(dyn_pairs), n_dyn),
                            ("dynamic training pairs", len(tdyn_pairs), n_tdyn)):
        if got < want:
            problems.append(f"only {got} of {want} {what}: add features, datasets or views")
    for p in problems:
        log("warning: " + p)
    if dry_run:
        plan = {"static_bins": static_report, "dynamic_bins": dyn_report, "problems": problems,
                "pairs": {"static": len(static_pairs), "training": len(train_pairs), "dynamic": len(dyn_pairs),
                          "training_dynamic": len(tdyn_pairs)},
                "features": {v.name: len(v.features) for v in views},
                "candidate_pairs": {ds: len(p) for ds, p in candidates_static.items()},
                "backgrounds": backgrounds}
        with open(os.path.join(out, "plan.json"), "w") as f:
            json.dump(plan, f, indent=1)
        log("dry run: static pairs per separation bin (target -> achieved): " +
            ", ".join(f"{k} {static_report['target'][k]}->{v}" for k, v in static_report["achieved"].items()) +
            f"; per dataset {static_report['per_dataset']}; front side {static_report['front_side']}")
        log(f"dry run: wrote {os.path.join(out, 'plan.json')}; nothing else rendered")
        return plan

    # --- render -----------------------------------------------------------------------------
    e = cfg["ellipse"]
    rx, ry = e["rx"] * w, e["ry"] * w
    trials = []

    def ellipses_of(pair, projection):
        el = pair.ellipses[projection]
        return {side: {"cx": round(el[side][0], 3), "cy": round(el[side][1], 3), "rx": round(rx, 3),
                       "ry": round(ry, 3)} for side in ("left", "right")}

    def static_image(view: View, projection, dof, pair):
        if dof == "none":
            name = f"{projection[:5]}_nodof.png"
            focus = None
        else:
            feat = pair.front if dof == "front" else pair.back
            fid = "_".join(f"{x:.3f}" for x in feat.world)
            name = f"{projection[:5]}_focus_{fid}.png"
            focus = feat.world
        path = os.path.join(out, "images", view.name, name)
        msg = scrim.render(view.args(projection, dof != "none", focus, view.background, cfg), path)
        return path, focal_depth_of(msg) if dof != "none" else None

    def trial_record(phase, pair: F.Pair, cond, projection, dof, src, kind, focal=None, extra=None):
        view = view_of[pair.view]
        rec = {
            "id": None, "phase": phase, "kind": kind, "src": os.path.relpath(src, out).replace(os.sep, "/"),
            "width": w, "height": h, "dataset": pair.dataset, "view": pair.view, "condition": cond,
            "condition_label": CONDITION_LABELS[cond], "projection": projection, "dof": dof,
            "separation": round(pair.separation, 5), "separation_bin": pair.bin, "front_side": pair.front_side,
            "front_world": [round(x, 4) for x in pair.front.world], "back_world": [round(x, 4) for x in pair.back.world],
            "front_depth": round(pair.front_depth, 4), "back_depth": round(pair.back_depth, 4),
            "volume_depth": round(view.depth_span, 4), "focal_depth": focal,
            "ellipses": ellipses_of(pair, projection), "background": view.background,
            "pair_id": None,
        }
        rec.update(extra or {})
        return rec

    pair_ids = {}

    def pid(pair):
        key = F._pair_key(pair)
        if key not in pair_ids:
            pair_ids[key] = f"P{len(pair_ids) + 1:03d}"
        return pair_ids[key]

    log(f"rendering {len(static_pairs)} static pairs x 6 conditions")
    static_trials = []
    for pair in static_pairs:
        for cond, projection, dof in CONDITIONS:
            path, focal = static_image(view_of[pair.view], projection, dof, pair)
            rec = trial_record("static", pair, cond, projection, dof, path, "image", focal)
            rec["pair_id"] = pid(pair)
            static_trials.append(rec)
    # Training: four with depth of field and three without (sec. 3.4.5), both projections.
    train_conds = ["front"] * tr["dof_front"] + ["back"] * tr["dof_back"] + ["none"] * tr["none"]
    rng.shuffle(train_conds)
    training = []
    for i, (pair, dof) in enumerate(zip(train_pairs, train_conds)):
        projection = "perspective" if i % 2 == 0 else "orthographic"
        cond = next(c for c, p, d in CONDITIONS if p == projection and d == dof)
        path, focal = static_image(view_of[pair.view], projection, dof, pair)
        rec = trial_record("training_static", pair, cond, projection, dof, path, "image", focal)
        rec["pair_id"] = pid(pair)
        training.append(rec)
    # Dynamic: one sweep video per view, the pairs' ellipses drawn over it.
    sw = cfg["sweep"]
    sweeps = {}

    def sweep_of(view: View):
        if view.name not in sweeps:
            path = os.path.join(out, "videos", f"{view.name}_sweep.{sw['format']}")
            args = view.args(sw["projection"], background=view.background, cfg=cfg, sweep=True)
            meta = scrim.sweep(args, path, sw["frames"], sw["fps"], sw["format"])
            sweeps[view.name] = (path, meta)
        return sweeps[view.name]

    dyn_trials = []
    for phase, plist in (("training_dynamic", tdyn_pairs), ("dynamic", dyn_pairs)):
        for pair in plist:
            view = view_of[pair.view]
            path, meta = sweep_of(view)
            extra = {"duration_s": meta["duration_s"],
                     "poster": os.path.relpath(meta["poster"], out).replace(os.sep, "/") if meta.get("poster") else None,
                     "front_in_focus_s": sweep_times(pair.front_depth, meta["near"], meta["far"], meta["frames"], meta["fps"]),
                     "back_in_focus_s": sweep_times(pair.back_depth, meta["near"], meta["far"], meta["frames"], meta["fps"])}
            rec = trial_record(phase, pair, "dynamic", sw["projection"], "sweep", path, "video", None, extra)
            rec["pair_id"] = pid(pair)
            dyn_trials.append(rec)

    # --- order, ids, previews, manifest ---------------------------------------------------------
    static_trials = _constrained_shuffle(static_trials, rng, key=lambda t: (t["dataset"], t["condition"]))
    dyn_main = _constrained_shuffle([t for t in dyn_trials if t["phase"] == "dynamic"], rng, key=lambda t: t["dataset"])
    ordered = training + static_trials + [t for t in dyn_trials if t["phase"] == "training_dynamic"] + dyn_main
    prefix = {"training_static": "T", "static": "S", "training_dynamic": "TD", "dynamic": "D"}
    numbers = {}
    for i, t in enumerate(ordered):
        numbers[t["phase"]] = numbers.get(t["phase"], 0) + 1
        t["id"] = f"{prefix[t['phase']]}{numbers[t['phase']]:03d}"
        t["order"] = numbers[t["phase"]]
    if cfg.get("previews", True):
        pdir = os.path.join(out, "previews")
        os.makedirs(pdir, exist_ok=True)
        for t in ordered:
            src = os.path.join(out, t["poster"] if t["kind"] == "video" else t["src"])
            if not os.path.exists(src):
                continue
            rgb = overlay.read_png(src)
            overlay.write_png(os.path.join(pdir, f"{t['id']}_{t['condition']}.png"),
                              overlay.draw(rgb, t["ellipses"].values(), thickness=e.get("thickness", 2)))

    manifest = {
        "version": 1, "name": cfg["name"],
        "created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "config": os.path.relpath(os.path.abspath(config_path), REPO),
        "image_size": [w, h], "conditions": [c for c, _, _ in CONDITIONS] + ["dynamic"],
        "condition_labels": CONDITION_LABELS, "settings": cfg["experiment"],
        "counts": {p: sum(t["phase"] == p for t in ordered) for p in prefix},
        "datasets": sorted({t["dataset"] for t in ordered}),
        "trials": ordered,
    }
    with open(os.path.join(out, "manifest.json"), "w") as f:
        json.dump(manifest, f, indent=1)
    columns = ["id", "phase", "order", "kind", "src", "dataset", "view", "condition", "projection", "dof",
               "separation", "separation_bin", "front_side", "pair_id", "front_depth", "back_depth", "volume_depth",
               "focal_depth", "left_cx", "left_cy", "right_cx", "right_cy", "rx", "ry", "background"]
    with open(os.path.join(out, "manifest.csv"), "w", newline="") as f:
        wr = csv.writer(f)
        wr.writerow(columns)
        for t in ordered:
            el = t["ellipses"]
            wr.writerow([t["id"], t["phase"], t["order"], t["kind"], t["src"], t["dataset"], t["view"], t["condition"],
                         t["projection"], t["dof"], t["separation"], t["separation_bin"], t["front_side"], t["pair_id"],
                         t["front_depth"], t["back_depth"], t["volume_depth"], t["focal_depth"],
                         el["left"]["cx"], el["left"]["cy"], el["right"]["cx"], el["right"]["cy"],
                         el["left"]["rx"], el["left"]["ry"], "%.4f" % t["background"][0]])
    summary = {
        "out": out, "backgrounds": backgrounds, "static_bins": static_report, "dynamic_bins": dyn_report,
        "counts": manifest["counts"], "problems": problems, "renders": scrim.renders, "cached": scrim.cached,
        "static_separation_trials": {label: 6 * n for label, n in static_report["achieved"].items()},
        "features": {v.name: len(v.features) for v in views},
    }
    with open(os.path.join(out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1)
    log(f"wrote {out}/manifest.json: " + ", ".join(f"{n} {p}" for p, n in manifest["counts"].items()) +
        f" ({scrim.renders} renders, {scrim.cached} cached)")
    log("static trials per separation bin: " + ", ".join(f"{k} {v}" for k, v in summary["static_separation_trials"].items()))
    return manifest


def main(argv=None):
    ap = argparse.ArgumentParser(description="Generate the depth-of-field study's stimuli with scrim")
    ap.add_argument("config", help="study configuration (JSON), e.g. study/config/example.json")
    ap.add_argument("--out", help="output folder (default study/out/NAME)")
    ap.add_argument("--scrim", help="scrim executable (default build/bin/scrim, or $SCRIM)")
    ap.add_argument("--dry-run", action="store_true",
                    help="find features and choose the pairs, report the separation bins, render no stimuli")
    a = ap.parse_args(argv)
    try:
        generate(a.config, a.out, a.scrim, a.dry_run)
    except ScrimError as err:
        print(f"generate_stimuli: {err}", file=sys.stderr)
        return 1
    return 0
