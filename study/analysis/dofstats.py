"""Statistics of the depth-of-field study (sec. 3.5-3.6): correctness and response time per
condition and dataset, repeated-measures ANOVAs with the Greenhouse-Geisser correction,
post-hoc pairwise tests (Holm and Bonferroni), the plots of Figs. 3.7-3.10, an HTML report.

Units of analysis: every participant's mean per cell (condition, or dataset x condition) over
that participant's trials; the ANOVAs are within-subject (every participant saw every
condition). Standard errors are sd / sqrt(n) over the participants' means (n participants).
"""
from __future__ import annotations

import glob
import html
import json
import math
import os
import warnings

import numpy as np
import pandas as pd

STATIC_CONDITIONS = ["ortho", "ortho-dof-front", "ortho-dof-back", "persp", "persp-dof-front", "persp-dof-back"]
LABELS = {"ortho": "Orthographic", "ortho-dof-front": "Ortho DoF Front", "ortho-dof-back": "Ortho DoF Back",
          "persp": "Perspective", "persp-dof-front": "Persp DoF Front", "persp-dof-back": "Persp DoF Back",
          "dynamic": "Dynamic"}
DV_LABELS = {"correct": "correctness", "rt_ms": "response time"}
COLORS = {"ortho": "#9e9e9e", "ortho-dof-front": "#64b5f6", "ortho-dof-back": "#e57373", "persp": "#424242",
          "persp-dof-front": "#1565c0", "persp-dof-back": "#c62828", "dynamic": "#2e7d32"}


# --- loading ------------------------------------------------------------------------------------
# The columns of a participant's CSV that the analysis reads.
REQUIRED_COLUMNS = ("participant", "phase", "trial", "dataset", "condition", "separation", "separation_bin", "answer",
                    "correct", "rt_ms")


def load_results(folder: str) -> tuple[pd.DataFrame, list[str]]:
    """All participants' CSVs in `folder` (one per participant). Returns (trials, notes)."""
    files = sorted(glob.glob(os.path.join(folder, "*.csv")))
    if not files:
        raise SystemExit(f"analyze: no CSV files in {folder}")
    frames, notes, seen = [], [], {}
    for f in files:
        df = pd.read_csv(f, dtype={"participant": str, "stimulus_id": str, "answer": str})
        if "participant" not in df.columns:
            notes.append(f"{os.path.basename(f)}: not a results file (no participant column), left out")
            continue
        missing = [c for c in REQUIRED_COLUMNS if c not in df.columns]
        if missing:
            raise SystemExit(f"analyze: {f} lacks the column{'s' if len(missing) > 1 else ''} {', '.join(missing)} that "
                             f"the analysis reads (a results file of the experiment has {', '.join(REQUIRED_COLUMNS)}); "
                             "was it written by an older version of the experiment, or edited?")
        pid = str(df["participant"].dropna().iloc[0]) if df["participant"].notna().any() else os.path.splitext(
            os.path.basename(f))[0]
        if pid in seen:
            new = os.path.splitext(os.path.basename(f))[0]
            notes.append(f"{os.path.basename(f)}: participant id {pid} also in {seen[pid]}; analysed as '{new}'")
            pid = new
        seen[pid] = os.path.basename(f)
        df["participant"] = pid
        df["source_file"] = os.path.basename(f)
        frames.append(df)
    data = pd.concat(frames, ignore_index=True)
    trials = data[data["phase"].isin(["static", "dynamic"])].copy()
    trials["correct"] = pd.to_numeric(trials["correct"], errors="coerce")
    trials["rt_ms"] = pd.to_numeric(trials["rt_ms"], errors="coerce")
    trials["separation"] = pd.to_numeric(trials["separation"], errors="coerce")
    missing = trials["answer"].isna() | trials["correct"].isna()
    if missing.any():
        notes.append(f"{int(missing.sum())} trials without an answer left out")
        trials = trials[~missing]
    return trials, notes


