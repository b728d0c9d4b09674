"""Your own experiments in `motorde stats`: per sweep (and per experiment that is not a paper
config) the table of every group with mean, std, median and IQR, the tests of `motorde compare`
across the sweep points (Friedman or repeated-measures ANOVA with its post-hoc, or a paired test
for two points; the test chosen from the data), the variants per point as a LaTeX table in the
style of jMetalPy's lab, and a generated summary.

A sweep point is an experiment whose resolved config holds ``sweep_point`` ({canonical key:
value}); the points of one sweep share the name before the first ``__``.
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from motorde.analysis import compare as cmp
from motorde.analysis import compare_output as cmp_out
from motorde.analysis.results import Experiment
from motorde.analysis.tables import Table, md_code, md_text

METRIC = "mean_abs_error"


def sweep_groups(experiments: dict[str, Experiment]) -> dict[str, list[Experiment]]:
    """{sweep base name: its points}, in name order."""
    groups: dict[str, list[Experiment]] = {}
    for exp in experiments.values():
        if exp.config.get("sweep_point"):
            groups.setdefault(exp.name.split("__")[0], []).append(exp)
    return groups


def swept_keys(members: list[Experiment]) -> list[str]:
    """The swept keys of one sweep, in the order of its points' labels."""
    keys: list[str] = []
    for exp in members:
        for k in exp.config.get("sweep_point") or {}:
            if k not in keys:
                keys.append(k)
    return keys


def _cell(v):
    return v if not isinstance(v, (list, dict)) else json.dumps(v)


def runs_frame(name: str, members: list[Experiment]) -> pd.DataFrame:
    """Every run of the points of one sweep (or of one experiment) as one frame in the layout of
    :func:`motorde.analysis.compare.load_runs`, plus one column per swept key."""
    frames = []
    for exp in members:
        df = exp.runs.copy()
        base, point = cmp.split_point(exp.name)
        df["experiment"] = base
        df["point"] = point
        df["base_seed"] = exp.config.get("base_seed", np.nan)
        for k, v in (exp.config.get("sweep_point") or {}).items():
            df[k] = _cell(v)
        frames.append(df)
    return pd.concat(frames, ignore_index=True, sort=False) if frames else pd.DataFrame()


@dataclass
class OwnAnalysis:
    name: str
    keys: list[str]
    tables: list[Table]
    text: list[str]                       # the generated summary (Markdown subset)
    latex: dict[str, str] = field(default_factory=dict)   # table name -> the jMetalPy-style .tex


def _summary_table(name: str, frame: pd.DataFrame, keys: list[str], sweep: bool, metric: str = METRIC,
                   lower: bool = True, unit: str = " (rad/s)") -> Table:
    rows = []
    ids = (["point"] if sweep else []) + ["algorithm", "variant"]
    for gkey, g in frame.groupby(ids, sort=False):
        gkey = gkey if isinstance(gkey, tuple) else (gkey,)
        lab = dict(zip(ids, gkey))
        r = cmp.summary_row("", "", g, metric, lower)
        rows.append({**{k: g[k].iloc[0] for k in keys}, "algorithm": lab["algorithm"], "variant": lab["variant"],
                     "runs": r["runs"], "diverged": int(g["diverged"].astype(bool).sum()) if "diverged" in g else
                     r["not finite"], "mean": r["mean"], "std": r["std"], "median": r["median"], "IQR": r["IQR"],
                     "best": r["best"], "worst": r["worst"], "u violations (runs)": r["u violations (runs)"]})
    cols = [*keys, "algorithm", "variant", "runs", "diverged", "mean", "std", "median", "IQR", "best", "worst",
            "u violations (runs)"]
    what = "per sweep point, algorithm and variant" if sweep else "per algorithm and variant"
    label = "mean |e|" if metric == METRIC else metric
    return Table(f"{'sweep' if sweep else 'user'}_{name}", f"{name}: per-run {label} {what}",
                 pd.DataFrame(rows, columns=cols),
                 [f"mean ± std (sample std of the per-run {'means' if metric == METRIC else 'values'}, ddof = 1), "
                  f"median, IQR (q3 - q1), best and worst of the runs' {label}{unit}; diverged runs are left out and make worst inf. u violations: runs whose "
                  "commanded u left [u_min, u_max] at some step (the actuator bounds)."])


