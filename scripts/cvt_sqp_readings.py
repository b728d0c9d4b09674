"""The SQP readings of a 2007 run against Table II (2 of 10 runs converge) and the warm starts.

    python scripts/cvt_sqp_readings.py [--config configs/cvt_goal_attainment.yaml] [--out FILE.md]

Prints (and writes with --out) three markdown tables:
  1. the feasibility of every Table II start under the calibrated model (violated g_k);
  2. for the default, every reading option alone, every pair, the "2007 run" sets and the
     full set with one option left out at a time (options of ``goal_attainment:``, each at its
     default or its 2007 value), the converged count of the 10 Table II runs, which runs
     converge, whether those are the paper's runs 1 and 6 (start p2), and the warm starts
     that converge with a lower lambda than their start;
  3. the outcome of every run under the readings that give 2 of 10, if any.
Runs go through the family's own execute(), exactly as `motorde run` computes them (nothing
is stored), in joblib workers, which run BLAS on one thread: the SQP paths depend on BLAS's
summation order (docs/reproduction-cvt.md), and one thread is what the committed results used.
"""
from __future__ import annotations

import argparse
import itertools
from pathlib import Path

import numpy as np

from motorde.families.cvt import family as cvt_family
from motorde.runner.runner import prepare
from motorde.problems.cvt import constraints, CONSTRAINT_SCALE

# option -> its 2007 value (the default is the other one); Matlab limits as one option
READINGS = {
    "ode_failure": ["goal_attainment.ode_failure=diverge"],
    "no_box": ["goal_attainment.box_bounds=false"],
    "matlab_limits": ["goal_attainment.maxiter=400", "goal_attainment.ftol=1.0e-6", "goal_attainment.max_evaluations=600"],
    "gradients": ["goal_attainment.gradients=finite_difference"],
    "scaling": ["goal_attainment.scaling=none"],
    "printed": ["goal_attainment.objective_space=printed"],
}
PAPER_CONVERGED = {1, 6}
STATED = ("ode_failure", "no_box", "matlab_limits", "scaling")  # a 2007 run with the paper's sensitivity gradients


def combinations() -> list[tuple[str, ...]]:
    names = list(READINGS)
    combos = [()] + [(n,) for n in names] + list(itertools.combinations(names, 2))
    combos += [STATED, STATED + ("printed",), STATED + ("gradients",), STATED + ("gradients", "printed")]
    combos += [tuple(n for n in names if n != left) for left in names]
    seen, out = set(), []
    for c in combos:
        key = frozenset(c)
        if key not in seen:
            seen.add(key)
            out.append(tuple(n for n in names if n in c))
    return out


def _one(config: str, combo: tuple[str, ...], name: str) -> dict:
    sets = [s for n in combo for s in READINGS[n]]
    cfg = prepare(config, sets=sets)
    alg = next(a for a in cfg["algorithms"] if a["name"] == "goal_attainment")
    var = next(v for v in alg["variants"] if v["name"] == name)
    row, _ = cvt_family.execute(cfg, alg, var, 0)
    return {"combo": combo, "variant": name, **row}


def start_feasibility(cfg: dict) -> list[tuple[int, list[float], list[str]]]:
    """(run, start, violated constraints 'gk (value)') for every Table II start."""
    out = []
    for r in cvt_family.published()["table_II"]:
        g = constraints(np.asarray(r["start"], float)[None, :], cfg["model"]["r_c"])[0]
        bad = [f"g{k + 1} ({g[k] / CONSTRAINT_SCALE[k]:+.3g})" for k in range(g.size) if g[k] > 0]
        out.append((r["run"], r["start"], bad))
    return out


