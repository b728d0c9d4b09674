"""`motorde compare`: compare experiments, sweep points or variants of stored runs on one metric.

Vocabulary:
  group    one level of the compared factor (``--by``): an experiment, a variant or a sweep point.
  stratum  one combination of the other identity columns (e.g. the variant when comparing
           experiments). Groups are only ever compared inside a stratum, so Exp 1 vs Exp 2 is nine
           comparisons, one per variant, as in the paper's Table 6.
  block    a seed. Run i of every experiment draws from SeedSequence child i (common random
           numbers), so two groups whose runs have the same seeds are paired by seed.

Tests (docs/statistics.md):
  * per pair of groups in a stratum: the two-sided Wilcoxon signed-rank test paired by seed
    (:func:`motorde.analysis.statistics.wilcoxon_signed_rank`) when both groups hold the same seeds,
    else the Mann-Whitney rank-sum test, and the output says which; Holm over every pairwise test
    of one comparison; A12 = P(a run of the first group is better) with a bootstrap CI;
  * per stratum with k >= 3 groups: the Friedman test over the seeds all groups share
    (scipy.stats.friedmanchisquare), the Nemenyi (or Siegel-Castellan with Holm) post-hoc test and
    the critical-difference diagram, both from scikit-posthocs.

Orientation: ``lower_is_better`` (errors; the default) or not (e.g. hypervolume). R+ is the sum of
the ranks of the pairs where the first group is better, whatever the orientation.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import stats as sst

from motorde.analysis import statistics
from motorde.analysis.tables import compact_seeds
from motorde.core.errors import UserError, did_you_mean

IDENTITY = ("experiment", "point", "problem", "algorithm", "variant")  # what names one run's setting
BY_FIELDS = {"experiment": ("experiment",), "point": ("point",), "variant": ("algorithm", "variant")}
POSTHOC = ("nemenyi", "holm")
BOOTSTRAP_SEED = 20171029  # entropy of the explicit Generator of the A12 bootstrap CIs
NOT_METRICS = {"seed", "wall_seconds", "diverged"}


@dataclass
class Pairwise:
    stratum: str
    first: str
    second: str
    test: str                   # signed-rank | rank-sum | paired t | Welch t | one-sample signed-rank | one-sample t | none
    n_first: int
    n_second: int
    pairs: int                  # paired seeds (0 for rank-sum)
    r_plus: float               # signed-rank only: ranks where ``first`` is better
    r_minus: float
    p: float
    method: str                 # exact | approx | none | auto | t
    a12: float                  # P(a run of ``first`` is better)
    a12_ci: tuple[float, float]
    why_unpaired: str = ""
    p_holm: float = float("nan")
    family: str = "pairwise"    # pairwise (Holm over these) | baseline (second is deterministic; Holm among these)
    cliffs_delta: float = float("nan")         # P(first better) - P(second better)
    shift: tuple = (float("nan"),) * 4         # Hodges-Lehmann (estimate, low, high, attained level); > 0: first better
    statistic: float = float("nan")            # t for the t-tests


@dataclass
class Friedman:
    """The omnibus test of one stratum with >= 3 groups: Friedman (rank) or repeated-measures ANOVA."""
    stratum: str
    groups: list[str]
    blocks: list[int]           # the seeds every group holds
    statistic: float
    p: float
    mean_ranks: dict            # group -> mean rank (1 = best)
    posthoc: pd.DataFrame       # symmetric p-value matrix, groups x groups
    posthoc_name: str
    critical_difference: float  # Nemenyi CD at alpha (mean-rank units)
    excluded: list[str] = field(default_factory=list)   # groups left out (too few shared seeds, deterministic)
    test: str = "Friedman"      # Friedman | repeated-measures ANOVA
    df: tuple = ()              # (df1, df2) of the ANOVA's F


@dataclass
class Comparison:
    metric: str
    by: tuple[str, ...]
    lower_is_better: bool
    alpha: float
    summary: pd.DataFrame
    pairwise: list[Pairwise]
    friedman: list[Friedman]
    skipped: list[str]          # strata with fewer than two groups, Friedman not run, ...
    sources: list[str]
    choices: dict = field(default_factory=dict)   # stratum -> statistics.TestChoice
    by_reason: str = ""         # why this --by, when it was chosen automatically
    test_mode: str = "auto"


# --- loading and selection ----------------------------------------------------------------------

def split_point(name: str) -> tuple[str, str]:
    """'sw__controller.u_max=30.0' -> ('sw', 'controller.u_max=30.0'); no sweep -> (name, '')."""
    base, _, point = str(name).partition("__")
    return base, point


def identify(runs: pd.DataFrame, name: str | None, base_seed: float, source: str) -> pd.DataFrame:
    """A copy of ``runs`` with what :func:`compare` groups and pairs by: ``experiment`` (the base
    name), ``point`` (the sweep point label, '' outside a sweep), ``base_seed`` and ``source``.
    ``name``: the experiment folder's name; None takes each row's own ``experiment``."""
    df = runs.copy()
    names = df["experiment"].astype(str) if name is None else pd.Series(str(name), index=df.index)
    parts = names.map(split_point)
    df["experiment"] = parts.map(lambda bp: bp[0])
    df["point"] = parts.map(lambda bp: bp[1])
    df["base_seed"] = base_seed
    df["source"] = source
    return df


def load_runs(results_dirs: list[Path]) -> tuple[pd.DataFrame, list[str]]:
    """Every run of every ``<dir>/<experiment>/runs.csv`` under ``results_dirs``, one frame.

    Columns: the runs.csv columns plus ``experiment`` (the base name), ``point`` (sweep point
    label, '' outside a sweep), ``base_seed`` (NaN when no resolved config was kept) and ``source``.
    """
    from motorde.analysis.results import load_results

    frames, warnings = [], []
    for d in results_dirs:
        for name, exp in load_results(Path(d), warnings).items():
            frames.append(identify(exp.runs, name, exp.config.get("base_seed", np.nan), str(exp.dir)))
    frame = pd.concat(frames, ignore_index=True, sort=False)
    dup = frame.duplicated(["experiment", "point", "algorithm", "variant", "seed"] +
                           (["problem"] if "problem" in frame else []), keep="last")
    if dup.any():
        warnings.append(f"{int(dup.sum())} run(s) appear in more than one results folder; the last is used")
        frame = frame[~dup]
    return frame.reset_index(drop=True), warnings


def parse_by(by: str) -> tuple[str, ...]:
    fields: list[str] = []
    for part in [p.strip() for p in str(by).split(",") if p.strip()]:
        if part not in BY_FIELDS:
            raise UserError(f"--by: {part!r} is not valid{did_you_mean(part, list(BY_FIELDS) + ['auto'])}; allowed: "
                            f"auto, {', '.join(BY_FIELDS)} (comma-separated to combine)")
        fields += [f for f in BY_FIELDS[part] if f not in fields]
    if not fields:
        raise UserError(f"--by: {by!r} is empty; allowed: {', '.join(BY_FIELDS)}")
    return tuple(fields)


def _filter(frame: pd.DataFrame, column: str, allowed: list[str] | None, flag: str) -> pd.DataFrame:
    if not allowed:
        return frame
    present = sorted(set(frame[column].astype(str)))
    unknown = [a for a in allowed if a not in present]
    if unknown:
        raise UserError(f"{flag}: {unknown[0]!r} is not in the results{did_you_mean(unknown[0], present)}; "
                        f"allowed: {', '.join(present) or '(none)'}")
    return frame[frame[column].astype(str).isin(allowed)]


def select(frame: pd.DataFrame, metric: str, experiments=None, algorithms=None, variants=None,
           points=None) -> pd.DataFrame:
    """The runs kept by the filters, with ``metric`` as a float column; UserError on bad names."""
    candidates = [c for c in frame.columns if c not in NOT_METRICS and c not in IDENTITY and
                  pd.to_numeric(frame[c].replace({"inf": np.inf, "-inf": -np.inf}), errors="coerce").notna().any()]
    if metric not in frame.columns or metric in IDENTITY or metric in NOT_METRICS:
        raise UserError(f"--metric: {metric!r} is not a numeric runs.csv column{did_you_mean(metric, candidates)}; "
                        f"allowed: {', '.join(candidates)}")
    df = _filter(frame, "experiment", experiments, "--experiment")
    df = _filter(df, "algorithm", algorithms, "--algorithm")
    df = _filter(df, "variant", variants, "--variant")
    df = _filter(df, "point", points, "--point")
    df = df.copy()
    df[metric] = pd.to_numeric(df[metric].replace({"inf": np.inf, "-inf": -np.inf}), errors="coerce")
    if df.empty or df[metric].isna().all():
        raise UserError(f"--metric: {metric!r} has no values in the selected runs")
    return df


def _label(values: tuple, names: tuple[str, ...]) -> str:
    """A group or stratum label: the values joined by ':' (a variant shown without its algorithm
    when the algorithm only has that one name-sake variant, e.g. pso)."""
    parts = []
    for n, v in zip(names, values):
        v = str(v)
        if n == "algorithm" and "variant" in names and v in ("mde",):
            continue  # the DE variant names are unique on their own
        if n == "variant" and "algorithm" in names and parts and parts[-1] == v:
            continue  # nsga2:nsga2 -> nsga2
        if v:
            parts.append(v)
    return ":".join(parts) or "(all)"


# --- statistics ---------------------------------------------------------------------------------

TESTS = ("auto", "nonparametric", "parametric")


def _oriented(x: np.ndarray, lower_is_better: bool) -> np.ndarray:
    """Values on the 'lower is better' scale the statistics module works on."""
    return x if lower_is_better else -x


def summary_row(stratum: str, group: str, g: pd.DataFrame, metric: str, lower: bool) -> dict:
    v = g[metric].to_numpy(float)
    fin = v[np.isfinite(v)]
    best, worst = (np.min, np.max) if lower else (np.max, np.min)
    q1, q3 = (np.quantile(fin, [0.25, 0.75]) if fin.size else (np.nan, np.nan))
    viol = g["u_violations"] if "u_violations" in g else None
    return {"stratum": stratum, "group": group, "runs": int(v.size), "seeds": compact_seeds(g["seed"]),
            "deterministic": bool(v.size == 1),
            "not finite": int((~np.isfinite(v)).sum()),
            "mean": float(fin.mean()) if fin.size else np.nan,
            "std": float(fin.std(ddof=1)) if fin.size > 1 else np.nan,
            "median": float(np.median(fin)) if fin.size else np.nan,
            "IQR": float(q3 - q1), "q1": float(q1), "q3": float(q3),
            "best": float(best(fin)) if fin.size else np.nan,
            "worst": (float("inf") if lower else float("-inf")) if np.isinf(v).any() else
                     (float(worst(fin)) if fin.size else np.nan),
            "u violations (runs)": int((pd.to_numeric(viol, errors="coerce").fillna(0) > 0).sum())
            if viol is not None else np.nan}


def _effects(xa: np.ndarray, xb: np.ndarray, rng: np.random.Generator, n_boot: int, paired: bool) -> dict:
    """A12, its CI, Cliff's delta and the Hodges-Lehmann shift of two oriented (lower = better)
    samples; the first is better when A12 > 0.5, delta > 0 and the shift > 0."""
    sh = statistics.median_shift_paired(xa, xb) if paired else statistics.median_shift_independent(xa, xb)
    return {"a12": statistics.a12(xb, xa), "a12_ci": statistics.a12_bootstrap_ci(xb, xa, rng, n_boot=n_boot),
            "cliffs_delta": statistics.cliffs_delta(xb, xa), "shift": (sh.estimate, sh.low, sh.high, sh.level)}


def _unpaired_reason(la: str, lb: str, ga: pd.DataFrame, gb: pd.DataFrame, a: pd.Series, b: pd.Series) -> str:
    if set(a.index) != set(b.index):
        only_a, only_b = sorted(set(a.index) - set(b.index)), sorted(set(b.index) - set(a.index))
        return "seeds differ (" + "; ".join(x for x in (f"only {la}: {compact_seeds(only_a)}" if only_a else "",
                                                         f"only {lb}: {compact_seeds(only_b)}" if only_b else "")
                                             if x) + ")"
    # a frame without base_seed (runs.csv as it is) cannot tell: no reason given, pairing by seed
    sa, sb = ({*g["base_seed"].dropna()} if "base_seed" in g else set() for g in (ga, gb))
    if sa and sb and sa != sb:  # seed i of different base seeds shares no random numbers
        return f"base seeds differ ({', '.join(map(str, sorted(sa)))} vs {', '.join(map(str, sorted(sb)))})"
    return ""


def _pair(stratum: str, la: str, lb: str, ga: pd.DataFrame, gb: pd.DataFrame, metric: str, lower: bool,
          rng: np.random.Generator, n_boot: int, parametric: bool = False) -> Pairwise:
    a = ga.dropna(subset=[metric]).set_index("seed")[metric]
    b = gb.dropna(subset=[metric]).set_index("seed")[metric]
    why = _unpaired_reason(la, lb, ga, gb, a, b)
    xa = _oriented(a.to_numpy(float), lower)
    xb = _oriented(b.to_numpy(float), lower)
    if not why:
        seeds = sorted(a.index)
        pa = _oriented(a.loc[seeds].to_numpy(float), lower)
        pb = _oriented(b.loc[seeds].to_numpy(float), lower)
        eff = _effects(pa, pb, rng, n_boot, paired=True)
        t = statistics.wilcoxon_signed_rank(pa, pb)
        if parametric:
            tt, tp = statistics.paired_t(pa, pb)
            return Pairwise(stratum, la, lb, "paired t", int(a.size), int(b.size), t.n_pairs, t.r_plus, t.r_minus,
                            tp, "t", statistic=tt, **eff)
        return Pairwise(stratum, la, lb, "signed-rank", int(a.size), int(b.size), t.n_pairs, t.r_plus, t.r_minus,
                        t.p, t.method, **eff)
    eff = _effects(xa, xb, rng, n_boot, paired=False)
    if parametric:
        fa, fb = xa[np.isfinite(xa)], xb[np.isfinite(xb)]
        r = sst.ttest_ind(fb, fa, equal_var=False) if fa.size > 1 and fb.size > 1 else None
        return Pairwise(stratum, la, lb, "Welch t", int(a.size), int(b.size), 0, np.nan, np.nan,
                        float(r.pvalue) if r is not None else np.nan, "t", why_unpaired=why,
                        statistic=float(r.statistic) if r is not None else np.nan, **eff)
    p = statistics.rank_sum_p(xa, xb)
    return Pairwise(stratum, la, lb, "rank-sum", int(a.size), int(b.size), 0, np.nan, np.nan, p, "auto",
                    why_unpaired=why, **eff)


def _baseline_pair(stratum: str, la: str, lb: str, ga: pd.DataFrame, gb: pd.DataFrame, metric: str, lower: bool,
                   rng: np.random.Generator, n_boot: int, parametric: bool = False) -> Pairwise:
    """``la`` (several runs) against the deterministic ``lb`` (one run): a one-sample test of la's
    runs against lb's value. Kept out of the pairwise Holm family (family "baseline")."""
    xa = _oriented(ga[metric].dropna().to_numpy(float), lower)
    c = float(_oriented(gb[metric].dropna().to_numpy(float), lower)[0]) if gb[metric].notna().any() else np.nan
    const = np.full(xa.shape, c)
    eff = _effects(xa, const, rng, n_boot, paired=True)
    t = statistics.one_sample_signed_rank(xa, c)
    if parametric:
        fin = xa[np.isfinite(xa)]
        r = sst.ttest_1samp(fin, c) if fin.size > 1 and np.ptp(fin) > 0 else None
        return Pairwise(stratum, la, lb, "one-sample t", int(xa.size), 1, 0, t.r_plus, t.r_minus,
                        float(r.pvalue) if r is not None else np.nan, "t", family="baseline",
                        statistic=-float(r.statistic) if r is not None else np.nan, **eff)
    return Pairwise(stratum, la, lb, "one-sample signed-rank", int(xa.size), 1, 0, t.r_plus, t.r_minus, t.p,
                    t.method, family="baseline", **eff)


