"""`motorde readings` end to end on a tiny study: design rows, overrides in place, resume, the fit."""
from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
import yaml

from motorde.runner.runner import BatchInterrupted
from motorde_cli.readings_cmd import run_study
from tests.helpers import read_runs, tiny_study



@pytest.fixture(scope="module")
def done(tmp_path_factory):
    folder = tmp_path_factory.mktemp("study_a")
    path = tiny_study(folder, followup_seeds=3)
    written = run_study(path, jobs=1, default_results=folder / "readings" / "points" / "default",
                        say=lambda m: None)
    return folder, written


def test_design_has_one_row_per_point_with_levels_codes_and_verdicts(done):
    folder, _ = done
    d = pd.read_csv(folder / "readings" / "design.csv")
    assert list(d["phase"]).count("baseline") == 1
    scr = d[d["phase"] == "screening"]
    assert len(scr) == 4 and len(d[d["phase"] == "followup"]) == 4   # PB(2 factors) = 4 runs; 2^2 follow-up
    for f in ("survival", "filter_kind"):
        assert sorted(scr[f"code_{f}"]) == [-1, -1, 1, 1]           # a balanced two-level column
    assert (scr["code_survival"] * scr["code_filter_kind"]).sum() == 0  # orthogonal columns
    assert set(d.loc[d["code_survival"] > 0, "survival"]) == {"j1"}
    for c in ("C1", "C2", "C3", "C4", "C5", "C6"):
        # two of the paper's nine variants: every claim is incomplete, and says what is missing
        assert all(v.startswith("not tested: missing exp1 variants") for v in d[f"verdict_{c}"]), c
    assert d["fit_loss"].notna().all() and "fid_log_mean" in d and "stat_C5" in d
    assert d["protocol"].nunique() == 1 and len(d["protocol"].iloc[0]) == 16   # the protocol's hash, every row
    assert {"hold_t5_order", "hold_t68_agree", "verdict_T5", "verdict_T8"} <= set(d)


def test_each_point_runs_its_reading_and_unlisted_experiments_keep_their_config(done):
    folder, _ = done
    d = pd.read_csv(folder / "readings" / "design.csv")
    for rec in d.itertuples():
        pdir = folder / "readings" / "points" / rec.point
        cfg = {e: yaml.safe_load((pdir / e / "resolved_config.yaml").read_text()) for e in ("exp1", "exp2", "exp4")}
        assert cfg["exp1"]["optimiser"]["survival"] == rec.survival
        assert cfg["exp2"]["filter"]["kind"] == rec.filter_kind
        assert cfg["exp4"]["filter"]["kind"] == rec.filter_kind
        assert cfg["exp4"]["optimiser"]["survival"] == "pareto"   # survival is MDE-only: exp4 keeps its file
        n = 3 if rec.phase == "followup" else 2   # followup.seeds = 3
        assert rec.seeds.split()[0] == f"exp1={n}"
        assert len(read_runs(pdir / "exp1" / "runs.csv")) >= 2 * n + 1  # 2 variants x n seeds + the oracle


def test_interrupted_study_resumes_to_identical_rows(done, tmp_path):
    """Interrupted once in the screening and once in the follow-up (which runs more seeds in
    folders it shares with screening points), then finished: the rows of an uninterrupted study."""
    folder, _ = done
    path = tiny_study(tmp_path, followup_seeds=3)
    state = {"batch": 0, "stop_in": 1, "after": 17, "executed": []}

    def stop(done_runs: int, total: int, text: str) -> None:
        if done_runs == 0:
            state["batch"] += 1
        elif state["batch"] == state["stop_in"] and done_runs >= state["after"]:
            raise KeyboardInterrupt

    with pytest.raises(BatchInterrupted) as exc:
        run_study(path, jobs=1, until="followup", progress=stop, say=lambda m: None)
    assert exc.value.report.executed == 17
    assert not (tmp_path / "readings" / "design.csv").exists()
    state.update(batch=0, stop_in=2, after=3)
    with pytest.raises(BatchInterrupted) as exc:
        run_study(path, jobs=1, until="followup", progress=stop, say=lambda m: None)
    assert exc.value.report.executed == 3   # stopped in the follow-up batch
    state.update(stop_in=0)
    run_study(path, jobs=1, until="followup", progress=stop, say=lambda m: None)
    a = pd.read_csv(folder / "readings" / "design.csv")
    b = pd.read_csv(tmp_path / "readings" / "design.csv")
    pd.testing.assert_frame_equal(b, a, check_exact=True)