def questionnaires(folder: str) -> pd.DataFrame:
    rows = []
    for f in sorted(glob.glob(os.path.join(folder, "*.csv"))):
        df = pd.read_csv(f, dtype=str)
        if "phase" in df.columns:
            q = df[df["phase"] == "questionnaire"]
            rows += [{"participant": r.participant, "question": r.stimulus_id, "answer": r.answer} for r in q.itertuples()]
    return pd.DataFrame(rows, columns=["participant", "question", "answer"])


# --- descriptive statistics ---------------------------------------------------------------------
def subject_means(trials: pd.DataFrame, by: list[str], dv: str) -> pd.DataFrame:
    return trials.groupby(["participant", *by], observed=True)[dv].mean().reset_index()


def summary(subject: pd.DataFrame, by: list[str], dv: str) -> pd.DataFrame:
    g = subject.groupby(by, observed=True)[dv]
    out = g.agg(["mean", "std", "count"]).reset_index()
    out["se"] = out["std"] / np.sqrt(out["count"])
    return out.rename(columns={"count": "n"})


def complete_cases(subject: pd.DataFrame, within: list[str], dv: str):
    """Participants who have every cell of `within` (a repeated-measures ANOVA needs them)."""
    cells = subject.groupby(within, observed=True).ngroups
    have = subject.dropna(subset=[dv]).groupby("participant")[within[0]].size()
    keep = have[have == cells].index
    dropped = sorted(set(subject["participant"]) - set(keep))
    return subject[subject["participant"].isin(keep)], dropped


# --- Greenhouse-Geisser ---------------------------------------------------------------------------
def helmert(k: int) -> np.ndarray:
    """k x (k-1) orthonormal contrasts."""
    h = np.zeros((k, k - 1))
    for j in range(1, k):
        h[:j, j - 1] = 1.0 / j
        h[j, j - 1] = -1.0
        h[:, j - 1] /= np.linalg.norm(h[:, j - 1])
    return h


def gg_epsilon(wide: np.ndarray, contrasts: np.ndarray) -> float:
    """Greenhouse-Geisser epsilon of an effect: wide is subjects x cells, contrasts cells x q
    (orthonormal columns spanning the effect). eps = tr(S)^2 / (q tr(S^2)), S the covariance of
    the contrast scores."""
    scores = wide @ contrasts
    s = np.atleast_2d(np.cov(scores, rowvar=False))
    q = contrasts.shape[1]
    return float(np.trace(s) ** 2 / (q * np.trace(s @ s)))


def effect_contrasts(levels: list[int], effect: tuple[int, ...]) -> np.ndarray:
    """Orthonormal contrasts of a main effect or interaction in a full factorial within design
    (cells in row-major order of the factors)."""
    mats = []
    for i, k in enumerate(levels):
        mats.append(helmert(k) if i in effect else np.ones((k, 1)) / math.sqrt(k))
    c = mats[0]
    for m in mats[1:]:
        c = np.kron(c, m)
    return c


