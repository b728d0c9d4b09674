"""`motorde plot`: figures of one stored DC-motor run, and of e(t) across runs.

Per run (arrays of ``runs/<run_id>.npz``; shapes: T time steps, W windows, N stored front points):
  velocity    x2(t) (``x[:, 1]``, (T,)) against the reference w_r (DC Sec. IV)
  control     u(t) (``u``, (T,)) with u_min and u_max (DC eq. 12 bounds)
  error       |e(t)| = |w_r - x2(t)| (the samples behind mean_abs_error)
  parameters  p_bar(t) (``p_applied``, (T, 6)) against the true p(t) (``p_true``, DC Table 1)
  windows     J1, J2 of the chosen solution and the front size, per window (``window_*``, (W,))
  front       the memory's Pareto front (J1, J2) at one time t: ``window_front_J`` (N, 2), split
              by ``window_n_front`` (W,) into the fronts of the successive windows
Across runs:
  error band  median |e(t)| over the seeds, with the 10-90 % band, one line per variant
"""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from motorde.analysis.figures import PARAM_LABELS, _t_start, _w_ref, color_of, finish, label_of, save  # noqa: E402
from motorde.core.errors import UserError  # noqa: E402

FRONT_KEYS = ("window_front_J", "window_n_front")
RUN_KEYS = ("t", "x", "u", "p_true", "p_applied", "window_t", "window_J1", "window_J2", "window_n_front")


def error(arr: dict, w_ref: float) -> np.ndarray:
    """|e(t)| = |w_r - x2(t)|, (T,); a run of another plant stores its error r - x_out as ``e``."""
    if "e" in arr:
        return np.abs(np.asarray(arr["e"], float))
    return np.abs(w_ref - np.asarray(arr["x"], float)[:, 1])


def has_error_signal(exp) -> bool:
    """Whether the runs of ``exp`` give |e(t)|: the DC motor's (w_r - x2), or a stored ``e`` (the
    generic on-line family's r - x_out); another family's arrays need not hold a tracking error."""
    return exp.family == "dc_motor" or "e" in getattr(_family_module(exp.family), "ARRAYS", {})


def _family_module(name: str):
    from motorde.families import get_family

    try:
        return get_family(name)
    except Exception:  # noqa: BLE001 - a plugin family not registered here
        return None


def front_at(arr: dict, t: float) -> tuple[float, np.ndarray]:
    """(window time, (n, 2) front J1, J2) of the last window whose time (``window_t``: the step the
    window ends at, when its solution is chosen) is at or before ``t``."""
    if not all(k in arr for k in FRONT_KEYS):
        raise UserError("--t: this run's npz holds no per-window fronts (runs made before they were stored; "
                        "re-run it with `motorde run ... --force`)")
    wt = np.asarray(arr["window_t"], float)
    if t < wt[0] or t > wt[-1] + (wt[-1] - wt[-2] if wt.size > 1 else 0.0):
        raise UserError(f"--t: {t:g} is not valid; allowed: a time in [{wt[0]:g}, {wt[-1]:g}] s")
    k = int(np.searchsorted(wt, t, side="right") - 1)
    counts = np.nan_to_num(np.asarray(arr["window_n_front"], float)).astype(int)  # NaN: not solved
    start = int(counts[:k].sum())
    J = np.asarray(arr["window_front_J"], float)[start:start + counts[k]]
    return float(wt[k]), J[np.argsort(J[:, 0])] if J.size else J.reshape(0, 2)


def make_velocity(arr: dict, w_ref: float, title: str) -> plt.Figure:
    fig, ax = plt.subplots(figsize=(8, 3.2))
    ax.plot(arr["t"], np.full_like(arr["t"], w_ref), "k:", label=r"$w_r$")
    ax.plot(arr["t"], arr["x"][:, 1], "-", color="C0", label=r"$x_2$")
    ax.set(xlabel="t (s)", ylabel=r"$x_2$ (rad/s)", title=title)
    ax.legend(fontsize=7, loc="lower right")
    ax.grid(alpha=0.3)
    return finish(fig)


