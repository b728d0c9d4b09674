"""The paper's figures from stored runs (matplotlib, non-interactive Agg backend).

Every ``make_*`` function returns a matplotlib Figure (or None when there is nothing to draw);
:func:`all_figures` saves each as PNG and PDF and returns the paths.
"""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from motorde.optimisers.pareto import nondominated_mask  # noqa: E402

PARAM_LABELS = [r"$\bar p_1 = b_0/J_0$", r"$\bar p_2 = k_m/J_0$", r"$\bar p_3 = k_e/L_a$",
                r"$\bar p_4 = R_a/L_a$", r"$\bar p_5 = 1/L_a$", r"$\bar p_6 = \tau_L/J_0$"]


# One colour per algorithm or variant in every figure (fronts, box plots, sweeps, error bands, CD
# diagrams): the nine DE variants of Table 2, the two other optimisers and the two baselines. Any
# other name gets a colour of its own from the rest of the palette, by a hash of the name, so it
# too is the same in every figure and every run of `motorde stats`.
COLOURS = {
    "rand/1/bin": "#1f77b4", "best/1/bin": "#ff7f0e", "rand/1/exp": "#2ca02c", "best/1/exp": "#d62728",
    "current-to-best/1/bin": "#9467bd", "current-to-rand/1/bin": "#8c564b", "current-to-best/1": "#e377c2",
    "current-to-rand/1": "#17becf", "rand/2/dir": "#bcbd22", "nsga2": "#393b79", "pso": "#637939",
    "oracle": "#000000", "nominal": "#7f7f7f",
}
_SPARE = ("#aec7e8", "#ffbb78", "#98df8a", "#ff9896", "#c5b0d5", "#c49c94", "#f7b6d2", "#dbdb8d", "#9edae5",
          "#843c39", "#7b4173", "#5254a3", "#8ca252", "#bd9e39", "#ad494a", "#a55194")


def color_of(name: str) -> str:
    """The colour of an algorithm or variant (``mde:rand/1/bin`` and ``rand/1/bin`` alike)."""
    import zlib

    key = str(name).split(":")[-1]
    if key in COLOURS:
        return COLOURS[key]
    return _SPARE[zlib.crc32(key.encode()) % len(_SPARE)]


def label_of(algorithm: str, variant: str) -> str:
    """A variant's legend name: the DE variant's name, else the algorithm's (pso, nsga2, oracle)."""
    return variant if algorithm == "mde" else algorithm


def _w_ref(exp) -> float:
    return float((exp.config.get("controller", {}) or {}).get("w_ref", 52.35))


def _t_start(exp) -> float:
    return float((exp.config.get("metrics", {}) or {}).get("t_start", 0.1))


def merged_front(exp, algorithm: str, variant: str) -> np.ndarray:
    """Final fronts (J1, J2) of all runs of a variant merged, keeping the non-dominated points."""
    pts = []
    for _, row in exp.select(algorithm, variant).iterrows():
        arr = exp.load_arrays(row)
        if arr is None or "front_J" not in arr:
            continue
        J = np.asarray(arr["front_J"], float).reshape(-1, 2)
        pts.append(J[np.isfinite(J).all(axis=1)])
    if not pts:
        return np.empty((0, 2))
    J = np.concatenate(pts)
    J = J[nondominated_mask(J)] if J.size else J
    return J[np.argsort(J[:, 0])]


ZOOM_REACH = 3.0  # a front whose nearest point is within this factor of the median box widens the zoom


def zoom_box(fronts: list[np.ndarray], reach: float = ZOOM_REACH) -> tuple[float, float]:
    """Upper limits (J1, J2) of the zoom panel: the medians of all points, widened for each front
    whose point nearest the box lies within ``reach`` times it (so a front just outside is not
    cut off), but not for a front far away: widening for that one would undo the zoom (it is
    named in the panel instead). fronts: each (n_v, 2), n_v >= 1."""
    allJ = np.concatenate(fronts)
    x_med, y_med = np.quantile(allJ[:, 0], 0.5), np.quantile(allJ[:, 1], 0.5)
    sx, sy = max(x_med, 1e-300), max(y_med, 1e-300)
    x_hi, y_hi = x_med, y_med
    for J in fronts:
        ratio = np.maximum(J[:, 0] / sx, J[:, 1] / sy)
        k = int(np.argmin(ratio))
        if ratio[k] <= reach:
            x_hi, y_hi = max(x_hi, J[k, 0]), max(y_hi, J[k, 1])
    return float(x_hi), float(y_hi)