# --- ANOVAs -----------------------------------------------------------------------------------------
def rm_anova(subject: pd.DataFrame, dv: str, within: list[str], alpha=0.05, name="") -> list[dict]:
    """Repeated-measures ANOVA (one or two within factors) by pingouin, with the Greenhouse-
    Geisser correction: pingouin's epsilon and corrected p for one factor; for two factors
    epsilon is computed here from each effect's contrast scores (pingouin warns that its
    interaction epsilon can be inaccurate). One dict per effect."""
    import pingouin as pg
    data, dropped = complete_cases(subject, within, dv)
    n = data["participant"].nunique()
    if n < 2:
        return [{"test": name, "dv": dv, "effect": " x ".join(within), "error": "fewer than 2 complete participants",
                 "n": n}]
    levels = [sorted(data[w].unique(), key=_level_key) for w in within]
    if any(len(lv) < 2 for lv in levels):
        return [{"test": name, "dv": dv, "effect": " x ".join(within), "error": "a factor has one level", "n": n}]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        aov = pg.rm_anova(data=data, dv=dv, within=within if len(within) > 1 else within[0], subject="participant",
                          correction=True, detailed=True)
    # Wide table for epsilon: cells in row-major order of the factors' sorted levels.
    wide = data.pivot_table(index="participant", columns=within, values=dv)
    cols = pd.MultiIndex.from_product(levels) if len(within) > 1 else levels
    wide = wide.reindex(columns=cols).to_numpy()
    out = []
    rows = aov[aov["Source"] != "Error"] if len(within) == 1 else aov
    for _, r in rows.iterrows():
        src = r["Source"]
        if len(within) == 1:
            df1, df2 = float(r["DF"]), float(aov.loc[aov["Source"] == "Error", "DF"].iloc[0])
            ss_e = float(aov.loc[aov["Source"] == "Error", "SS"].iloc[0])
            effect = (0,)
        else:
            df1, df2 = float(r["ddof1"]), float(r["ddof2"])
            effect = tuple(i for i, w in enumerate(within) if w in [s.strip() for s in src.split("*")])
            ss_e = float(r["SS"]) * df2 / (df1 * float(r["F"])) if r["F"] > 0 else float("nan")
        F = float(r["F"])
        p_unc = float(r["p-unc"])
        eps_pg = float(r["eps"]) if "eps" in r and pd.notna(r["eps"]) else None
        p_gg_pg = float(r["p-GG-corr"]) if "p-GG-corr" in r and pd.notna(r["p-GG-corr"]) else None
        if df1 <= 1:
            eps, p_gg = 1.0, p_unc
        elif len(within) == 1 and eps_pg is not None and p_gg_pg is not None:
            eps, p_gg = eps_pg, p_gg_pg  # pingouin's, as it is
        else:
            from scipy.stats import f as fdist
            eps = gg_epsilon(wide, effect_contrasts([len(lv) for lv in levels], effect))
            eps = min(1.0, max(eps, 1.0 / df1))
            p_gg = float(fdist.sf(F, df1 * eps, df2 * eps))
        ss = float(r["SS"])
        out.append({
            "test": name, "dv": dv, "effect": src if len(within) > 1 else within[0], "n": n,
            "dropped": dropped, "F": F, "df1": df1, "df2": df2, "p_unc": p_unc, "eps": eps,
            "df1_gg": df1 * eps, "df2_gg": df2 * eps, "p_gg": p_gg,
            "eps_pingouin": eps_pg, "p_gg_pingouin": p_gg_pg,
            "np2": ss / (ss + ss_e) if ss + ss_e > 0 else float("nan"),
            "ng2": float(r["ng2"]) if "ng2" in r and pd.notna(r["ng2"]) else None,
            "significant": bool(p_gg < alpha),
        })
    return out


def _level_key(v):
    return (STATIC_CONDITIONS + ["dynamic"]).index(v) if v in STATIC_CONDITIONS + ["dynamic"] else (99, str(v))


def posthoc(subject: pd.DataFrame, dv: str, within: str) -> pd.DataFrame:
    """Pairwise paired t-tests between the levels, Holm- and Bonferroni-corrected (pingouin)."""
    import pingouin as pg
    data, _ = complete_cases(subject, [within], dv)
    if data["participant"].nunique() < 2 or data[within].nunique() < 2:
        return pd.DataFrame()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        holm = pg.pairwise_tests(data=data, dv=dv, within=within, subject="participant", padjust="holm")
        bonf = pg.pairwise_tests(data=data, dv=dv, within=within, subject="participant", padjust="bonf")
    out = holm[["A", "B", "T", "dof", "p-unc", "p-corr", "hedges"]].rename(columns={"p-unc": "p_unc", "p-corr": "p_holm"})
    out["p_bonf"] = bonf["p-corr"].to_numpy()
    return out


