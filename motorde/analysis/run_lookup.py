"""Find one stored run by its id, or by (experiment, variant, seed), for `motorde show` and `motorde plot`.

A run id is ``<algorithm>__<variant with / as ->__s<seed:03d>__<first 12 hex of run_key>``, the
stem of its ``runs/<run_id>.{json,npz}`` files (RunSpec.run_id). Only runs.csv is committed, so
the id is rebuilt from the row; the arrays are there only where the per-run files were kept.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from motorde.analysis.results import run_id_of
from motorde.core.errors import UserError, did_you_mean  # noqa: F401 (did_you_mean: used by cli)


@dataclass
class FoundRun:
    experiment: object          # motorde.analysis.report.Experiment
    row: pd.Series
    run_id: str

    def arrays(self) -> dict | None:
        return self.experiment.load_arrays(self.row)

    def variant_settings(self) -> dict:
        """The algorithm entry and variant of the resolved config ({} when it was not kept)."""
        for alg in self.experiment.config.get("algorithms", []) or []:
            if str(alg.get("name")) != str(self.row["algorithm"]):
                continue
            for var in alg.get("variants", []) or []:
                if str(var.get("name")) == str(self.row["variant"]):
                    return {"algorithm": alg.get("name"), "params": alg.get("params", {}) or {}, "variant": var}
        return {}


def resolve_experiments(names, given: str, flag: str = "--experiment", where: str = "") -> list[str]:
    """The experiments ``given`` names: itself, else every point of the sweep it names (a sweep's
    base name, or any leading part of its points' names up to a ``__``), else its unique prefix.
    UserError with the names there are (and the closest) otherwise."""
    names = list(names)
    if given in names:
        return [given]
    points = [n for n in names if n.startswith(given + "__")]
    if points:
        return points
    prefixed = [n for n in names if n.startswith(given)]
    if len(prefixed) == 1:
        return prefixed
    bases = sorted({n.split("__")[0] for n in names})
    shown = ", ".join(bases) or "(none)"
    if len(prefixed) > 1:
        raise UserError(f"{flag}: {given!r} is the start of {len(prefixed)} experiments "
                        f"({', '.join(prefixed[:4])}{' …' if len(prefixed) > 4 else ''}); give more of the name")
    raise UserError(f"{flag}: {given!r} is not in {where or 'the results'}{did_you_mean(given, bases + names)}; "
                    f"allowed: {shown} (a sweep's name means all its points)")


def _all_rows(results: Path) -> list[tuple[object, pd.Series]]:
    from motorde.analysis.results import load_results

    out = []
    for exp in load_results(Path(results), []).values():
        for _, row in exp.runs.iterrows():
            out.append((exp, row))
    return out


def find_run(results: Path, run_id: str | None = None, experiment: str | None = None,
             variant: str | None = None, seed: int | None = None) -> FoundRun:
    """The one run matching; UserError naming what was asked and what exists otherwise.

    ``run_id`` may be the full id or any unique prefix of it (e.g. without the key part),
    optionally preceded by ``<experiment>/``.
    """
    rows = _all_rows(results)
    if run_id:
        # "exp1/mde__rand-1-bin__s003" picks the experiment too (variant slugs never hold a "/")
        exp_part, _, id_part = run_id.rpartition("/")
        hits = [(e, r) for e, r in rows if run_id_of(r).startswith(id_part) and (not exp_part or e.name == exp_part)]
        what = f"run id {run_id!r}"
    else:
        if experiment is None or variant is None:
            raise UserError("--run: missing; give a run id, or --experiment, --variant and --seed")
        hits = [(e, r) for e, r in rows if e.name == experiment and str(r["variant"]) == variant and
                (seed is None or int(r["seed"]) == int(seed))]
        what = f"--experiment {experiment} --variant {variant}" + (f" --seed {seed}" if seed is not None else "")
        exps = resolve_experiments(sorted({e.name for e, _ in rows}), experiment, where=str(results))
        hits = [(e, r) for e, r in rows if e.name in exps and str(r["variant"]) == variant and
                (seed is None or int(r["seed"]) == int(seed))]
        if not any(e.name in exps and str(r["variant"]) == variant for e, r in rows):
            names = sorted({str(r["variant"]) for e, r in rows if e.name in exps})
            raise UserError(f"--variant: {variant!r} is not in {experiment}{did_you_mean(variant, names)}; "
                            f"allowed: {', '.join(names)}")
    if not hits:
        import difflib

        ids = [f"{e.name}/{run_id_of(r)}" for e, r in rows]
        short = {i.rsplit("__", 1)[0]: i for i in ids}  # the ids without their key part, as people type them
        asked = run_id if run_id else f"{experiment}/{variant}"
        near = difflib.get_close_matches(asked, list(short), n=3, cutoff=0.75)
        hint = f"; did you mean {', '.join(near)}?" if near else ""
        raise UserError(f"{what}: no such run in {results}{hint} (`motorde list runs {results}` lists them)")
    if len(hits) > 1:
        ids = sorted(f"{e.name}/{run_id_of(r)}" for e, r in hits)
        raise UserError(f"{what}: {len(hits)} runs match ({', '.join(ids[:3])}{' …' if len(ids) > 3 else ''}); "
                        "give more of the run id, or EXPERIMENT/RUN_ID (a sweep point's full name)")
    e, r = hits[0]
    return FoundRun(e, r, run_id_of(r))


def list_runs(results: Path) -> pd.DataFrame:
    """experiment, run id, algorithm, variant, seed and whether the per-run arrays are on disk."""
    recs = [{"experiment": e.name, "run_id": run_id_of(r), "algorithm": r["algorithm"], "variant": r["variant"],
             "seed": int(r["seed"]), "arrays": e.npz_path(r) is not None} for e, r in _all_rows(results)]
    return pd.DataFrame(recs, columns=["experiment", "run_id", "algorithm", "variant", "seed", "arrays"])
