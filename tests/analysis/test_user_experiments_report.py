"""A user's own sweep beside exp1 at 3 seeds: REPORT.md and index.html open with the summary, show
the sweep with its plot, and give the user's config no paper rows (issue 14's acceptance)."""
import re
from pathlib import Path

import pandas as pd
import pytest
import yaml

from motorde.analysis import report
from motorde.experiments.runner import run_experiment

ROOT = Path(__file__).resolve().parents[2]
USER = {"experiment": "mine", "seeds": 2, "plant": {"t_final": 0.3},
        "optimiser": {"NP": 10, "G_max": 3, "engine": "numpy"},
        "algorithms": [{"name": "mde", "variants": [{"name": "rand/1/bin", "F": 0.5}]}],
        "sweep": {"F": [0.3, 0.7]}}


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    root = tmp_path_factory.mktemp("user")
    run_experiment(USER, out=str(root / "results"))
    run_experiment(ROOT / "configs" / "exp1.yaml", out=str(root / "results"), seeds=3,
                   variants=["current-to-rand/1", "oracle"])
    return report.build_report(root / "results", n_boot=100)


def test_summary_first_then_the_sweep_with_its_plot(built):
    md = (built.out_dir / "REPORT.md").read_text()
    headings = re.findall(r"^## (.+)$", md, re.M)
    assert headings[0] == "Summary"
    assert headings.index("Your experiments and sweeps") < headings.index("Claims")  # exp1 is tested
    sweep = md.split("### Sweep mine")[1].split("\n## ")[0]
    assert "![sweep_mine](figures/sweep_mine.png)" in sweep and (built.out_dir / "figures" / "sweep_mine.png").exists()
    table = pd.read_csv(built.out_dir / "tables" / "sweep_mine.csv")
    assert sorted(table["F"]) == [0.3, 0.7]


def test_no_paper_rows_for_the_user_config(built):
    tables = built.out_dir / "tables"
    papers = sorted(p.stem for p in tables.glob("table*.csv"))
    assert papers == ["table2_exp1"]  # exp1 alone: no Tables 3-8 made of paper values only
    t2 = pd.read_csv(tables / "table2_exp1.csv")
    assert set(t2.loc[t2["runs"] > 0, "variant"]) == {"current-to-rand/1", "oracle"}
    for p in tables.glob("*.csv"):
        if p.stem.startswith(("table", "pvalue", "claims")):
            assert "mine" not in p.read_text(), p.name
    assert not (tables / "pvalue_check.csv").exists()  # no Wilcoxon table, so no re-check of the paper's p


def test_index_html_shows_the_same(built):
    html = (built.out_dir / "index.html").read_text()
    first = re.search(r"<section id=\"([^\"]+)\">", html).group(1)
    assert first == "summary"
    sweep = html.split('id="sweep-mine"')[1].split("</section>")[0]
    assert '<img src="data:image/png;base64,' in sweep and 'id="table-sweep_mine"' in sweep