def format_test(t: dict) -> str:
    if "error" in t:
        return f"{t['effect']}: not tested ({t['error']})"
    p = t["p_gg"]
    ptxt = "p < .001" if p < 0.001 else f"p = {p:.3f}"
    sizes = f"η²p = {t['np2']:.3f}" + (f", η²G = {t['ng2']:.3f}" if t.get("ng2") is not None else "")
    if t["df1"] <= 1:  # one degree of freedom: sphericity holds, nothing to correct
        core = f"F({t['df1']:.0f}, {t['df2']:.0f}) = {t['F']:.3f}, {ptxt} (ε = 1), {sizes}"
    else:
        core = (f"F({t['df1_gg']:.2f}, {t['df2_gg']:.2f}) = {t['F']:.3f}, {ptxt} (Greenhouse-Geisser, "
                f"ε = {t['eps']:.3f}; uncorrected F({t['df1']:.0f}, {t['df2']:.0f}), p = {t['p_unc']:.3g}), {sizes}")
    verdict = "a significant effect" if t["significant"] else "no significant effect"
    return f"{verdict} of {t['effect']} on {DV_LABELS.get(t['dv'], t['dv'])}: {core}; n = {t['n']}"


# --- plots ------------------------------------------------------------------------------------------
def _bars(ax, means, ses, labels, colors):
    x = np.arange(len(means))
    ax.bar(x, means, yerr=np.nan_to_num(np.asarray(ses, float)), color=colors, capsize=4, edgecolor="black", linewidth=0.5)
    ax.set_xticks(x)
    ax.set_xticklabels(labels, rotation=30, ha="right")


def _grouped(ax, table, groups, series, dv, ylabel):
    width = 0.8 / max(len(series), 1)
    x = np.arange(len(groups))
    for i, s in enumerate(series):
        sub = table[table["condition"] == s].set_index("dataset").reindex(groups)
        ax.bar(x + (i - (len(series) - 1) / 2) * width, sub["mean"], width, yerr=np.nan_to_num(sub["se"].to_numpy(float)), capsize=2,
               color=COLORS.get(s, None), edgecolor="black", linewidth=0.4, label=LABELS.get(s, s))
    ax.set_xticks(x)
    ax.set_xticklabels(groups)
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=7, ncol=4, loc="upper center", bbox_to_anchor=(0.5, -0.08), frameon=False)