def _constants(stratum: str, la: str, lb: str, ga: pd.DataFrame, gb: pd.DataFrame, metric: str,
               lower: bool) -> Pairwise:
    """Two deterministic groups: one number each, nothing to test; the difference is given as the shift."""
    a = float(_oriented(ga[metric].to_numpy(float), lower)[0])
    b = float(_oriented(gb[metric].to_numpy(float), lower)[0])
    d = b - a if np.isfinite(a) and np.isfinite(b) else np.nan
    a12 = 1.0 if a < b else 0.0 if a > b else 0.5
    return Pairwise(stratum, la, lb, "none (both deterministic)", 1, 1, 0, np.nan, np.nan, np.nan, "none", a12,
                    (np.nan, np.nan), family="baseline", cliffs_delta=2 * a12 - 1, shift=(d, np.nan, np.nan, np.nan))


def nemenyi_cd(k: int, n_blocks: int, alpha: float) -> float:
    """Nemenyi critical difference of mean ranks: q_alpha sqrt(k (k + 1) / (6 N)), with q_alpha the
    studentized-range quantile over sqrt(2) (Demsar 2006)."""
    q = sst.studentized_range.ppf(1.0 - alpha, k, np.inf) / math.sqrt(2.0)
    return float(q * math.sqrt(k * (k + 1) / (6.0 * n_blocks)))