def warm_improves(cfg: dict, rows: list[dict]) -> int:
    """Warm starts that converge to a lower goal-attainment lambda than their start's
    (lambda0 = max_i (Phi_i/W_i - goal_i)/w_i, in the objective space of the config)."""
    ga = cfg["goal_attainment"]
    printed = ga["objective_space"] == "printed"
    problem = cvt_family.make_problem(cfg, normalised=not printed)
    n = 0
    for r in rows:
        if not r["converged"]:
            continue
        start = np.asarray(eval(r["start"]), float)  # noqa: S307 - our own JSON list of floats
        phi0 = problem.objectives(start[None, :])[0]
        lam0 = float(np.max((phi0 - np.asarray(ga["goals"])) / np.asarray(eval(r["weights"]))))  # noqa: S307
        n += r["lambda"] < lam0 - 1e-9
    return n


def main() -> None:
    from joblib import Parallel, delayed

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default="configs/cvt_goal_attainment.yaml")
    ap.add_argument("--out", default=None)
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    base = prepare(args.config)
    lines = ["# CVT goal attainment under the SQP readings of a 2007 run", "",
             "Made by `python scripts/cvt_sqp_readings.py --out docs/ablations/cvt_sqp_readings.md` (2 joblib workers, "
             "one BLAS thread each). Options, their 2007 values and the discussion: "
             "[`../reproduction-cvt.md`](../reproduction-cvt.md), \"SQP readings\". `printed` = `objective_space: printed`, "
             "`scaling` = `scaling: none`, `no_box` = `box_bounds: false`, `gradients` = `finite_difference`, "
             "`matlab_limits` = maxiter 400, ftol 1e-6, max_evaluations 600, `ode_failure` = `diverge`.", "",
             "Table II starts under the calibrated model (r_c = %g m); violated g_k (scaled value):" % base["model"]["r_c"], "",
             "| run | start | violated |", "|---|---|---|"]
    for run, start, bad in start_feasibility(base):
        lines.append(f"| {run} | {start} | {', '.join(bad) if bad else 'feasible'} |")
    print("\n".join(lines), flush=True)
    alg = next(a for a in base["algorithms"] if a["name"] == "goal_attainment")
    names = [v["name"] for v in alg["variants"] if v["name"].startswith(("table_II/", "warm/"))]
    combos = combinations()
    rows = Parallel(n_jobs=args.jobs)(delayed(_one)(args.config, c, n) for c in combos for n in names)
    lines += ["", "| readings at their 2007 value | Table II converged | which runs | = paper's {1, 6} | "
              "warm converged | warm improved |", "|---|---|---|---|---|---|"]
    hits = []
    for combo in combos:
        cfg = prepare(args.config, sets=[s for n in combo for s in READINGS[n]])
        t2 = [r for r in rows if r["combo"] == combo and r["variant"].startswith("table_II/")]
        warm = [r for r in rows if r["combo"] == combo and r["variant"].startswith("warm/")]
        conv = [int(r["variant"][-2:]) for r in t2 if r["converged"]]
        label = ", ".join(combo) if combo else "none (default)"
        lines.append(f"| {label} | {len(conv)}/10 | {conv} | {'yes' if set(conv) == PAPER_CONVERGED else 'no'} | "
                     f"{sum(bool(r['converged']) for r in warm)}/10 | {warm_improves(cfg, warm)}/10 |")
        if len(conv) == 2:
            hits.append((label, t2))
    lines += ["", "Runs of the readings giving 2 of 10:" if hits else "No reading gives 2 of 10."]
    for label, t2 in hits:
        lines += ["", f"readings: {label}", "", "| run | converged | status | message | iterations |",
                  "|---|---|---|---|---|"]
        lines += [f"| {r['variant']} | {r['converged']} | {r['status']} | {r['message']} | {r['iterations']} |" for r in t2]
    text = "\n".join(lines)
    print(text)
    if args.out:
        Path(args.out).write_text(text + "\n")
    if args.out:  # every run's row, for a closer look
        Path(args.out).with_suffix(".csv").write_text(
            __import__("pandas").DataFrame(rows).assign(combo=lambda d: d["combo"].map(lambda c: "+".join(c) or "default"))
            .to_csv(index=False))


if __name__ == "__main__":
    main()
