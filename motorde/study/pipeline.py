"""The reading-robustness study end to end (``motorde readings STUDY``): screening, follow-up and
the fitted reading.

Phases, each resuming from the runs already stored (the runner caches by run key):

  1. the default reading and the screening design (Plackett-Burman or fractional factorial);
  2. main effects on the screening points, then each block's full factorial on its
     ``followup.factors`` factors with the largest standardised effects on the protocol's fit
     responses (an exploratory block: on its own responses), the fitted blocks' other factors at
     their better fit level (``followup.others: best``) or at the default
     (:func:`motorde.study.effects.followup_plan`);
  3. design.csv (with the protocol's hash), protocol.json, effects.csv (+ main_effects.png/.pdf)
     and claim_robustness.csv in the study's out;
  4. the fitted reading: the point of a fitted block (or the baseline) with the lowest Tables 2-3
     fit loss, written as the overlay ``fit.reading``, run at ``fit.seeds`` seeds into
     ``fit.out/<experiment>/``, reported in ``fit.report`` and compared with the default reading's
     results, every row marked fit or hold-out.
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import Callable, Optional

import pandas as pd

from motorde.analysis.report import build_report
from motorde.core.errors import UserError
from motorde.runner.config import flatten
from motorde.runner.runner import run_points
from motorde.study import design as exr
from motorde.study import effects as eff_mod
from motorde.study import scoring as ana
from motorde.study import sections
from motorde.study.study_file import load_study

PHASES = ("screening", "followup", "fit")  # run_study's ``until``: the last phase it runs


def design_rows(study, points, scores: dict[str, dict]) -> pd.DataFrame:
    rows = []
    for p in points:
        levels = p.levels(study)
        rows.append({"point": p.id, "phase": p.phase, "block": p.block, "protocol": study.protocol_hash,
                     "seeds": " ".join(f"{e}={n}" for e, n in p.seeds.items()), **levels,
                     **{f"code_{f.name}": p.coded[f.name] for f in study.factors}, **scores[p.id]})
    return pd.DataFrame(rows)


def score_points(study, points, cvt_cache: dict | None = None) -> dict[str, dict]:
    return {p.id: ana.score_point(exr.point_dir(study, p), seeds=p.seeds, cvt_cache=cvt_cache) for p in points}


def plan_lines(study_path: Path) -> list[str]:
    """What ``motorde readings --plan`` prints: the protocol's hash and blocks (fitted or
    exploratory), then the runs of each phase per experiment. Raises UserError on a bad study file."""
    study = load_study(study_path)
    fitted = eff_mod.check_protocol(study)
    counts = exr.plan_counts(study)
    lines = [f"protocol {study.protocol_hash}: blocks " + ", ".join(
        f"{b} ({len(n)} factor{'s' * (len(n) > 1)}, {'fitted' if b in fitted else 'exploratory'})"
        for b, n in exr.blocks(study).items())]
    lines += [f"{phase}: {sum(per.values())} runs (" + ", ".join(f"{e} {n}" for e, n in per.items()) + ")"
              for phase, per in counts.items()]
    return lines


def run_study(study_path: Path, *, jobs: Optional[int] = None, backend: Optional[str] = None,
              scheduler: Optional[str] = None, until: str = "fit", default_results: Path = Path("results"),
              progress: Callable[[int, int, str], None] | None = None, say: Callable[[str], None] = print) -> dict:
    """The whole study (see the module docstring); returns the paths written. Raises UserError on
    bad input, BatchInterrupted on Ctrl-C (finished runs are kept: run again to resume)."""
    if until not in PHASES:
        raise UserError(f"until: {until!r} is not valid; allowed: {', '.join(PHASES)}")
    study = load_study(study_path)
    fitted = eff_mod.check_protocol(study)
    exec_cfg = exr.execution(study, jobs, backend, scheduler)
    factors = [f.name for f in study.factors]
    labels = {f.name: f.labels for f in study.factors}
    written: dict[str, Path] = {}

    pts = [exr.baseline_point(study)] + exr.screening_points(study)
    groups = exr.blocks(study)
    say(f"screening: {len(pts) - 1} points ({', '.join(f'{b}: {len(n)} factors' for b, n in groups.items())}; "
        f"{study.design}) plus the default reading; seeds " + ", ".join(f"{e} {n}" for e, n in study.seeds.items()))
    rep = exr.run_design(study, pts, exec_cfg, progress=progress)
    say(f"screening: {rep.executed} run(s) executed, {rep.skipped} cached ({rep.wall_seconds:.1f} s)")
    cvt_cache: dict = {}
    scores = score_points(study, pts, cvt_cache)
    design = design_rows(study, pts, scores)
    responses = eff_mod.responses_of(design)

    def block_effects(d: pd.DataFrame, phase: str, names_of: dict[str, list[str]]) -> pd.DataFrame:
        parts = [eff_mod.main_effects(d[d["block"] == b], names, responses, phase=phase) for b, names in names_of.items()]
        return pd.concat(parts, ignore_index=True)

    eff = block_effects(design, "screening", groups)
    if until != "screening":
        # the protocol's rule: fitted blocks ranked on the fit responses only (no hold-out response read)
        tops, fixed = eff_mod.followup_plan(design, eff, groups, study.protocol, fitted, study.followup_factors,
                                        study.followup_others)
        fpts = []
        for b in groups:
            fpts += exr.followup_points(study, tops[b], fixed[b], b)
        say("follow-up: full factorials on " + "; ".join(f"{b}: {', '.join(t)}" for b, t in tops.items())
            + f" ({len(fpts)} points)")
        rep = exr.run_design(study, fpts, exec_cfg, progress=progress)
        say(f"follow-up: {rep.executed} run(s) executed, {rep.skipped} cached ({rep.wall_seconds:.1f} s)")
        scores.update(score_points(study, fpts, cvt_cache))
        pts += fpts
        design = design_rows(study, pts, scores)
        eff = pd.concat([eff, block_effects(design, "followup", tops)], ignore_index=True)
    out = study.out
    out.mkdir(parents=True, exist_ok=True)
    design.to_csv(out / "design.csv", index=False)
    eff.to_csv(out / "effects.csv", index=False)
    (out / "protocol.json").write_text(json.dumps({"hash": study.protocol_hash, "fitted_blocks": fitted,
                                                   "protocol": study.protocol}, indent=1) + "\n", encoding="utf-8")
    rob = eff_mod.claim_robustness(design, factors, labels, expected=ana.ALL_CLAIMS, blocks=groups,
                               block_exps=eff_mod.block_experiments(study))
    rob.to_csv(out / "claim_robustness.csv", index=False)
    (out / "summary.md").write_text(eff_mod.summary_markdown(design, eff, rob, factors), encoding="utf-8")
    written["summary"] = out / "summary.md"
    written.update(design=out / "design.csv", effects=out / "effects.csv", claim_robustness=out / "claim_robustness.csv",
                   protocol=out / "protocol.json",
                   figure=sections.effects_figure(eff, out / "main_effects", "screening",
                                             sections.figure_responses(study.protocol),
                                             labels=sections.factor_labels(design, factors)))
    say(f"wrote {out / 'design.csv'} ({len(design)} points), effects.csv, main_effects.png, claim_robustness.csv")
    if until != "fit":
        return written

    best = eff_mod.choose_fit(design, fitted)
    coded = {f.name: int(best[f"code_{f.name}"]) for f in study.factors}
    values = exr.overlay_values(study, coded)
    about = (f"The reading of the design point {best['point']} ({best['phase']}) of {study.path}, the lowest "
             f"fit loss on Tables 2 and 3 (mean, std, best, worst, mean_nds): {float(best['fit_loss']):.4g}, "
             f"under protocol {study.protocol_hash} (docs/readings.md): the follow-up factors were ranked and this "
             "point chosen on the fit responses alone. Generated by `motorde readings`; not the default "
             "(configs/exp*.yaml stay the literal reading). Tables 4-5, 6-8, the claims and the figures were not "
             "fitted and entered no choice: they are its hold-out.")
    written["reading"] = exr.write_overlay(study, values, about)
    say(f"fit: point {best['point']} (fit loss {float(best['fit_loss']):.4g}) -> {study.fit_reading}; "
        f"running it at {study.fit_seeds} seeds into {study.fit_out}")
    rep = run_points({**exec_cfg, "experiment": "paper_fit", "out": str(study.fit_out)},
                     exr.fit_configs(study, flatten(values)), progress=progress)
    say(f"fit: {rep.executed} run(s) executed, {rep.skipped} cached ({rep.wall_seconds:.1f} s)")
    # the fitted reading's own report, with the study's sections (claim robustness, fitted vs default)
    has_default = sections.has_dc_runs(Path(default_results))
    res = build_report(study.fit_out, study.fit_report,
                       study_from=(Path(default_results), study.out, study.fit_out) if has_default else None)
    written["report"] = study.fit_report / "REPORT.md"
    # the report already scored both readings for its fitted-versus-default section: write that table
    # (scoring a reading loads and tests all its runs, so it is not done twice)
    cmp_ = next((t.frame for t in res.tables if t.name == "fit_vs_default"), None)
    if cmp_ is not None:
        cmp_.to_csv(study.fit_report / "fit_vs_default.csv", index=False)
        written["comparison"] = study.fit_report / "fit_vs_default.csv"
    return written