def make_pareto(exp) -> plt.Figure | None:
    """Fig 2: filtered Pareto front per variant of one experiment; (a) whole front, (b) zoom."""
    fronts = {v: merged_front(exp, a, v) for a, v in exp.configured() if a not in ("oracle", "nominal")}
    fronts = {v: J for v, J in fronts.items() if len(J)}
    if not fronts:
        return None
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    allJ = np.concatenate(list(fronts.values()))
    for v, J in fronts.items():
        for ax in axes:
            ax.plot(J[:, 0], J[:, 1], "o-", ms=3, lw=0.8, label=v, color=color_of(v))
    for ax, title in zip(axes, ("a) filtered Pareto fronts", "b) zoom on the lower half of both objectives")):
        ax.set_xlabel(r"$J_1$ (modelling error)")
        ax.set_ylabel(r"$J_2$ (sensitivity)")
        ax.set_title(title)
        ax.grid(alpha=0.3)
        ax.ticklabel_format(axis="both", style="sci", scilimits=(-2, 3))  # J values are ~1e-5
    # (a): a log axis where one variant's front spans decades and would press the others flat
    for axis, col in (("x", 0), ("y", 1)):
        v = allJ[:, col]
        if (v > 0).all() and v.max() > 100 * v.min():
            (axes[0].set_xscale if axis == "x" else axes[0].set_yscale)("log")
    x_hi, y_hi = zoom_box(list(fronts.values()))
    x_lo, y_lo = allJ[:, 0].min(), allJ[:, 1].min()
    if x_hi > x_lo and y_hi > y_lo:
        axes[1].set_xlim(x_lo - 0.05 * (x_hi - x_lo), x_hi + 0.05 * (x_hi - x_lo))
        axes[1].set_ylim(y_lo - 0.05 * (y_hi - y_lo), y_hi + 0.05 * (y_hi - y_lo))
        outside = [v for v, J in fronts.items() if not ((J[:, 0] <= x_hi) & (J[:, 1] <= y_hi)).any()]
        if outside:
            axes[1].text(0.98, 0.03, "beyond the zoom: " + ", ".join(outside), transform=axes[1].transAxes,
                         ha="right", va="bottom", fontsize=7, color="0.25", wrap=True,
                         bbox={"facecolor": "white", "alpha": 0.85, "edgecolor": "0.8", "pad": 2})
    axes[0].legend(fontsize=7)
    fig.suptitle(f"Fig. 2 ({exp.name}): merged final fronts of all runs, non-dominated points kept")
    return finish(fig)


def paper_means(name: str) -> dict:
    """{(algorithm, variant): the paper's mean |e|} of experiment ``name`` (Tables 2-5)."""
    from motorde.analysis import published

    out = {}
    for tname in published.PERFORMANCE_TABLES:
        pub = published.performance_table(tname)
        if pub["experiment"] != name:
            continue
        for r in pub["rows"]:
            if isinstance(r.get("mean"), (int, float)):
                out[(r.get("algorithm", pub.get("algorithm", "mde")), r["variant"])] = float(r["mean"])
    return out


def _best_row(df):
    df = df[np.isfinite(df["mean_abs_error"])]
    return None if df.empty else df.loc[df["mean_abs_error"].idxmin()]