def figures(trials: pd.DataFrame, out_dir: str) -> dict:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    os.makedirs(out_dir, exist_ok=True)
    made = {}
    st = trials[trials["phase"] == "static"]
    dyn = trials[trials["phase"] == "dynamic"]
    conds = [c for c in STATIC_CONDITIONS if c in set(st["condition"])]

    def save(fig, name, caption):
        path = os.path.join(out_dir, name)
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)
        made[name] = caption

    if len(st):
        for dv, name, ylabel, cap in (("correct", "fig3_7a_correctness_by_condition.png", "correct (fraction)",
                                        "Fig. 3.7 (a): average correctness per condition (static), ± standard error"),
                                       ("rt_ms", "fig3_7b_rt_by_condition.png", "response time (ms)",
                                        "Fig. 3.7 (b): mean response time per condition (static), ± standard error")):
            s = summary(subject_means(st, ["condition"], dv), ["condition"], dv).set_index("condition").reindex(conds)
            fig, ax = plt.subplots(figsize=(6, 4))
            _bars(ax, s["mean"], s["se"], [LABELS[c] for c in conds], [COLORS[c] for c in conds])
            ax.set_ylabel(ylabel)
            if dv == "correct":
                ax.set_ylim(0, 1)
                ax.axhline(0.5, color="grey", linestyle=":", linewidth=1)
            save(fig, name, cap)
        datasets = sorted(set(trials["dataset"]))
        both = pd.concat([st, dyn]) if len(dyn) else st
        s = summary(subject_means(both, ["dataset", "condition"], "correct"), ["dataset", "condition"], "correct")
        fig, ax = plt.subplots(figsize=(max(6, 1.6 * len(datasets)), 4.6))
        _grouped(ax, s, datasets, conds + (["dynamic"] if len(dyn) else []), "correct", "correct (fraction)")
        ax.set_ylim(0, 1.05)
        save(fig, "fig3_8a_correctness_by_dataset.png",
             "Fig. 3.8 (a): average correctness per dataset and condition, static and dynamic, ± standard error")
        s = summary(subject_means(st, ["dataset", "condition"], "rt_ms"), ["dataset", "condition"], "rt_ms")
        fig, ax = plt.subplots(figsize=(max(6, 1.6 * len(datasets)), 4.6))
        _grouped(ax, s, sorted(set(st["dataset"])), conds, "rt_ms", "response time (ms)")
        save(fig, "fig3_8b_rt_by_dataset.png",
             "Fig. 3.8 (b): mean response time per dataset and condition (static), ± standard error")
        if st["separation_bin"].notna().any():
            s = summary(subject_means(st, ["separation_bin", "condition"], "correct"), ["separation_bin", "condition"],
                        "correct")
            bins = sorted(s["separation_bin"].unique(), key=lambda b: float(str(b).split("-")[0]) if
                          str(b).split("-")[0].replace(".", "").isdigit() else 0)
            fig, ax = plt.subplots(figsize=(6, 4))
            for c in conds:
                sub = s[s["condition"] == c].set_index("separation_bin").reindex(bins)
                ax.errorbar(range(len(bins)), sub["mean"], yerr=np.nan_to_num(sub["se"].to_numpy(float)), marker="o", capsize=3, color=COLORS[c],
                            label=LABELS[c])
            ax.set_xticks(range(len(bins)))
            ax.set_xticklabels(bins)
            ax.set_xlabel("separation (of the volume's depth)")
            ax.set_ylabel("correct (fraction)")
            ax.set_ylim(0, 1.05)
            ax.legend(fontsize=7, ncol=3, loc="upper center", bbox_to_anchor=(0.5, -0.16), frameon=False)
            save(fig, "correctness_by_separation.png", "Correctness per separation bin (Table 3.3) and condition")
    if len(dyn):
        s = summary(subject_means(dyn, ["dataset"], "correct"), ["dataset"], "correct")
        fig, ax = plt.subplots(figsize=(6, 4))
        _bars(ax, s["mean"], s["se"], list(s["dataset"]), [COLORS["dynamic"]] * len(s))
        ax.set_ylim(0, 1.05)
        ax.set_ylabel("correct (fraction)")
        save(fig, "fig3_9_dynamic_by_dataset.png", "Fig. 3.9: average correctness of the videos per dataset")
        d = dyn.copy()
        d["position"] = pd.to_numeric(d["trial"], errors="coerce")
        s = summary(subject_means(d, ["position"], "correct"), ["position"], "correct")
        fig, ax = plt.subplots(figsize=(6, 4))
        ax.errorbar(s["position"], s["mean"], yerr=np.nan_to_num(s["se"].to_numpy(float)), marker="o", capsize=3, color=COLORS["dynamic"])
        ax.set_xlabel("video shown as number")
        ax.set_ylabel("correct (fraction)")
        ax.set_ylim(0, 1.05)
        save(fig, "fig3_10_dynamic_by_order.png", "Fig. 3.10: correctness of the videos in the order they were shown")
    return made