def make_control(arr: dict, bounds: tuple[float, float], title: str) -> plt.Figure:
    fig, ax = plt.subplots(figsize=(8, 3.2))
    ax.plot(arr["t"], arr["u"], "-", color="C1", label="u")
    lo, hi = bounds
    if np.isfinite(hi):
        ax.axhline(hi, ls="--", color="r", lw=0.8, label=r"$u_{MAX}$")
    if np.isfinite(lo):
        ax.axhline(lo, ls="--", color="b", lw=0.8, label=r"$u_{MIN}$")
    ax.set(xlabel="t (s)", ylabel="u (V)", title=title)
    ax.legend(fontsize=7, loc="upper right")
    ax.grid(alpha=0.3)
    return finish(fig)


def make_error(arr: dict, w_ref: float, t_start: float, title: str) -> plt.Figure:
    fig, ax = plt.subplots(figsize=(8, 3.2))
    e = error(arr, w_ref)
    ax.semilogy(arr["t"], np.maximum(e, 1e-12), "-", color="C3", lw=0.9, label="|e(t)|")
    ax.axvline(t_start, color="grey", lw=0.8, ls=":", label=f"t_start = {t_start:g} s (metric from here)")
    ax.set(xlabel="t (s)", ylabel="|e(t)| (rad/s)", title=title)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3, which="both")
    return finish(fig)


def make_parameters(arr: dict, title: str) -> plt.Figure:
    fig, axes = plt.subplots(3, 2, figsize=(10, 7), squeeze=False)
    for j, ax in enumerate(axes.ravel()):
        ax.plot(arr["t"], arr["p_true"][:, j], "k:", label="true p(t)")
        ax.plot(arr["t"], arr["p_applied"][:, j], "-", color="C2", lw=0.9, label=r"$\bar p(t)$ applied")
        ax.set(xlabel="t (s)", ylabel=PARAM_LABELS[j])
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(title)
    return finish(fig)


def make_windows(arr: dict, title: str) -> plt.Figure:
    fig, axes = plt.subplots(3, 1, figsize=(8, 6.5), sharex=True)
    wt = arr["window_t"]
    for ax, key, label in zip(axes, ("window_J1", "window_J2", "window_n_front"),
                              (r"$J_1$ of the chosen $\bar p$", r"$J_2$ of the chosen $\bar p$", "front size")):
        y = np.asarray(arr[key], float)
        if key != "window_n_front" and (y[np.isfinite(y)] > 0).all():
            ax.semilogy(wt, y, "-", lw=0.8)
        else:
            ax.plot(wt, y, "-", lw=0.8)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("t (s) at which the window's solution is chosen")
    fig.suptitle(title)
    return finish(fig)


def chosen_at(arr: dict, t: float) -> tuple[float, float] | None:
    """(J1, J2) of the solution p_bar chosen in the window :func:`front_at` picks for ``t``."""
    if "window_J1" not in arr or "window_J2" not in arr:
        return None
    wt = np.asarray(arr["window_t"], float)
    k = int(np.searchsorted(wt, t, side="right") - 1)
    j1, j2 = float(np.asarray(arr["window_J1"], float)[k]), float(np.asarray(arr["window_J2"], float)[k])
    return (j1, j2) if np.isfinite(j1) and np.isfinite(j2) else None


def make_front(arr: dict, t: float, title: str) -> plt.Figure:
    t0, J = front_at(arr, t)
    fig, ax = plt.subplots(figsize=(5.5, 4.2))
    if len(J):
        ax.plot(J[:, 0], J[:, 1], "o-", ms=4, lw=0.8, color="C0", label="front of the window")
    chosen = chosen_at(arr, t)
    if chosen is not None:
        ax.plot(*chosen, "*", ms=14, color="C3", mec="k", mew=0.6, zorder=5, label=r"chosen $\bar p$")
        ax.legend(fontsize=7, loc="upper right")
    ax.set(xlabel=r"$J_1$ (modelling error)", ylabel=r"$J_2$ (sensitivity)",
           title=f"{title}\nfront of the window chosen at t = {t0:g} s ({len(J)} points)")
    ax.ticklabel_format(axis="both", style="sci", scilimits=(-2, 3))
    ax.grid(alpha=0.3)
    return finish(fig)