def test_fitted_reading_is_the_lowest_fit_loss_point_and_runs_at_fit_seeds(done):
    folder, written = done
    d = pd.read_csv(folder / "readings" / "design.csv")
    best = d.loc[d["fit_loss"].idxmin()]
    overlay = yaml.safe_load((folder / "paper_fit.yaml").read_text())
    assert overlay["reading"]["name"] == "paper_fit"
    expect_surv = "j1" if best["code_survival"] > 0 else None
    assert overlay.get("optimiser", {}).get("survival") == expect_surv
    assert (overlay.get("filter", {}).get("kind") == "two_tap") == (best["code_filter_kind"] > 0)
    for e in ("exp1", "exp2", "exp3", "exp4"):
        runs = read_runs(folder / "paper_fit" / e / "runs.csv")
        assert sorted(set(runs["seed"])) == [0, 1, 2]   # fit.seeds = 3
    assert (folder / "paper_fit" / "report" / "REPORT.md").is_file()
    cmp_ = pd.read_csv(written["comparison"])
    assert np.allclose(cmp_.loc[cmp_["row"] == "rand/2/dir", "paper"].iloc[0], 0.6682)
    # fitted and held-out responses apart: every fit row first, each row's role the protocol's
    roles = cmp_["role"].tolist()
    assert roles[0] == "fit" and "fit" not in roles[roles.index("hold-out"):]
    role = dict(zip(cmp_["table"] + ":" + cmp_["row"], cmp_["role"]))
    assert role["response:fit_loss"] == "fit" and role["5:pso"] == "hold-out"
    assert role["response:hold_t5_order"] == role["verdict:T8"] == "hold-out"
    assert role["verdict:C1"] == role["response:hold_t6_agree"] == "hold-out, nearly implied by the fit"
    assert role["response:fid_log_mean"].startswith("mixed")
    proto = json.loads((folder / "readings" / "protocol.json").read_text())
    assert proto["hash"] == d["protocol"].iloc[0] and proto["protocol"]["fit"] == ["fit_loss"]


def test_the_doc_section_quotes_the_studys_files(done):
    """docs/readings.md's generated results on a study's outputs: the protocol's hash, the fitted
    point and its fit loss, every claim row and the fitted-versus-default table's rows."""
    from motorde.study.scoring import results_markdown

    folder, written = done
    text = results_markdown(folder / "readings", folder / "paper_fit" / "report")
    d = pd.read_csv(folder / "readings" / "design.csv")
    fitted = d[(d["phase"] == "baseline") | d["block"].isin(["dc_motor"])]
    best = fitted.loc[fitted["fit_loss"].idxmin()]
    assert f"Protocol `{d['protocol'].iloc[0]}`" in text
    assert f"point {best['point']} ({best['phase']}, fit loss {best['fit_loss']:.3f})" in text
    for claim in pd.read_csv(folder / "readings" / "claim_robustness.csv")["claim"]:
        assert f"| {claim} |" in text
    assert text.count("| hold-out |") >= 10 and "| fit |" in text


def test_plan_counts_shared_runs_once(tmp_path):
    from motorde.study import design as readings

    study = readings.load_study(tiny_study(tmp_path))
    counts = readings.plan_counts(study)
    # PB on 2 factors is the full 2^2, so the default reading is one of its 4 rows: 4 readings.
    # exp1: 4 x (2 variants x 2 seeds + the oracle and nominal baselines); exp2/3: 4 x 4; exp4 sees
    # only filter_kind: 2 x (2 algs x 2 seeds)
    assert counts["screening"] == {"exp1": 24, "exp2": 16, "exp3": 16, "exp4": 8}
    assert counts["fit"] == {"exp1": 3 * 2 + 2, "exp2": 6, "exp3": 6, "exp4": 6}
    assert not (tmp_path / "readings").exists()   # planning writes nothing