# --- the whole analysis -----------------------------------------------------------------------------
def analyse(folder: str, out_dir: str, alpha=0.05, rt_correct_only=False, rt_max_ms=None) -> dict:
    trials, notes = load_results(folder)
    os.makedirs(out_dir, exist_ok=True)
    st = trials[trials["phase"] == "static"].copy()
    dyn = trials[trials["phase"] == "dynamic"].copy()
    rt = st
    if rt_correct_only:
        rt = rt[rt["correct"] == 1]
        notes.append("response times: correct answers only")
    if rt_max_ms:
        n = int((rt["rt_ms"] > rt_max_ms).sum())
        rt = rt[rt["rt_ms"] <= rt_max_ms]
        notes.append(f"response times: {n} trials slower than {rt_max_ms} ms left out")
    res = {"folder": os.path.abspath(folder), "alpha": alpha, "notes": notes,
           "participants": sorted(trials["participant"].unique().tolist()),
           "n_trials": {"static": int(len(st)), "dynamic": int(len(dyn))}, "tests": [], "posthoc": {}, "tables": {}}
    tests = res["tests"]
    if len(st):
        sc = subject_means(st, ["condition"], "correct")
        sr = subject_means(rt, ["condition"], "rt_ms")
        tests += rm_anova(sc, "correct", ["condition"], alpha, "static correctness, 6 conditions (one-way)")
        tests += rm_anova(sr, "rt_ms", ["condition"], alpha, "static response time, 6 conditions (one-way)")
        # The six conditions as projection x depth of field.
        for frame, dv in ((st, "correct"), (rt, "rt_ms")):
            f = frame.copy()
            f["projection_f"] = f["condition"].str.split("-").str[0]
            f["dof_f"] = f["condition"].map(lambda c: "front" if c.endswith("front") else "back" if c.endswith("back") else "none")
            tests += rm_anova(subject_means(f, ["projection_f", "dof_f"], dv).rename(
                columns={"projection_f": "projection", "dof_f": "dof"}), dv, ["projection", "dof"], alpha,
                f"static {'correctness' if dv == 'correct' else 'response time'}, projection x depth of field")
        if st["dataset"].nunique() > 1:
            tests += rm_anova(subject_means(st, ["dataset", "condition"], "correct"), "correct", ["dataset", "condition"],
                              alpha, "static correctness, dataset x condition (two-way)")
            tests += rm_anova(subject_means(rt, ["dataset", "condition"], "rt_ms"), "rt_ms", ["dataset", "condition"],
                              alpha, "static response time, dataset x condition (two-way)")
        pair = rt[rt["condition"].isin(["persp", "persp-dof-front"])]
        if pair["condition"].nunique() == 2:
            tests += rm_anova(subject_means(pair, ["condition"], "rt_ms"), "rt_ms", ["condition"], alpha,
                              "response time, perspective vs perspective DoF front")
        res["posthoc"]["correct"] = posthoc(sc, "correct", "condition")
        res["posthoc"]["rt_ms"] = posthoc(sr, "rt_ms", "condition")
        res["tables"]["by_condition"] = summary(sc, ["condition"], "correct").merge(
            summary(sr, ["condition"], "rt_ms"), on="condition", suffixes=("_correct", "_rt_ms"))
        res["tables"]["by_dataset_condition"] = summary(
            subject_means(st, ["dataset", "condition"], "correct"), ["dataset", "condition"], "correct").merge(
            summary(subject_means(rt, ["dataset", "condition"], "rt_ms"), ["dataset", "condition"], "rt_ms"),
            on=["dataset", "condition"], suffixes=("_correct", "_rt_ms"))
    if len(dyn):
        res["tables"]["dynamic_by_dataset"] = summary(subject_means(dyn, ["dataset"], "correct"), ["dataset"], "correct")
        both = pd.concat([st[st["condition"] == "persp-dof-front"], dyn])
        if both["condition"].nunique() == 2:
            tests += rm_anova(subject_means(both, ["condition"], "correct"), "correct", ["condition"], alpha,
                              "correctness, perspective DoF front (static) vs dynamic")
            if both["dataset"].nunique() > 1:
                tests += rm_anova(subject_means(both, ["dataset", "condition"], "correct"), "correct",
                                  ["dataset", "condition"], alpha,
                                  "correctness, dataset x (DoF front vs dynamic) (two-way)")
    figs = figures(trials, os.path.join(out_dir, "figures"))
    res["figures"] = figs
    # Files: tables as CSV, the tests as JSON, the report.
    tdir = os.path.join(out_dir, "tables")
    os.makedirs(tdir, exist_ok=True)
    for name, t in res["tables"].items():
        t.to_csv(os.path.join(tdir, f"{name}.csv"), index=False)
    for dv, t in res["posthoc"].items():
        t.to_csv(os.path.join(tdir, f"posthoc_{dv}.csv"), index=False)
    subject_means(trials, ["phase", "condition"], "correct").to_csv(os.path.join(tdir, "participant_means.csv"),
                                                                    index=False)
    q = questionnaires(folder)
    q.to_csv(os.path.join(tdir, "questionnaire.csv"), index=False)
    with open(os.path.join(out_dir, "results.json"), "w") as f:
        json.dump({k: v for k, v in res.items() if k not in ("tables", "posthoc")} |
                  {"posthoc": {k: v.to_dict(orient="records") for k, v in res["posthoc"].items()}}, f, indent=1,
                  default=_json_default)
    write_html(res, q, os.path.join(out_dir, "report.html"))
    return res