def best_runs(experiments: dict) -> list[tuple[str, object, object]]:
    """(label, experiment, row) of the runs Figs 3-4 show, per experiment: the best run of the
    paper's best variant (current-to-rand/1 in Exp 1) and the best run of our best variant; Exp 4
    one best run per algorithm (NSGA-II and PSO), as in the paper's Fig. 3."""
    out = []
    for name, exp in experiments.items():
        df = exp.runs[(~exp.runs["algorithm"].isin(["oracle", "nominal"])) & np.isfinite(exp.runs["mean_abs_error"])]
        if df.empty or exp.family != "dc_motor":
            continue
        if df["algorithm"].nunique() > 1 or (df["algorithm"] != "mde").all():
            for a in df["algorithm"].unique():
                row = _best_row(df[df["algorithm"] == a])
                out.append((f"{name} {a} seed {int(row['seed'])}", exp, row))
            continue
        ours = _best_row(df)
        paper = paper_means(name)
        mde = {v: m for (a, v), m in paper.items() if a == "mde" and (df["variant"] == v).any()}
        if mde:
            pv = min(mde, key=mde.get)
            prow = _best_row(df[df["variant"] == pv])
            out.append((f"{name} {pv} (the paper's best) seed {int(prow['seed'])}", exp, prow))
            if pv == ours["variant"]:
                continue
        out.append((f"{name} {ours['variant']} (our best) seed {int(ours['seed'])}", exp, ours))
    return out


def most_violations(experiments: dict, algorithm: str = "nsga2") -> list[tuple[str, object, object]]:
    """The ``algorithm`` run with the most steps outside the u bounds (Fig. 4, claim C6)."""
    for name, exp in experiments.items():
        df = exp.runs[exp.runs["algorithm"] == algorithm]
        if "u_violations" in df and not df.empty and (df["u_violations"] > 0).any():
            row = df.loc[df["u_violations"].idxmax()]
            return [(f"{name} {algorithm}, most bound violations, seed {int(row['seed'])}", exp, row)]
    return []


def _with_arrays(selected):
    out = []
    for label, exp, row in selected:
        arr = exp.load_arrays(row)
        if arr is not None and "t" in arr:
            out.append((label, exp, row, arr))
    return out


def make_velocity(selected) -> plt.Figure | None:
    """Fig 3: x2(t) against w_r for each selected run (left) and a zoom after t_start (right: a
    panel of its own, so the zoom never hides the data it magnifies)."""
    sel = _with_arrays(selected)
    if not sel:
        return None
    fig, axes = plt.subplots(len(sel), 2, figsize=(11, 2.6 * len(sel)), squeeze=False,
                             gridspec_kw={"width_ratios": [3, 2]})
    for (ax, zoom), (label, exp, row, arr) in zip(axes, sel):
        t, x2, wr = arr["t"], arr["x"][:, 1], _w_ref(exp)
        for a in (ax, zoom):
            a.plot(t, np.full_like(t, wr), ":", color="k", label=r"$w_r$")
            a.set_xlabel("t (s)")
            a.set_ylabel(r"$x_2$ (rad/s)")
        ax.plot(t, x2, "-", color="C0", label=r"$x_2$")
        ax.set_title(f"{label}: mean|e| = {row['mean_abs_error']:.4g} rad/s", fontsize=9)
        ax.legend(fontsize=7, loc="lower right")
        m = (t >= _t_start(exp)) & np.isfinite(x2)
        if m.any():
            zoom.plot(t[m], x2[m], "-", color="C0")
            dev = float(np.nanmax(np.abs(x2[m] - wr)))
            zoom.set_ylim(wr - 1.2 * dev - 1e-9, wr + 1.2 * dev + 1e-9)
            zoom.set_xlim(t[m][0], t[m][-1])
        zoom.set_title(f"zoom, t >= {_t_start(exp):g} s", fontsize=8)
    fig.suptitle(r"Fig. 3: velocity $x_2(t)$: the paper's best variant and our best, per experiment")
    return finish(fig)


def make_control(selected) -> plt.Figure | None:
    """Fig 4: u(t) with the bounds u_min, u_max for the same runs."""
    sel = _with_arrays(selected)
    if not sel:
        return None
    fig, axes = plt.subplots(len(sel), 1, figsize=(8, 2.4 * len(sel)), squeeze=False)
    for ax, (label, exp, row, arr) in zip(axes[:, 0], sel):
        t, u = arr["t"], arr["u"]
        lo, hi = exp.u_bounds()
        ax.plot(t, u, "-", color="C1", label="u")
        if np.isfinite(hi):
            ax.axhline(hi, ls="--", color="r", lw=0.8, label=r"$u_{MAX}$")
        if np.isfinite(lo):
            ax.axhline(lo, ls="--", color="b", lw=0.8, label=r"$u_{MIN}$")
        ax.set_xlabel("t (s)")
        ax.set_ylabel("u (V)")
        viol = int(row.get("u_violations", 0) or 0)
        ax.set_title(f"{label}: {viol} step(s) outside the bounds", fontsize=9)
        ax.legend(fontsize=7, loc="upper right")
    fig.suptitle("Fig. 4: control signal u(t) and its bounds")
    return finish(fig)