def _blocks(groups: dict[str, pd.DataFrame], metric: str) -> tuple[list[str], list[str], list[int]]:
    """(kept groups, left-out groups, shared seeds) of the blocked tests: a group with under half the
    largest seed count (a deterministic baseline: one run) would cut the blocks to almost nothing."""
    seeds = {g: set(df.dropna(subset=[metric])["seed"].astype(int)) for g, df in groups.items()}
    most = max(len(s) for s in seeds.values())
    kept = [g for g in groups if len(seeds[g]) * 2 >= most and len(seeds[g]) > 1]
    excluded = [g for g in groups if g not in kept]
    blocks = sorted(set.intersection(*(seeds[g] for g in kept))) if kept else []
    return kept, excluded, blocks


def _matrix(groups: dict[str, pd.DataFrame], kept: list[str], blocks: list[int], metric: str, lower: bool) -> np.ndarray:
    return np.column_stack([_oriented(groups[g].dropna(subset=[metric]).set_index("seed").loc[blocks, metric]
                                      .to_numpy(float), lower) for g in kept])


def _friedman(stratum: str, groups: dict[str, pd.DataFrame], metric: str, lower: bool, alpha: float,
              posthoc: str, parametric: bool = False) -> Friedman | str:
    """Friedman (or, ``parametric``, repeated-measures ANOVA with Tukey's HSD) over the seeds all
    kept groups share; a reason string when it cannot run."""
    import scikit_posthocs as sp

    kept, excluded, blocks = _blocks(groups, metric)
    if len(kept) < 3:
        return f"{stratum}: Friedman needs >= 3 groups with shared seeds ({len(kept)} here)"
    if len(blocks) < 2:
        return f"{stratum}: Friedman needs >= 2 seeds shared by all groups ({len(blocks)} here)"
    mat = _matrix(groups, kept, blocks, metric, lower)
    (mat,) = statistics._finite_surrogate(mat)  # diverged runs rank as the worst, tied with each other
    ranks = sst.rankdata(mat, axis=1).mean(axis=0)
    cd = nemenyi_cd(len(kept), len(blocks), alpha)
    if parametric:
        F, p, df1, df2 = statistics.rm_anova(mat)
        hsd = sst.tukey_hsd(*mat.T)
        ph = pd.DataFrame(hsd.pvalue, index=kept, columns=kept)
        return Friedman(stratum, kept, blocks, F, p, dict(zip(kept, map(float, ranks))), ph, "Tukey HSD", cd,
                        excluded, "repeated-measures ANOVA", (df1, df2))
    res = sst.friedmanchisquare(*mat.T)
    frame = pd.DataFrame(mat, columns=kept)
    if posthoc == "nemenyi":
        ph = sp.posthoc_nemenyi_friedman(frame)
        name = "Nemenyi"
    else:
        ph = sp.posthoc_siegel_friedman(frame, p_adjust="holm")
        name = "Siegel-Castellan, Holm-adjusted"
    ph = ph.loc[kept, kept].astype(float)
    return Friedman(stratum, kept, blocks, float(res.statistic), float(res.pvalue), dict(zip(kept, map(float, ranks))),
                    ph, name, cd, excluded)