def _band(ax, exp, variants: list[tuple[str, str]]) -> tuple[int, list[str]]:
    """Median |e(t)| and the 10-90 % band of each variant of ``exp`` on ``ax``; (drawn, skipped)."""
    w_ref = _w_ref(exp)
    skipped, drawn = [], 0
    for alg, var in variants:
        curves, t = [], None
        for _, row in exp.select(alg, var).iterrows():
            arr = exp.load_arrays(row)
            if arr is not None and "t" in arr:
                curves.append(error(arr, w_ref))
                t = arr["t"]
        if not curves:
            skipped.append(var)
            continue
        E = np.vstack(curves)
        lo, med, hi = np.nanquantile(E, [0.1, 0.5, 0.9], axis=0)
        name = label_of(alg, var)
        colour = color_of(name)
        ax.fill_between(t, np.maximum(lo, 1e-12), np.maximum(hi, 1e-12), color=colour, alpha=0.2, lw=0)
        ax.semilogy(t, np.maximum(med, 1e-12), "-", color=colour, lw=0.9, label=f"{name} ({len(curves)} runs)")
        drawn += 1
    ax.grid(alpha=0.3, which="both")
    return drawn, skipped


def make_error_band(exp, variants: list[tuple[str, str]]) -> tuple[plt.Figure | None, list[str]]:
    """Median |e(t)| over each variant's seeds with the 10-90 % band; also the variants skipped."""
    fig, ax = plt.subplots(figsize=(9, 4.2))
    drawn, skipped = _band(ax, exp, variants)
    if not drawn:
        plt.close(fig)
        return None, skipped
    ax.set(xlabel="t (s)", ylabel="|e(t)| (rad/s)",
           title=f"{exp.name}: median |e(t)| over the seeds, band 10-90 %")
    ax.legend(fontsize=7, ncol=2)
    return finish(fig), skipped


def make_sweep_error_band(base: str, members: list, variants: list[str] | None = None
                          ) -> tuple[plt.Figure | None, list[str]]:
    """The error band of every point of a sweep, a panel per point: rows by the first swept key's
    values, columns by the others' combinations (one shared |e| axis); also the point: variant
    pairs without arrays."""
    from motorde.analysis.figures import _sort_values, json_key

    points = [(exp, exp.config.get("sweep_point") or {}) for exp in members]
    keys: list[str] = []
    for _, sp in points:
        keys += [k for k in sp if k not in keys]
    rows = _sort_values({json_key(sp.get(keys[0])) for _, sp in points}) if keys else [None]
    rest = sorted({tuple((k, json_key(sp.get(k))) for k in keys[1:]) for _, sp in points},
                  key=lambda items: [(0, float(v), "") if isinstance(v, (int, float)) else (1, 0.0, str(v))
                                     for _, v in items])
    ncol = max(1, len(rest))
    fig, axes = plt.subplots(len(rows), ncol, figsize=(4.2 * ncol + 0.8, 2.9 * len(rows) + 0.8), squeeze=False,
                             sharex=True, sharey=True)
    skipped, drawn = [], 0
    for exp, sp in points:
        r = rows.index(json_key(sp.get(keys[0]))) if keys else 0
        c = rest.index(tuple((k, json_key(sp.get(k))) for k in keys[1:]))
        ax = axes[r, c]
        pairs = [(a, v) for a, v in exp.configured() if not variants or v in variants or a in variants]
        n, miss = _band(ax, exp, pairs)
        drawn += n
        skipped += [f"{exp.name}: {m}" for m in miss]
        ax.set_title(", ".join(f"{k} = {v:g}" if isinstance(v, float) else f"{k} = {v}" for k, v in sp.items()),
                     fontsize=8)
        if r == len(rows) - 1:
            ax.set_xlabel("t (s)")
        if c == 0:
            ax.set_ylabel("|e(t)| (rad/s)")
    if not drawn:
        plt.close(fig)
        return None, skipped
    for ax in axes.flat:
        if not ax.has_data():
            ax.axis("off")
    handles: dict = {}
    for ax in axes.flat:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(lab.split(" (")[0], h)
    fig.suptitle(f"Sweep {base}: median |e(t)| over the seeds, band 10-90 %, a panel per sweep point")
    finish(fig)
    fig.subplots_adjust(bottom=fig.subplotpars.bottom + 0.45 / fig.get_figheight())
    fig.legend(list(handles.values()), list(handles), fontsize=7, loc="lower center", ncol=min(6, len(handles)),
               frameon=False)
    return fig, skipped