def make_boxplots(experiments: dict) -> plt.Figure | None:
    """Per-run mean |e| per variant, one panel per experiment on one shared log axis, the paper's
    mean per variant marked (diverged runs left out, counted)."""
    panels = []
    for name, exp in experiments.items():
        if exp.family != "dc_motor":
            continue
        data, labels, marks, n_div = [], [], [], 0
        paper = paper_means(name)
        for a, v in exp.configured():
            e = exp.select(a, v)["mean_abs_error"].to_numpy(float)
            n_div += int((~np.isfinite(e)).sum())
            e = e[np.isfinite(e)]
            if e.size:
                data.append(e)
                labels.append(v if a == "mde" else a)
                marks.append(paper.get((a, v), np.nan))
        if data:
            panels.append((name, data, labels, marks, n_div))
    if not panels:
        return None
    positive = all((d > 0).all() for _, data, _, _, _ in panels for d in data)
    fig, axes = plt.subplots(len(panels), 1, figsize=(9, 3.2 * len(panels)), squeeze=False, sharey=positive)
    for ax, (name, data, labels, marks, n_div) in zip(axes[:, 0], panels):
        bp = ax.boxplot(data, showmeans=True, patch_artist=True)
        for box, med, name in zip(bp["boxes"], bp["medians"], labels):
            box.set_facecolor(color_of(name))
            box.set_alpha(0.45)
            med.set_color(color_of(name))
        x = np.arange(1, len(labels) + 1)
        m = np.asarray(marks, float)
        if np.isfinite(m).any():
            ax.plot(x[np.isfinite(m)], m[np.isfinite(m)], "x", color="r", ms=8, mew=2, label="paper's mean")
            ax.legend(fontsize=7, loc="upper right")
        ax.set_xticks(x, labels, rotation=25, ha="right", fontsize=7)
        if positive:
            ax.set_yscale("log")
        ax.set_xlabel("variant")
        ax.set_ylabel("per-run mean |e| (rad/s)")
        ax.set_title(f"{name}" + (f" ({n_div} diverged/faulty run(s) not shown)" if n_div else ""), fontsize=9)
        ax.grid(alpha=0.3, axis="y")
    fig.suptitle("Per-run mean velocity error (box: ours; triangle: our mean; x: the paper's mean)")
    return finish(fig)


def make_parameters(selected) -> plt.Figure | None:
    """p_bar(t) (applied, after the filter) against the true p(t) for the first selected run."""
    sel = _with_arrays(selected[:1])
    if not sel:
        return None
    label, exp, row, arr = sel[0]
    t, pa, pt = arr["t"], arr["p_applied"], arr["p_true"]
    fig, axes = plt.subplots(3, 2, figsize=(10, 7), squeeze=False)
    for j, ax in enumerate(axes.ravel()):
        ax.plot(t, pt[:, j], "k:", label="true p(t)")
        ax.plot(t, pa[:, j], "-", color="C2", lw=0.9, label=r"$\bar p(t)$ applied")
        ax.set_xlabel("t (s)")
        ax.set_ylabel(PARAM_LABELS[j])
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(rf"$\bar p(t)$ against the true p(t): {label}")
    return finish(fig)


def _sort_values(values) -> list:
    """Swept values in order: numbers by value, the rest by their text."""
    def key(v):
        try:
            return (0, float(v), "")
        except (TypeError, ValueError):
            return (1, 0.0, repr(v))
    return sorted(values, key=key)


def _sweep_setup(members: list):
    """(points [(exp, {key: value})], keys, {key: sorted values}, variants [(alg, var)] with runs)."""
    points = [(exp, exp.config.get("sweep_point") or {}) for exp in members]
    keys: list[str] = []
    for _, sp in points:
        keys += [k for k in sp if k not in keys]
    values = {k: _sort_values({json_key(sp[k]) for _, sp in points if k in sp}) for k in keys}
    variants = []
    for exp, _ in points:
        for a, v in exp.configured():
            if (a, v) not in variants and not exp.select(a, v).empty:
                variants.append((a, v))
    return points, keys, values, variants


