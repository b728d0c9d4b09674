"""What `make readings` runs, end to end on tiny runs: a study with every kind of block of the
committed study file (the fitted DC block, rand/2/dir's one factor of four levels, the
exploratory Exp 4 block) through screening, follow-up and fit, then scripts/readings_doc.py
filling a copy of docs/readings.md from its outputs. The committed study takes half an hour;
this is the check that its outputs and its document section come out of one command."""
from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from motorde_cli.readings_cmd import run_study
from tests.helpers import tiny_study

ROOT = Path(__file__).resolve().parents[2]
FACTORS = ["survival", "filter_kind", "dir_order", "pso_topology", "pso_leader"]


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    folder = tmp_path_factory.mktemp("pipeline")
    path = tiny_study(folder, factors=FACTORS, seeds=1)
    written = run_study(path, jobs=1, default_results=folder / "readings" / "points" / "default",
                        say=lambda m: None)
    return folder, written, pd.read_csv(folder / "readings" / "design.csv")


def test_every_block_is_screened_and_followed_up(study):
    _, _, d = study
    pts = {(ph, b): sorted(g["point"]) for (ph, b), g in d.groupby(["phase", "block"])}
    assert pts[("screening", "rand2dir")] == ["r1", "r2", "r3", "r4"]
    assert pts[("followup", "rand2dir")] == ["q1", "q2", "q3", "q4"]   # the full factorial of its 4 levels
    assert len(pts[("screening", "exp4")]) == 4 and len(pts[("followup", "exp4")]) == 4
    assert len(pts[("screening", "dc_motor")]) == 4 and len(pts[("followup", "dc_motor")]) == 4
    r2d = d[(d["block"] == "rand2dir") & (d["phase"] == "screening")]
    assert sorted(r2d["dir_order"]) == sorted(["ranking", "pareto_crowding", "feasibility_rules", "draw"])
    # an exploratory block's follow-up leaves every other factor at its default
    e4 = d[(d["block"] == "exp4") & (d["phase"] == "followup")]
    assert (e4[["code_survival", "code_filter_kind", "code_dir_order"]] == -1).all().all()


def test_the_exploratory_block_is_never_the_fit(study):
    folder, _, d = study
    proto = json.loads((folder / "readings" / "protocol.json").read_text())
    assert proto["fitted_blocks"] == ["dc_motor", "rand2dir"]
    cand = d[(d["phase"] == "baseline") | d["block"].isin(proto["fitted_blocks"])]
    best = cand.loc[cand["fit_loss"].idxmin()]
    text = (folder / "paper_fit.yaml").read_text()
    assert f"design point {best['point']} " in text
    # Exp 4's points leave Exp 1-2 at the default reading, so they tie with the baseline's fit loss
    e4 = d[d["block"] == "exp4"]
    base = d.loc[d["phase"] == "baseline", "fit_loss"].iloc[0]
    assert (e4["fit_loss"] == base).all() and not best["point"].startswith(("e", "h"))
    assert "topology" not in text and "leader" not in text   # so Exp 4's readings stay out of the overlay


def test_claim_robustness_has_the_tables_and_the_exp4_factors(study):
    folder, _, _ = study
    rob = pd.read_csv(folder / "readings" / "claim_robustness.csv").set_index("claim")
    assert {"C1", "C3", "C5", "T5", "T6", "T7", "T8"} <= set(rob.index)
    eff = pd.read_csv(folder / "readings" / "effects.csv")
    scr = eff[eff["phase"] == "screening"]
    assert {"pso_topology", "pso_leader", "dir_order"} <= set(scr["factor"])
    assert {"hold_t5_order", "hold_t5_loss", "hold_t8_pso_agree"} <= set(scr["response"])
    assert set(scr.loc[scr["factor"] == "dir_order", "level"]) == {"pareto_crowding", "feasibility_rules", "draw"}


def test_readings_doc_fills_the_section_from_the_outputs(study, tmp_path):
    from motorde.study.scoring import doc_block, results_markdown

    folder, _, d = study
    doc = tmp_path / "readings.md"
    shutil.copyfile(ROOT / "docs" / "readings.md", doc)
    before = doc.read_text()
    args = [sys.executable, str(ROOT / "scripts" / "readings_doc.py"), "--readings", str(folder / "readings"),
            "--fit-report", str(folder / "paper_fit" / "report"), "--doc", str(doc)]
    proc = subprocess.run(args, capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip().endswith("updated")
    block = doc_block(doc)
    assert block == results_markdown(folder / "readings", folder / "paper_fit" / "report")
    assert f"Protocol `{d['protocol'].iloc[0]}`" in block
    for heading in ("**The follow-up factors**", "**rand/2/dir's readings**", "**Exp 4's readings**",
                    "Exp 4 block points with Table 5's order", "**Claim robustness**", "**The fitted reading** is point"):
        assert heading in block, heading
    assert "| exp4 | hold_t5_order, hold_t5_loss" in block    # ranked on the exploratory responses
    assert "| rand2dir | fit_loss | dir_order |" in block
    # the text outside the markers is the committed document's
    head = before[:before.index("<!-- results:")]
    assert doc.read_text().startswith(head)
    again = subprocess.run(args, capture_output=True, text=True, cwd=ROOT)
    assert again.returncode == 0 and again.stdout.strip().endswith("unchanged")
