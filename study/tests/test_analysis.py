#!/usr/bin/env python3
"""Tests of the analysis: python3 study/tests/test_analysis.py

Simulated participants (25, the dissertation's number) answer 150 static trials (5 datasets x
6 conditions x 5) and 20 videos, written as the experiment writes its CSVs. With a known
effect (depth of field on the front feature raises accuracy and speeds answers) the one
command `study/analysis/analyze.py` must find it, and its F, degrees of freedom and p must equal
values computed here independently: statsmodels' AnovaRM for F, dfs and the uncorrected p, and
this file's own Greenhouse-Geisser epsilon (eigenvalues of the double-centred covariance
matrix, not the contrast construction the analysis uses); post-hoc p against scipy's paired
t-tests with a Holm correction written here. Without an effect it must report none.
Exit status 0 only if every check passes.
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

_python.ensure(("numpy", "scipy", "pandas", "statsmodels", "pingouin", "matplotlib"))
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from scipy import stats  # noqa: E402
from statsmodels.stats.anova import AnovaRM  # noqa: E402

CONDITIONS = ["ortho", "ortho-dof-front", "ortho-dof-back", "persp", "persp-dof-front", "persp-dof-back"]
DATASETS = ["aneurysm", "backpack", "bonsai", "flame", "rmi"]
COLUMNS = ["participant", "session_started", "phase", "trial", "stimulus_id", "pair_id", "dataset", "view", "condition",
           "projection", "dof", "separation", "separation_bin", "front_side", "answer", "correct", "rt_ms", "device",
           "button", "attempts", "early_presses", "image", "video_error", "display_scale", "user_agent"]

passed = failed = 0


def check(cond, what):
    global passed, failed
    if cond:
        passed += 1
    else:
        failed += 1
        print(f"FAIL: {what}", file=sys.stderr)


def close(a, b, rel=1e-7, abs_=1e-10):
    return a is not None and b is not None and abs(a - b) <= max(abs_, rel * max(abs(a), abs(b)))


def simulate(folder, n=25, seed=1, dof_front_gain=0.25, rt_gain=-450.0):
    """Writes n participants' CSVs. Baseline accuracy 0.62 (perspective +0.08), DoF front +gain,
    DoF back -0.05*scale; RT log-normal around 2.6 s, DoF front shifts it by rt_gain."""
    rng = np.random.default_rng(seed)
    effect_scale = 1.0 if dof_front_gain else 0.0
    for s in range(n):
        pid = f"S{s + 1:02d}"
        ability = rng.normal(0, 0.06)
        speed = rng.normal(0, 0.15)
        rows, k = [], 0
        trials = [(ds, c) for ds in DATASETS for c in CONDITIONS for _ in range(5)]
        rng.shuffle(trials)
        for ds, c in trials:
            k += 1
            p = 0.62 + ability + (0.08 * effect_scale if c.startswith("persp") else 0)
            if c.endswith("dof-front"):
                p += dof_front_gain
            if c.endswith("dof-back"):
                p -= 0.05 * effect_scale
            p = min(max(p, 0.02), 0.98)
            front = "left" if rng.random() < 0.5 else "right"
            ok = rng.random() < p
            rt = np.exp(np.log(2600) + speed + rng.normal(0, 0.35)) + (rt_gain if c.endswith("dof-front") else 0)
            sep = rng.uniform(0.05, 0.6)
            rows.append({"participant": pid, "session_started": "2024-01-01T00:00:00Z", "phase": "static", "trial": k,
                         "stimulus_id": f"S{k:03d}", "dataset": ds, "condition": c,
                         "projection": "perspective" if c.startswith("persp") else "orthographic",
                         "dof": c.split("-")[-1] if "dof" in c else "none", "separation": round(sep, 4),
                         "separation_bin": f"{int(sep * 10) * 10}-{int(sep * 10) * 10 + 10}%", "front_side": front,
                         "answer": front if ok else ("right" if front == "left" else "left"), "correct": int(ok),
                         "rt_ms": int(max(rt, 200)), "device": "gamepad", "button": "4", "attempts": 1})
        for j in range(20):
            ds = DATASETS[j % 5]
            ok = rng.random() < min(0.98, 0.8 + ability)
            rows.append({"participant": pid, "phase": "dynamic", "trial": j + 1, "stimulus_id": f"D{j + 1:03d}",
                         "dataset": ds, "condition": "dynamic", "projection": "perspective", "dof": "sweep",
                         "separation": 0.3, "separation_bin": "30-40%", "front_side": "left",
                         "answer": "left" if ok else "right", "correct": int(ok), "rt_ms": 900, "attempts": 1})
        rows.append({"participant": pid, "phase": "questionnaire", "stimulus_id": "age", "answer": "21-30"})
        pd.DataFrame(rows, columns=COLUMNS).to_csv(os.path.join(folder, f"{pid}.csv"), index=False)


# --- independent formulas ---------------------------------------------------------------------------
def gg_double_centred(wide: np.ndarray) -> float:
    """Greenhouse-Geisser epsilon from the double-centred covariance matrix (k cells)."""
    k = wide.shape[1]
    s = np.cov(wide, rowvar=False)
    c = np.eye(k) - np.ones((k, k)) / k
    lam = np.linalg.eigvalsh(c @ s @ c)
    return float(lam.sum() ** 2 / ((k - 1) * (lam ** 2).sum()))


def gg_interaction(cube: np.ndarray) -> float:
    """Epsilon of the A x B interaction: subjects x a x b cell means, each subject's table
    double-centred (its interaction residual), the covariance of those residuals."""
    n, a, b = cube.shape
    r = cube - cube.mean(axis=2, keepdims=True) - cube.mean(axis=1, keepdims=True) + cube.mean(axis=(1, 2), keepdims=True)
    flat = r.reshape(n, a * b)
    lam = np.linalg.eigvalsh(np.cov(flat, rowvar=False))
    q = (a - 1) * (b - 1)
    lam = np.sort(lam)[::-1][:q]
    return float(lam.sum() ** 2 / (q * (lam ** 2).sum()))


def holm(p):
    p = np.asarray(p, float)
    order = np.argsort(p)
    m = len(p)
    adj = np.empty(m)
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, (m - rank) * p[i])
        adj[i] = min(1.0, running)
    return adj


def expected_oneway(trials, dv):
    means = trials.groupby(["participant", "condition"])[dv].mean().reset_index()
    aov = AnovaRM(means, dv, "participant", within=["condition"]).fit().anova_table
    F, df1, df2, p = (float(aov.iloc[0][c]) for c in ("F Value", "Num DF", "Den DF", "Pr > F"))
    wide = means.pivot(index="participant", columns="condition", values=dv)[CONDITIONS].to_numpy()
    eps = gg_double_centred(wide)
    return {"F": F, "df1": df1, "df2": df2, "p_unc": p, "eps": eps, "df1_gg": eps * df1, "df2_gg": eps * df2,
            "p_gg": float(stats.f.sf(F, eps * df1, eps * df2)), "wide": wide}


def expected_twoway(trials, dv):
    means = trials.groupby(["participant", "dataset", "condition"])[dv].mean().reset_index()
    aov = AnovaRM(means, dv, "participant", within=["dataset", "condition"]).fit().anova_table
    cube = np.stack([means[means["participant"] == p].pivot(index="dataset", columns="condition", values=dv)
                     .loc[DATASETS, CONDITIONS].to_numpy() for p in sorted(means["participant"].unique())])
    out = {}
    for name, row in aov.iterrows():
        F, df1, df2, p = (float(row[c]) for c in ("F Value", "Num DF", "Den DF", "Pr > F"))
        if name == "dataset":
            eps = gg_double_centred(cube.mean(axis=2))
        elif name == "condition":
            eps = gg_double_centred(cube.mean(axis=1))
        else:
            eps = gg_interaction(cube)
        out[name] = {"F": F, "df1": df1, "df2": df2, "p_unc": p, "eps": eps,
                     "p_gg": float(stats.f.sf(F, eps * df1, eps * df2))}
    return out


def run_analysis(folder, out):
    t = time.time()
    py = "/usr/bin/python3" if os.path.exists("/usr/bin/python3") else sys.executable
    proc = subprocess.run([py, os.path.join(STUDY, "analysis", "analyze.py"), folder, "-o", out],
                          capture_output=True, text=True)
    check(proc.returncode == 0, f"analyze.py exits 0 (stderr: {proc.stderr[-2000:]})")
    with open(os.path.join(out, "results.json")) as f:
        res = json.load(f)
    return res, proc.stdout, time.time() - t


def find(res, test, effect):
    for t in res["tests"]:
        if t["test"] == test and t["effect"] == effect:
            return t
    return None


def load_static(folder):
    frames = [pd.read_csv(os.path.join(folder, f)) for f in sorted(os.listdir(folder)) if f.endswith(".csv")]
    d = pd.concat(frames)
    return d[d["phase"] == "static"].copy()


def test_effect(tmp):
    folder = os.path.join(tmp, "effect")
    os.makedirs(folder)
    simulate(folder, seed=7)
    res, stdout, secs = run_analysis(folder, os.path.join(tmp, "effect_report"))
    print(f"analysis of 25 simulated participants with an effect: {secs:.1f} s")
    st = load_static(folder)
    for dv, test in (("correct", "static correctness, 6 conditions (one-way)"),
                     ("rt_ms", "static response time, 6 conditions (one-way)")):
        got, want = find(res, test, "condition"), expected_oneway(st, dv)
        check(got is not None, f"{test} reported")
        if not got:
            continue
        for k in ("F", "df1", "df2", "p_unc", "eps", "df1_gg", "df2_gg", "p_gg"):
            check(close(got[k], want[k], rel=1e-6), f"{test}: {k} = {got[k]} equals the independent {want[k]}")
        check(got["significant"] and got["p_gg"] < 0.001, f"{test}: the known effect is found (p = {got['p_gg']:.3g})")
        # Effect size: partial eta squared from the sums of squares, computed here.
        w = want["wide"]
        n, k = w.shape
        ss_cond = n * ((w.mean(axis=0) - w.mean()) ** 2).sum()
        ss_subj = k * ((w.mean(axis=1) - w.mean()) ** 2).sum()
        ss_err = ((w - w.mean()) ** 2).sum() - ss_cond - ss_subj
        check(close(got["np2"], ss_cond / (ss_cond + ss_err), rel=1e-6), f"{test}: partial eta squared")
        check(close(ss_cond / (k - 1) / (ss_err / ((k - 1) * (n - 1))), want["F"], rel=1e-9),
              f"{test}: F from the sums of squares agrees with statsmodels")
        text = "F({:.2f}, {:.2f}) = {:.3f}".format(want["df1_gg"], want["df2_gg"], want["F"])
        check(text in stdout, f"{test}: the printed result states {text}")
        # Post hoc: paired t-tests with Holm, computed here.
        ph = pd.DataFrame(res["posthoc"][dv])
        pairs = [(a, b) for i, a in enumerate(CONDITIONS) for b in CONDITIONS[i + 1:]]
        raw = []
        for a, b in pairs:
            ia, ib = CONDITIONS.index(a), CONDITIONS.index(b)
            raw.append(stats.ttest_rel(w[:, ia], w[:, ib]).pvalue)
        adj = holm(raw)
        lookup = {(r.A, r.B): r for r in ph.itertuples()}
        for (a, b), p_raw, p_adj in zip(pairs, raw, adj):
            r = lookup.get((a, b)) or lookup.get((b, a))
            check(r is not None and close(r.p_unc, p_raw, 1e-6) and close(r.p_holm, p_adj, 1e-6) and
                  close(r.p_bonf, min(1.0, p_raw * len(pairs)), 1e-6),
                  f"{test}: post-hoc {a} vs {b} (Holm {p_adj:.3g})")
        r = lookup.get(("persp", "persp-dof-front")) or lookup.get(("persp-dof-front", "persp"))
        check(r is not None and r.p_holm < 0.05, f"{test}: DoF front differs from perspective after Holm")
    # Two-way dataset x condition.
    want2 = expected_twoway(st, "correct")
    for effect, key in (("dataset", "dataset"), ("condition", "condition"), ("dataset * condition", "dataset:condition")):
        got = find(res, "static correctness, dataset x condition (two-way)", effect)
        check(got is not None, f"two-way effect {effect} reported")
        if got:
            for k in ("F", "df1", "df2", "p_unc", "eps", "p_gg"):
                check(close(got[k], want2[key][k], rel=1e-6),
                      f"two-way {effect}: {k} = {got[k]} equals the independent {want2[key][k]}")
    report = open(os.path.join(tmp, "effect_report", "report.html")).read()
    check("a significant effect of condition on correctness" in report, "the report states the effect")
    for fig in ("fig3_7a_correctness_by_condition.png", "fig3_7b_rt_by_condition.png",
                "fig3_8a_correctness_by_dataset.png", "fig3_8b_rt_by_dataset.png", "fig3_9_dynamic_by_dataset.png",
                "fig3_10_dynamic_by_order.png"):
        path = os.path.join(tmp, "effect_report", "figures", fig)
        check(os.path.exists(path) and os.path.getsize(path) > 5000 and f"figures/{fig}" in report,
              f"figure {fig} made and in the report")
    by = pd.read_csv(os.path.join(tmp, "effect_report", "tables", "by_condition.csv"))
    m = st.groupby(["participant", "condition"])["correct"].mean().groupby("condition").agg(["mean", "std", "count"])
    for c in CONDITIONS:
        row = by[by["condition"] == c].iloc[0]
        check(close(row["mean_correct"], m.loc[c, "mean"], 1e-9) and
              close(row["se_correct"], m.loc[c, "std"] / np.sqrt(m.loc[c, "count"]), 1e-9),
              f"mean and standard error of correctness for {c}")


def test_no_effect(tmp):
    folder = os.path.join(tmp, "null")
    os.makedirs(folder)
    simulate(folder, seed=11, dof_front_gain=0.0, rt_gain=0.0)
    res, stdout, secs = run_analysis(folder, os.path.join(tmp, "null_report"))
    print(f"analysis of 25 simulated participants without an effect: {secs:.1f} s")
    st = load_static(folder)
    for dv, test in (("correct", "static correctness, 6 conditions (one-way)"),
                     ("rt_ms", "static response time, 6 conditions (one-way)")):
        got, want = find(res, test, "condition"), expected_oneway(st, dv)
        check(got is not None and not got["significant"] and got["p_gg"] > 0.05,
              f"{test}: no effect reported without one (p = {got and got['p_gg']:.3g})")
        check(got is not None and close(got["F"], want["F"], 1e-6) and close(got["p_gg"], want["p_gg"], 1e-6),
              f"{test}: F and p equal the independent values")
        ph = pd.DataFrame(res["posthoc"][dv])
        check(len(ph) == 15 and (ph["p_holm"] >= 0.05).all(), f"{test}: no pairwise difference after Holm")
    report = open(os.path.join(tmp, "null_report", "report.html")).read()
    check("no significant effect of condition on correctness" in report, "the report says there is no effect")


def test_missing_column(tmp):
    """A results file without a column the analysis reads: a message naming the file and the column, no traceback."""
    folder = os.path.join(tmp, "old")
    os.makedirs(folder)
    simulate(folder, n=2, seed=3)
    name = sorted(f for f in os.listdir(folder) if f.endswith(".csv"))[1]
    d = pd.read_csv(os.path.join(folder, name))
    d.drop(columns=["separation_bin"]).to_csv(os.path.join(folder, name), index=False)
    py = "/usr/bin/python3" if os.path.exists("/usr/bin/python3") else sys.executable
    proc = subprocess.run([py, os.path.join(STUDY, "analysis", "analyze.py"), folder, "-o", os.path.join(tmp, "old_report")],
                          capture_output=True, text=True)
    check(proc.returncode != 0, "analyze.py fails on a file that lacks a column")
    check(name in proc.stderr and "separation_bin" in proc.stderr, f"the message names the file and the column: {proc.stderr}")
    check("Traceback" not in proc.stderr, f"no traceback: {proc.stderr[-500:]}")


def main():
    t0 = time.time()
    with tempfile.TemporaryDirectory() as tmp:
        test_effect(tmp)
        test_no_effect(tmp)
        test_missing_column(tmp)
    print(f"analysis tests: {time.time() - t0:.1f} s")
    print(f"{passed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