def _violations_text(frame: pd.DataFrame, sweep: bool) -> list[str]:
    if "u_violations" not in frame:
        return []
    out = []
    ids = (["point"] if sweep else []) + ["algorithm", "variant"]
    for gkey, g in frame.groupby(ids, sort=False):
        gkey = gkey if isinstance(gkey, tuple) else (gkey,)
        n = int((pd.to_numeric(g["u_violations"], errors="coerce").fillna(0) > 0).sum())
        if n:
            lab = dict(zip(ids, gkey))
            where = f" at {md_text(lab['point'])}" if sweep and lab.get("point") else ""
            name = lab["variant"] if lab["algorithm"] == "mde" else lab["algorithm"]
            out.append(f"{n} of {len(g)} {md_text(name)} run(s){where}")
    return [f"**Actuator bounds**: u left [u_min, u_max] in {'; '.join(out)} (column `u violations (runs)`)."] \
        if out else []


def analyse(name: str, members: list[Experiment], n_boot: int = 2000, metric: str = METRIC,
            lower: bool = True, unit: str = " (rad/s)") -> OwnAnalysis | None:
    """The tables, tests and summary of one sweep (several points) or one experiment (one member),
    on the row column ``metric`` (the per-run mean |e| of the DC motor; a generic family's primary
    metric, in ``unit``), lower is better unless ``lower`` is False."""
    frame = runs_frame(name, members)
    if frame.empty or metric not in frame:
        return None
    frame[metric] = pd.to_numeric(frame[metric], errors="coerce")
    sweep = any(exp.config.get("sweep_point") for exp in members)
    keys = swept_keys(members) if sweep else []
    summ = _summary_table(name, frame, keys, sweep, metric, lower, unit)
    tables = [summ]
    text: list[str] = []
    latex: dict[str, str] = {}
    data = frame[frame[metric].notna()]
    if sweep and data["point"].nunique() > 1:
        by_point = cmp.compare(data, metric, by="point", lower_is_better=lower, n_boot=n_boot)
        ts = {t.name: t for t in cmp_out.tables(by_point)}
        omni = ts["compare_friedman"]
        if len(omni.frame):
            tables.append(Table(f"sweep_{name}_tests", f"{name}: the sweep points compared, per variant",
                                omni.frame, omni.notes))
            tables.append(Table(f"sweep_{name}_posthoc", f"{name}: post-hoc tests between the sweep points",
                                ts["compare_posthoc"].frame, ts["compare_posthoc"].notes))
        two = ts["compare_pairwise"].frame
        strata_omni = set(omni.frame["stratum"]) if len(omni.frame) else set()
        two = two[~two["stratum"].isin(strata_omni) & (two["family"] == "pairwise")]
        if len(two):
            tables.append(Table(f"sweep_{name}_pairs", f"{name}: the sweep points compared in pairs, per variant",
                                two.reset_index(drop=True), ts["compare_pairwise"].notes))
        tables.append(Table(f"sweep_{name}_test_choice", f"{name}: which test, per variant",
                            ts["compare_test_choice"].frame, ts["compare_test_choice"].notes))
        text += [f"Across the sweep points ({md_code(f'motorde compare --experiment {name}')}): " + p
                 for p in cmp_out.summary_text(by_point)]
    groups = data.groupby(["algorithm", "variant"]).ngroups
    if groups > 1:
        by_var = cmp.compare(data, metric, by="variant", lower_is_better=lower, n_boot=n_boot)
        tex, frame_v = cmp_out.latex_table(by_var)
        tname = f"{'sweep' if sweep else 'user'}_{name}_median_iqr"
        ref = list(dict.fromkeys(by_var.summary["group"]))[0]
        tables.append(Table(tname, f"{name}: median (IQR) per variant{' and point' if sweep else ''}, +/-/= against "
                           f"{ref}", frame_v, ["*: the lowest median of the row. The LaTeX file is the same table in "
                                               "the style of jMetalPy's lab."]))
        latex[tname] = tex
        if not sweep:
            text += [f"Between the variants ({md_code(f'motorde compare --experiment {name} --by variant')}): " + p
                     for p in cmp_out.summary_text(by_var)]
        else:
            ts_v = {t.name: t for t in cmp_out.tables(by_var)}
            base = ts_v["compare_pairwise"].frame
            base = base[base["family"] == "baseline"]
            if len(base):
                tables.append(Table(f"sweep_{name}_baselines", f"{name}: runs against the deterministic baselines, "
                                    "per point", base.reset_index(drop=True), [
                                        "A one-sample signed-rank (or t) test of each variant's runs against the "
                                        "baseline's value at the same point; Holm over these rows only."]))
    text += _violations_text(frame, sweep)
    return OwnAnalysis(name, keys, tables, text, latex)