def plot_run(run, out: Path, t: float | None = None) -> list[Path]:
    """Every per-run figure of ``run`` (a run_lookup.FoundRun) into ``out``; PNG and PDF."""
    exp = run.experiment
    arr = run.arrays()
    if exp.family != "dc_motor":
        if arr is None:
            raise UserError(f"--run: {exp.name}/{run.run_id}: per-run arrays not found ({exp.dir}/runs/{run.run_id}.npz)")
        return plot_arrays(arr, Path(out), run.run_id, f"{exp.name} {run.row['variant']} seed {int(run.row['seed'])}")
    if arr is None:
        raise UserError(f"--run: {exp.name}/{run.run_id}: per-run arrays not found ({exp.dir}/runs/{run.run_id}.npz); "
                        "only runs.csv is kept in git, re-run the config to recreate them")
    missing = [k for k in RUN_KEYS if k not in arr]
    if missing:  # an npz of another kind, or written by hand
        raise UserError(f"--run: {exp.name}/{run.run_id}: the per-run arrays lack {', '.join(missing)}; re-run it "
                        "with `motorde run ... --force`")
    if t is not None:
        front_at(arr, t)  # a bad --t fails before any file is written
    w_ref = _w_ref(exp)
    title = f"{exp.name} {run.row['variant']} seed {int(run.row['seed'])}"
    figs = [("velocity", make_velocity(arr, w_ref, f"{title}: x2(t) and w_r")),
            ("control", make_control(arr, exp.u_bounds(), f"{title}: u(t) and its bounds")),
            ("error", make_error(arr, w_ref, _t_start(exp), f"{title}: |e(t)|")),
            ("parameters", make_parameters(arr, rf"{title}: $\bar p(t)$ against the true p(t)")),
            ("windows", make_windows(arr, f"{title}: per window"))]
    if t is not None:
        figs.append((f"front_t{t:g}", make_front(arr, t, title)))
    out = Path(out)
    paths: list[Path] = []
    for name, fig in figs:
        paths += save(fig, out, f"{run.run_id}_{name}")
    return paths


def plot_arrays(arr: dict, out: Path, stem: str, title: str) -> list[Path]:
    """One figure per stored array of a run of any family: a 1-D array as a line, a 2-D array as one
    line per column, against ``t`` when the run stores a time axis of that length (else the sample
    index). Scalars and arrays of more dimensions are listed in the figure of the scalars' values."""
    t = np.asarray(arr["t"], float) if "t" in arr and np.ndim(arr["t"]) == 1 else None
    paths: list[Path] = []
    for key in sorted(arr):
        a = np.asarray(arr[key])
        if key == "t" or a.dtype.kind not in "biuf" or a.ndim not in (1, 2) or a.shape[0] < 2:
            continue
        a = a.astype(float)
        x = t if t is not None and len(t) == a.shape[0] else np.arange(a.shape[0])
        fig, ax = plt.subplots(figsize=(6.4, 3.2))
        cols = a[:, None] if a.ndim == 1 else a
        for j in range(cols.shape[1]):
            ax.plot(x, cols[:, j], lw=0.9, label=f"{key}[{j}]" if cols.shape[1] > 1 else key)
        ax.set_xlabel("t [s]" if x is t else "sample")
        ax.set_ylabel(key)
        ax.set_title(f"{title}: {key}", fontsize=9)
        if 1 < cols.shape[1] <= 12:
            ax.legend(fontsize=7, ncol=min(4, cols.shape[1]), frameon=False)
        fig.tight_layout()
        paths += save(fig, out, f"{stem}_{_file_safe(key)}")
    if not paths:
        raise UserError(f"--run: {stem}: no array of one or two dimensions to draw (keys: {', '.join(sorted(arr))})")
    return paths


def _file_safe(key: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "-_." else "-" for ch in key)