def json_key(v):
    """A swept value as a hashable, printable label (lists as text)."""
    return v if isinstance(v, (int, float, str, bool)) else str(v)


def _errors(points, alg: str, var: str, where: dict) -> np.ndarray:
    """The per-run mean |e| of (alg, var) at every point matching ``where`` {key: value}, pooled."""
    e = [exp.select(alg, var)["mean_abs_error"].to_numpy(float) for exp, sp in points
         if all(json_key(sp.get(k)) == v for k, v in where.items())]
    return np.concatenate(e) if e else np.empty(0)


def _boxes(ax, points, variants, key, values, where: dict) -> bool:
    """A box per value of ``key`` and variant (its colour, median line included); True if all > 0."""
    from matplotlib.patches import Patch

    allpos, width = True, 0.8 / max(len(variants), 1)
    handles = []
    for j, (a, v) in enumerate(variants):
        data, pos = [], []
        for i, val in enumerate(values):
            e = _errors(points, a, v, {**where, key: val})
            e = e[np.isfinite(e)]
            if e.size:
                allpos &= bool((e > 0).all())
                data.append(e)
                pos.append(i + (j - (len(variants) - 1) / 2) * width)
        colour = color_of(label_of(a, v))
        if data:
            ax.boxplot(data, positions=pos, widths=width * 0.9, patch_artist=True, manage_ticks=False,
                       boxprops={"facecolor": colour, "alpha": 0.45, "edgecolor": colour},
                       medianprops={"color": colour, "lw": 1.6}, whiskerprops={"color": colour},
                       capprops={"color": colour}, flierprops={"markeredgecolor": colour, "ms": 3})
            handles.append(Patch(facecolor=colour, edgecolor=colour, alpha=0.6, label=label_of(a, v)))
    ax.set_xticks(range(len(values)), [f"{v:g}" if isinstance(v, float) else str(v) for v in values])
    ax.set_xlabel(key)
    ax.grid(alpha=0.3, axis="y")
    if handles:
        ax.legend(handles=handles, fontsize=7)
    return allpos


def make_sweep(base: str, members: list) -> plt.Figure | None:
    """Per-run mean |e| against each swept value: a box per value and variant (the variant's
    colour). One swept key: one panel. Two or more: a row per key, faceted by the values of the
    next key, so the interaction shows; any further key is pooled over, and the panel says so."""
    points, keys, values, variants = _sweep_setup(members)
    if not keys:
        return None
    if len(keys) == 1:
        fig, axes = plt.subplots(1, 1, figsize=(9, 3.6), squeeze=False)
        allpos = _boxes(axes[0, 0], points, variants, keys[0], values[keys[0]], {})
        axes[0, 0].set_ylabel("per-run mean |e| (rad/s)")
        axes[0, 0].set_title(f"{keys[0]}", fontsize=9)
    else:
        ncol = max(len(values[keys[(i + 1) % len(keys)]]) for i in range(len(keys)))
        fig, axes = plt.subplots(len(keys), ncol, figsize=(3.6 * ncol + 1, 3.3 * len(keys)), squeeze=False,
                                 sharey=True)
        allpos = True
        for i, key in enumerate(keys):
            facet = keys[(i + 1) % len(keys)]
            pooled = [k for k in keys if k not in (key, facet)]
            for c in range(ncol):
                ax = axes[i, c]
                if c >= len(values[facet]):
                    ax.axis("off")
                    continue
                fv = values[facet][c]
                allpos &= _boxes(ax, points, variants, key, values[key], {facet: fv})
                ax.set_title(f"{facet} = {fv:g}" if isinstance(fv, float) else f"{facet} = {fv}", fontsize=9)
                if pooled:
                    ax.text(0.02, 0.98, "pooled over " + ", ".join(pooled), transform=ax.transAxes, ha="left",
                            va="top", fontsize=7, color="0.3")
                if c == 0:
                    ax.set_ylabel("per-run mean |e| (rad/s)")
                if c:
                    ax.get_legend() and ax.get_legend().remove()
    if allpos:
        for ax in axes.flat:
            if ax.axison:
                ax.set_yscale("log")
    fig.suptitle(f"Sweep {base}: per-run mean velocity error against the swept values"
                 + (" (one row per key, a panel per value of the next key)" if len(keys) > 1 else ""))
    return finish(fig)