def _json_default(o):
    if isinstance(o, (np.integer,)):
        return int(o)
    if isinstance(o, (np.floating,)):
        return float(o)
    if isinstance(o, (np.bool_,)):
        return bool(o)
    return str(o)


def write_html(res: dict, q: pd.DataFrame, path: str) -> None:
    e = html.escape
    parts = [f"""<!DOCTYPE html><html lang="en"><head><meta charset="utf-8"><title>Depth-of-field study: results</title>
<style>body{{font-family:system-ui,sans-serif;max-width:70em;margin:2em auto;padding:0 1em;color:#222}}
table{{border-collapse:collapse;margin:0.6em 0;font-size:0.9em}}td,th{{border:1px solid #ccc;padding:2px 8px;text-align:right}}
th{{background:#f0f0f0}}.sig{{color:#1b5e20;font-weight:600}}.ns{{color:#555}}img{{max-width:100%;border:1px solid #ddd;margin:0.5em 0}}
figure{{display:inline-block;max-width:48%;margin:0.5em 1%;vertical-align:top}}figcaption{{font-size:0.85em}}</style></head><body>
<h1>Depth-of-field study: results</h1>
<p>{len(res['participants'])} participants ({e(', '.join(res['participants']))}); {res['n_trials']['static']} static and
{res['n_trials']['dynamic']} dynamic trials, from <code>{e(res['folder'])}</code>. Significance level α = {res['alpha']}.
Means are over participants' means; error bars and SE are sd/√n over participants. ANOVAs are within-subject with the
Greenhouse-Geisser correction (F with corrected degrees of freedom, corrected p, ε); η²p is partial eta squared, η²G
generalised eta squared.</p>"""]
    if res["notes"]:
        parts.append("<h2>Notes</h2><ul>" + "".join(f"<li>{e(n)}</li>" for n in res["notes"]) + "</ul>")
    parts.append("<h2>Tests</h2><ul>")
    for t in res["tests"]:
        cls = "sig" if t.get("significant") else "ns"
        parts.append(f"<li><b>{e(t['test'])}</b>: <span class='{cls}'>{e(format_test(t))}</span>"
                     + (f" (left out, incomplete: {e(', '.join(t['dropped']))})" if t.get("dropped") else "") + "</li>")
    parts.append("</ul>")
    for dv, title in (("correct", "correctness"), ("rt_ms", "response time")):
        t = res["posthoc"].get(dv)
        if t is not None and len(t):
            tt = t.copy()
            tt["A"] = tt["A"].map(lambda c: LABELS.get(c, c))
            tt["B"] = tt["B"].map(lambda c: LABELS.get(c, c))
            parts.append(f"<h3>Post-hoc pairwise tests, {title} (paired t, Holm and Bonferroni)</h3>"
                         + tt.to_html(index=False, float_format=lambda v: f"{v:.4g}"))
    for name, t in res["tables"].items():
        tt = t.copy()
        if "condition" in tt.columns:
            tt["condition"] = tt["condition"].map(lambda c: LABELS.get(c, c))
        parts.append(f"<h3>{e(name.replace('_', ' '))}</h3>" + tt.to_html(index=False, float_format=lambda v: f"{v:.4g}"))
    parts.append("<h2>Figures</h2>")
    for name, cap in res["figures"].items():
        parts.append(f"<figure><img src='figures/{e(name)}' alt='{e(cap)}'><figcaption>{e(cap)}</figcaption></figure>")
    if len(q):
        parts.append("<h2>Questionnaire</h2>" + q.pivot_table(index="participant", columns="question", values="answer",
                                                                aggfunc="first").to_html())
    parts.append("</body></html>")
    with open(path, "w") as f:
        f.write("\n".join(parts))