def choose_by(frame: pd.DataFrame) -> tuple[str, str]:
    """(--by, why) when none is given: several experiments -> experiment; one sweep -> point (its
    points compared per variant); one experiment -> variant."""
    exps = sorted(set(frame["experiment"].astype(str))) if "experiment" in frame else []
    points = sorted(set(frame["point"].astype(str)) - {""}) if "point" in frame else []
    if len(exps) > 1:
        return "experiment", f"{len(exps)} experiments selected"
    if len(points) > 1:
        return "point", f"{exps[0] if exps else 'the selection'} is a sweep of {len(points)} points, compared per variant"
    return "variant", f"one experiment ({exps[0] if exps else '?'}): its variants are compared"


def compare(frame: pd.DataFrame, metric: str = "mean_abs_error", by: str = "experiment", lower_is_better: bool = True,
            alpha: float = 0.05, posthoc: str = "nemenyi", n_boot: int = 2000,
            sources: list[str] | None = None, test: str = "auto") -> Comparison:
    """Compare the groups of ``frame`` (as from :func:`select`) inside every stratum.

    ``by="auto"`` picks it from the selection (:func:`choose_by`). ``test``: auto (the data decide,
    :func:`motorde.analysis.statistics.choose_test`, per stratum), nonparametric or parametric.
    A group with one run (the oracle, the nominal controller) is a constant: the other groups are
    tested against it by a one-sample test, in a Holm family of their own."""
    if posthoc not in POSTHOC:
        raise UserError(f"--posthoc: {posthoc!r} is not valid; allowed: {', '.join(POSTHOC)}")
    if not (0.0 < alpha < 1.0):
        raise UserError(f"--alpha: {alpha!r} is not valid; allowed: a number in (0, 1)")
    if test not in TESTS:
        raise UserError(f"--test: {test!r} is not valid; allowed: {', '.join(TESTS)}")
    by_reason = ""
    if by == "auto":
        by, by_reason = choose_by(frame)
    gcols = parse_by(by)
    scols = [c for c in IDENTITY if c in frame.columns and c not in gcols and frame[c].astype(str).nunique() > 1]
    if "algorithm" in scols and "variant" in gcols:
        scols.remove("algorithm")
    summary, pairs, fried, skipped, choices = [], [], [], [], {}
    strata = frame.groupby(scols, sort=False) if scols else [((), frame)]
    for si, (skey, sdf) in enumerate(strata):
        skey = skey if isinstance(skey, tuple) else (skey,)
        # one stratum: named after what all its runs share (e.g. the experiment), not "(all)"
        slabel = _label(skey, tuple(scols)) if scols else _label(
            tuple(sdf[c].iloc[0] for c in IDENTITY if c in sdf and c not in gcols and sdf[c].astype(str).nunique() == 1
                  and c in ("experiment", "point", "problem")),
            tuple(c for c in IDENTITY if c in sdf and c not in gcols and sdf[c].astype(str).nunique() == 1
                  and c in ("experiment", "point", "problem")))
        groups: dict[str, pd.DataFrame] = {}
        for gkey, gdf in sdf.groupby(list(gcols), sort=False):
            gkey = gkey if isinstance(gkey, tuple) else (gkey,)
            label = _label(gkey, gcols)
            dup = gdf.duplicated("seed", keep="last")
            if dup.any():
                raise UserError(f"--by {by}: group {label!r} in stratum {slabel!r} has several runs per seed; "
                                f"add a filter (--experiment, --variant, --point) or combine --by fields")
            groups[label] = gdf
        for label, gdf in groups.items():
            summary.append(summary_row(slabel, label, gdf, metric, lower_is_better))
        if len(groups) < 2:
            skipped.append(f"{slabel}: only one group ({next(iter(groups))}), nothing to compare")
            continue
        det = {g for g, df in groups.items() if df[metric].notna().sum() <= 1}
        kept, _, blocks = _blocks(groups, metric)
        if len(det) == len(groups):
            pass  # nothing to choose a test for
        elif len(kept) >= 2 and len(blocks) >= 2:
            choice = statistics.choose_test({g: _matrix(groups, [g], blocks, metric, lower_is_better)[:, 0]
                                             for g in kept}, alpha=alpha, mode=test)
        else:
            stoch = [g for g in groups if g not in det]
            choice = statistics.choose_test({g: _oriented(groups[g][metric].dropna().to_numpy(float), lower_is_better)
                                             for g in stoch}, alpha=alpha, mode=test)
        if len(det) < len(groups):
            choices[slabel] = choice
        else:
            choice = statistics.choose_test({}, mode="nonparametric")
            skipped.append(f"{slabel}: every group is deterministic (one run each): values only, no test")
        labels = list(groups)
        pi = 0
        for i in range(len(labels)):
            for j in range(i + 1, len(labels)):
                rng = np.random.default_rng([BOOTSTRAP_SEED, si, pi])
                la, lb = labels[i], labels[j]
                if la in det and lb in det:
                    pairs.append(_constants(slabel, la, lb, groups[la], groups[lb], metric, lower_is_better))
                elif la in det or lb in det:
                    s_, d_ = (lb, la) if la in det else (la, lb)  # the runs first, the constant second
                    pairs.append(_baseline_pair(slabel, s_, d_, groups[s_], groups[d_], metric, lower_is_better,
                                                rng, n_boot, choice.parametric))
                else:
                    pairs.append(_pair(slabel, la, lb, groups[la], groups[lb], metric, lower_is_better, rng, n_boot,
                                       choice.parametric))
                pi += 1
        if len([g for g in groups if g not in det]) >= 3:
            f = _friedman(slabel, groups, metric, lower_is_better, alpha, posthoc, choice.parametric)
            if isinstance(f, str):
                skipped.append(f)
            else:
                fried.append(f)
    for fam in ("pairwise", "baseline"):
        rows = [pw for pw in pairs if pw.family == fam]
        for pw, p in zip(rows, statistics.holm([pw.p for pw in rows])):
            pw.p_holm = float(p)
    return Comparison(metric, gcols, lower_is_better, alpha, pd.DataFrame(summary), pairs, fried, skipped,
                      list(sources or []), choices, by_reason, test)
