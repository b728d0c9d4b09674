"""The report of any family (``motorde stats``): what it shows for an experiment of a family that has
no paper sections of its own, such as ``family: online`` or a plugin's family.

For such an experiment the report gives, beside the sections every experiment gets (the summary of
its primary metric per algorithm and variant, the comparison of the variants, its sweeps, data
quality: :mod:`~motorde.analysis.sweeps`, :mod:`~motorde.analysis.dc_tables`):

* the median and IQR of each metric the family names (its module's ``METRICS``, lower is better
  unless named in ``HIGHER_IS_BETTER``) per algorithm and variant;
* a figure of every time series the family stores per run (the ``runs/<run_id>.npz`` arrays
  whose first axis is the run's time axis ``t`` or window axis ``window_t``), a row per array and
  one line per variant, for the first seed each variant has: what ``motorde plot`` draws for one
  run (a file per array), side by side.

The family module is looked up by name; when it cannot be (the plugin that registered it is not
installed here), every numeric column of the runs is a metric and every array is drawn.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from motorde.analysis.results import Experiment
from motorde.analysis.tables import Table

# families whose report sections are the papers' (DC Tables 2-8, CVT Tables I-IV, the benchmarks)
PAPER_FAMILIES = ("dc_motor", "cvt", "benchmarks")
# row columns that describe a run, never what it computed
NOT_METRICS = {"seed", "base_seed", "wall_seconds", "diverged", "n_error_samples", "config_hash", "run_key",
               "git_commit", "motorde_version", "platform", "plugins"}
# time axes a family may store: an array whose first axis has their length is a time series
TIME_AXES = ("t", "window_t")
MAX_COLUMNS = 8  # a 2-D array gets one panel per column, up to this many


@dataclass(frozen=True)
class FamilyInfo:
    metrics: tuple[str, ...]          # the summarised row columns, the primary one first
    higher_is_better: frozenset[str]
    arrays: dict[str, str]            # {npz key: what it holds}; empty: every stored array


def family_info(exp: Experiment) -> FamilyInfo:
    """What the family module of ``exp`` says about its rows and arrays (defaults when it has no
    module here)."""
    from motorde.families import get_family

    try:
        mod = get_family(exp.family)
    except Exception:  # noqa: BLE001 - not registered in this process (its plugin is not installed)
        mod = None
    named = tuple(m for m in getattr(mod, "METRICS", ()) if m in exp.runs.columns)
    if not named:
        numeric = [c for c in exp.runs.columns if c not in NOT_METRICS
                   and pd.api.types.is_numeric_dtype(exp.runs[c]) and not pd.api.types.is_bool_dtype(exp.runs[c])]
        named = tuple(["mean_abs_error"] if "mean_abs_error" in numeric else []) + \
            tuple(c for c in numeric if c != "mean_abs_error")
    return FamilyInfo(named, frozenset(getattr(mod, "HIGHER_IS_BETTER", ())), dict(getattr(mod, "ARRAYS", {}) or {}))


def is_generic(exp: Experiment) -> bool:
    """An experiment the generic sections report: not of a paper family, with a metric to summarise."""
    return exp.family not in PAPER_FAMILIES and bool(family_info(exp).metrics)


def primary_metric(exp: Experiment) -> str:
    return family_info(exp).metrics[0]


def metrics_table(name: str, exp: Experiment) -> Table | None:
    """Median and IQR of each of the family's metrics per algorithm and variant (non-finite values
    are left out and counted in ``not finite``)."""
    info = family_info(exp)
    df = exp.runs
    if df.empty or len(info.metrics) < 1:
        return None
    rows = []
    for (alg, var), g in df.groupby(["algorithm", "variant"], sort=False):
        row: dict = {"algorithm": alg, "variant": var, "runs": len(g)}
        for m in info.metrics:
            x = pd.to_numeric(g[m], errors="coerce").to_numpy(float)
            ok = np.isfinite(x)
            q1, med, q3 = np.quantile(x[ok], [0.25, 0.5, 0.75]) if ok.any() else (np.nan,) * 3
            row[f"{m} median"], row[f"{m} IQR"] = med, q3 - q1
        rows.append(row)
    higher = [m for m in info.metrics if m in info.higher_is_better]
    notes = ["Median and IQR (q3 - q1) over the runs of each metric the family names; lower is better"
             + (f" except for {', '.join(higher)}" if higher else "") + ". A run whose value is inf or NaN is "
             "left out of that metric (a baseline has no optimiser metrics; '–': none left)."]
    return Table(f"generic_{name}_metrics", f"{name}: every metric per algorithm and variant",
                 pd.DataFrame(rows), notes)


def _first_runs(exp: Experiment) -> list[tuple[str, dict]]:
    """(legend name, arrays) of the lowest seed of each configured variant that has arrays."""
    from motorde.analysis.figures import label_of

    out = []
    for alg, var in exp.configured():
        sel = exp.select(alg, var)
        for _, row in sel.sort_values("seed").iterrows():
            arr = exp.load_arrays(row)
            if arr is not None:
                out.append((f"{label_of(alg, var)} (seed {int(row['seed'])})", arr))
                break
    return out


def series_keys(arrays: dict, described: dict[str, str]) -> list[tuple[str, str]]:
    """(key, time axis) of each time series in one run's arrays, in the family's ARRAYS order first."""
    order = [k for k in described if k in arrays] + sorted(k for k in arrays if k not in described)
    out = []
    for key in order:
        if key in TIME_AXES:
            continue
        a = np.asarray(arrays[key])
        if a.dtype.kind not in "biuf" or a.ndim not in (1, 2):
            continue
        for axis in TIME_AXES:
            if axis in arrays and np.ndim(arrays[axis]) == 1 and len(arrays[axis]) == a.shape[0] > 1:
                out.append((key, axis))
                break
    return out


def array_figures(name: str, exp: Experiment, fdir: Path) -> list[Path]:
    """``<name>_arrays``: a row per stored time series of ``exp`` (a panel per column of a 2-D one),
    one line per variant; one figure, so that a report of many arrays stays quick to write."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from motorde.analysis.figures import color_of, finish, save

    runs = _first_runs(exp)
    if not runs:
        return []
    described = family_info(exp).arrays
    keys = series_keys(runs[0][1], described)
    if not keys:
        return []
    width = {k: 1 if np.ndim(runs[0][1][k]) == 1 else min(np.shape(runs[0][1][k])[1], MAX_COLUMNS) for k, _ in keys}
    ncol = max(width.values())
    fig, axes = plt.subplots(len(keys), ncol, figsize=(3.6 * ncol + 1.2, 1.9 * len(keys) + 0.9), squeeze=False)
    for i, (key, axis) in enumerate(keys):
        for label, arr in runs:
            if key not in arr or axis not in arr:
                continue
            a = np.asarray(arr[key], float)
            a = a[:, None] if a.ndim == 1 else a
            t = np.asarray(arr[axis], float)
            if len(t) != a.shape[0]:
                continue
            for j in range(min(width[key], a.shape[1])):
                axes[i, j].plot(t, a[:, j], lw=0.8, color=color_of(label.split(" (")[0]), label=label)
        what = described.get(key)
        for j in range(ncol):
            ax = axes[i, j]
            if j >= width[key]:
                ax.axis("off")
                continue
            ax.set_title((f"{key}[{j}]" if width[key] > 1 else key) + (f": {what}" if what and j == 0 else ""),
                         fontsize=8, loc="left")
            ax.tick_params(labelsize=7)
            ax.grid(alpha=0.3)
            if i == len(keys) - 1 or axes[min(i + 1, len(keys) - 1), j].axison is False:
                ax.set_xlabel("t (s)", fontsize=7)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.suptitle(f"{name}: the per-run arrays, first seed of each variant (against t or the window end time)",
                 fontsize=10)
    finish(fig)
    fig.subplots_adjust(bottom=fig.subplotpars.bottom + 0.35 / fig.get_figheight())
    fig.legend(handles, labels, fontsize=7, loc="lower center", ncol=min(6, len(labels)), frameon=False)
    return save(fig, fdir, f"{name}_arrays")