def make_sweep_heatmap(base: str, members: list) -> plt.Figure | None:
    """Mean of the per-run mean |e| over the first two swept keys, a panel per variant on one
    colour scale (log when all positive), each cell annotated with its value; cells with a
    diverged run say so. Further keys are pooled over, and the title says which."""
    from matplotlib.colors import LogNorm, Normalize

    points, keys, values, variants = _sweep_setup(members)
    if len(keys) < 2 or not variants:
        return None
    kx, ky = keys[1], keys[0]
    pooled = keys[2:]
    grids = []
    for a, v in variants:
        M = np.full((len(values[ky]), len(values[kx])), np.nan)
        D = np.zeros_like(M, dtype=int)
        for r, yv in enumerate(values[ky]):
            for c, xv in enumerate(values[kx]):
                e = _errors(points, a, v, {ky: yv, kx: xv})
                fin = e[np.isfinite(e)]
                D[r, c] = int((~np.isfinite(e)).sum())
                if fin.size:
                    M[r, c] = fin.mean()
        grids.append((label_of(a, v), M, D))
    vals = np.concatenate([M[np.isfinite(M)] for _, M, _ in grids])
    if not vals.size:
        return None
    norm = LogNorm(vals.min(), vals.max()) if (vals > 0).all() and vals.max() > vals.min() else \
        Normalize(vals.min(), vals.max() if vals.max() > vals.min() else vals.min() + 1)
    ncol = min(3, len(grids))
    nrow = int(np.ceil(len(grids) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(1.1 * len(values[kx]) * ncol + 2.2 * ncol, 
                                                  0.55 * len(values[ky]) * nrow + 1.6 * nrow), squeeze=False)
    im = None
    for k, ax in enumerate(axes.flat):
        if k >= len(grids):
            ax.axis("off")
            continue
        name, M, D = grids[k]
        im = ax.imshow(M, norm=norm, cmap="viridis_r", aspect="auto")
        for r in range(M.shape[0]):
            for c in range(M.shape[1]):
                txt = "–" if not np.isfinite(M[r, c]) else f"{M[r, c]:.3g}"
                if D[r, c]:
                    txt += f"\n{D[r, c]} div."
                shade = norm(M[r, c]) if np.isfinite(M[r, c]) else 0.0
                ax.text(c, r, txt, ha="center", va="center", fontsize=7, color="white" if shade > 0.55 else "black")
        ax.set_xticks(range(len(values[kx])), [f"{x:g}" if isinstance(x, float) else str(x) for x in values[kx]],
                      fontsize=7)
        ax.set_yticks(range(len(values[ky])), [f"{y:g}" if isinstance(y, float) else str(y) for y in values[ky]],
                      fontsize=7)
        ax.set_xlabel(kx, fontsize=8)
        ax.set_ylabel(ky, fontsize=8)
        ax.set_title(name, fontsize=9, color=color_of(name))
    fig.suptitle(f"Sweep {base}: mean of the per-run mean |e| (rad/s) over {ky} and {kx}"
                 + (f", pooled over {', '.join(pooled)}" if pooled else ""), fontsize=10)
    finish(fig)
    fig.subplots_adjust(right=0.86, wspace=0.45)  # room for the colour bar and each panel's key label
    top, bottom = fig.subplotpars.top, fig.subplotpars.bottom
    cax = fig.add_axes((0.89, bottom, 0.015, top - bottom))
    fig.colorbar(im, cax=cax, label="mean |e| (rad/s)")
    return fig


def finish(fig: plt.Figure, pad: float = 0.4) -> plt.Figure:
    """tight_layout, and again inside the room below the overall title (suptitle) when the panels'
    titles would reach it.

    tight_layout alone placed the panels of a tall figure as if the suptitle took no room, so the
    first panel's title ran into it (Figs 3-4). The check uses the titles' text extents only (a
    panel's full tight box costs a layout pass of its own); ``pad`` is in lines of the suptitle."""
    fig.tight_layout()
    sup = fig._suptitle
    if sup is None or not sup.get_text():
        return fig
    renderer = fig.canvas.get_renderer()
    h_fig = fig.get_figheight() * fig.dpi
    bottom = sup.get_window_extent(renderer).y0 - pad * sup.get_fontsize()
    tops = [max(ax.title.get_window_extent(renderer).y1, ax.get_window_extent(renderer).y1)
            for ax in fig.axes if ax.get_visible()]
    if tops and max(tops) > bottom:
        fig.tight_layout(rect=(0, 0, 1, max(0.5, bottom / h_fig)))
    return fig


def title_overlaps(fig: plt.Figure) -> list[tuple[str, str]]:
    """Pairs (title, what it overlaps) of a drawn figure, through matplotlib's text extents: the
    suptitle and every panel title against each other and against every other panel (its
    ticks, tick labels and axis labels included). Empty when nothing overlaps."""
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    texts = []
    if fig._suptitle is not None and fig._suptitle.get_text():
        texts.append(("suptitle " + repr(fig._suptitle.get_text()[:40]), None, fig._suptitle.get_window_extent(r)))
    axes = [ax for ax in fig.axes if ax.get_visible() and ax.axison]
    for i, ax in enumerate(axes):
        for t in (ax.title, ax._left_title, ax._right_title):
            if t.get_text():
                texts.append((f"panel {i} title {t.get_text()[:40]!r}", ax, t.get_window_extent(r)))
    bad = []
    for n, (name, ax, bb) in enumerate(texts):
        bad += [(name, name2) for name2, _, bb2 in texts[n + 1:] if bb.overlaps(bb2)]
        for j, other in enumerate(axes):
            if other is not ax and bb.overlaps(other.get_tightbbox(r)):
                bad.append((name, f"panel {j}"))
    return bad


# no creation date in the PDFs, so that re-running `motorde stats` on the same runs rewrites
# byte-identical figure files and a committed report shows no spurious changes
PDF_METADATA = {"CreationDate": None}


def save(fig: plt.Figure, out_dir: Path, name: str) -> list[Path]:
    """``<out_dir>/<name>.png`` and ``.pdf``; ``name`` (it may hold an experiment, algorithm or
    variant name from the data) is made a plain file name that stays inside ``out_dir``."""
    from motorde.core.names import file_slug, inside

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    stem = file_slug(name)
    paths = [inside(out_dir, f"{stem}.png"), inside(out_dir, f"{stem}.pdf")]
    # tight_layout leaves a placeholder layout engine behind, and savefig draws the whole figure
    # once more before each save while a figure has one; the layout is already fixed, so drop it
    # (same bytes, two draws fewer per figure)
    fig.set_layout_engine(None)
    fig.savefig(paths[0], dpi=120)
    fig.savefig(paths[1], metadata=PDF_METADATA)
    plt.close(fig)
    return paths


def all_figures(experiments: dict, out_dir: Path, warnings: list[str] | None = None) -> list[Path]:
    warnings = [] if warnings is None else warnings
    if not experiments:  # no DC-motor results at all: nothing is missing, so nothing to warn about
        return []
    selected = best_runs(experiments)
    exp1_first = sorted(selected, key=lambda s: (not s[0].startswith("exp1"), s[0]))
    jobs = []
    for name, exp in experiments.items():
        if exp.family == "dc_motor" and (exp.runs["algorithm"] == "mde").any():
            jobs.append((f"fig2_pareto_{name}", lambda e=exp: make_pareto(e)))
    jobs += [("fig3_velocity", lambda: make_velocity(selected)),
             ("fig4_control", lambda: make_control(selected + most_violations(experiments))),
             ("boxplots_mean_abs_error", lambda: make_boxplots(experiments)),
             ("parameters_best_run", lambda: make_parameters(exp1_first))]
    paths: list[Path] = []
    for name, build in jobs:
        try:
            fig = build()
        except Exception as exc:  # noqa: BLE001 - one bad figure must not sink the report
            warnings.append(f"figure {name} failed: {type(exc).__name__}: {exc}")
            plt.close("all")
            continue
        if fig is None:
            warnings.append(f"figure {name}: no data (missing per-run .npz files?)")
            continue
        paths += save(fig, out_dir, name)
    return paths
