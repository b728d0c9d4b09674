"""A researcher's own experiments end to end (issues 14 and 25): a config with a two-key sweep and a
deterministic baseline at 3 seeds beside exp1, then `stats`, `compare --by variant` and `plot
--experiment <sweep>` through the CLI. REPORT.md and index.html open with the summary and show the
sweep with its std, its test and the heat map; COMPARE.md marks the one-sample rows and has no
empty table; every figure that stats and plot write keeps its titles clear of each other and of
the panels (matplotlib's text extents, figures.title_overlaps)."""
import re
from pathlib import Path

import matplotlib.figure
import pandas as pd
import pytest
from typer.testing import CliRunner

from motorde.analysis.figures import title_overlaps
from motorde.runner.runner import run_experiment
from motorde_cli.main import app

ROOT = Path(__file__).resolve().parents[2]
USER = {"experiment": "mine", "seeds": 3, "plant": {"t_final": 0.3},
        "optimiser": {"NP": 10, "G_max": 3},
        "algorithms": [{"name": "mde", "variants": [{"name": "rand/1/bin", "F": 0.5},
                                                    {"name": "current-to-rand/1", "F": 0.5, "K": 0.4}]},
                       {"name": "nominal"}],
        "sweep": {"F": [0.3, 0.7], "plant.drift": [0.0, 0.2]}}


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    root = tmp_path_factory.mktemp("user")
    results = root / "results"
    run_experiment(USER, out=str(results))
    run_experiment(ROOT / "configs" / "exp1.yaml", out=str(results), seeds=3,
                   variants=["current-to-rand/1", "oracle", "nominal"])
    drawn: dict[str, list] = {}
    original = matplotlib.figure.Figure.savefig

    def checked(fig, fname, *args, **kwargs):  # every figure any command saves, checked as it is saved
        drawn[Path(str(fname)).name] = title_overlaps(fig)
        return original(fig, fname, *args, **kwargs)

    matplotlib.figure.Figure.savefig = checked
    runner = CliRunner()
    try:
        out = {"stats": runner.invoke(app, ["stats", str(results), "--n-boot", "100", "--quiet"]),
               "compare": runner.invoke(app, ["compare", str(results), "--experiment", "exp1", "--by", "variant",
                                              "--n-boot", "100", "--out", str(root / "cmp")]),
               "compare_sweep": runner.invoke(app, ["compare", str(results), "--experiment", "mine", "--n-boot", "100",
                                                    "--out", str(root / "cmp_sweep")]),
               "plot_sweep": runner.invoke(app, ["plot", str(results), "--experiment", "mine", "--out",
                                                 str(root / "plots")]),
               "plot_run": runner.invoke(app, ["plot", str(results), "--run", "exp1/mde__current-to-rand-1__s000",
                                               "--t", "1.5", "--out", str(root / "plots")]),
               "plot_band": runner.invoke(app, ["plot", str(results), "--experiment", "exp1", "--out",
                                                str(root / "plots")])}
    finally:
        matplotlib.figure.Figure.savefig = original
    for name, res in out.items():
        assert res.exit_code == 0, (name, res.output)
    return root, out, drawn


def test_summary_first_then_the_sweep_with_std_test_and_heat_map(built):
    root, _, _ = built
    report = root / "results" / "report"
    md = (report / "REPORT.md").read_text()
    headings = re.findall(r"^## (.+)$", md, re.M)
    assert headings[0] == "Summary"
    assert headings.index("Your experiments and sweeps") < headings.index("Claims")  # exp1 is tested
    sweep = md.split("### Sweep mine")[1].split("\n## ")[0]
    for fig in ("sweep_mine", "sweep_mine_heatmap"):
        assert f"![{fig}](figures/{fig}.png)" in sweep and (report / "figures" / f"{fig}.png").exists()
    table = pd.read_csv(report / "tables" / "sweep_mine.csv")
    assert sorted(set(table["F"])) == [0.3, 0.7] and sorted(set(table["plant.drift"])) == [0.0, 0.2]
    assert {"mean", "std", "median", "IQR", "u violations (runs)"} <= set(table.columns)
    g = table[(table["variant"] == "rand/1/bin") & (table["F"] == 0.3) & (table["plant.drift"] == 0.2)].iloc[0]
    runs = pd.read_csv(root / "results" / "mine__F=0.3__plant.drift=0.2" / "runs.csv")
    e = runs[runs["variant"] == "rand/1/bin"]["mean_abs_error"]
    assert g["std"] == pytest.approx(e.std(ddof=1)) and g["median"] == pytest.approx(e.median())
    tests = pd.read_csv(report / "tables" / "sweep_mine_tests.csv")
    assert set(tests["stratum"]) == {"rand/1/bin", "current-to-rand/1"} and set(tests["groups"]) == {4}
    assert "Friedman" in sweep and "rank tests: 3 run(s) per group" in sweep  # the test, and why that one
    tex = (report / "tables" / "sweep_mine_median_iqr.tex").read_text()
    assert "\\mathbf{" in tex and "signed-rank" in tex
    assert "| sweep_mine_baselines" not in md and (report / "tables" / "sweep_mine_baselines.csv").exists()


def test_no_paper_rows_for_the_user_config(built):
    tables = built[0] / "results" / "report" / "tables"
    papers = sorted(p.stem for p in tables.glob("table*.csv"))
    assert papers == ["table2_exp1"]  # exp1 alone: no Tables 3-8 made of paper values only
    t2 = pd.read_csv(tables / "table2_exp1.csv")
    assert set(t2.loc[t2["runs"] > 0, "variant"]) == {"current-to-rand/1", "oracle", "nominal"}
    for p in tables.glob("*.csv"):
        if p.stem.startswith(("table", "pvalue", "claims")):
            assert "mine" not in p.read_text(), p.name
    assert not (tables / "pvalue_check.csv").exists()  # no Wilcoxon table, so no re-check of the paper's p


def test_index_html_shows_the_same(built):
    html = (built[0] / "results" / "report" / "index.html").read_text()
    first = re.search(r"<section id=\"([^\"]+)\">", html).group(1)
    assert first == "summary"
    sweep = html.split('id="sweep-mine"')[1].split("</section>")[0]
    assert sweep.count('<img src="data:image/png;base64,') == 2
    for t in ("sweep_mine", "sweep_mine_tests", "sweep_mine_median_iqr"):
        assert f'id="table-{t}"' in sweep


def test_compare_marks_the_one_sample_rows_and_writes_no_empty_table(built):
    root, out, _ = built
    md = (root / "cmp" / "COMPARE.md").read_text()
    assert "nominal (deterministic): one-sample signed-rank" in md
    pw = pd.read_csv(root / "cmp" / "tables" / "compare_pairwise.csv")
    base = pw[(pw["first"] == "current-to-rand/1") & pw["second"].isin(["oracle", "nominal"])]
    assert len(base) == 2 and set(base["family"]) == {"baseline"} and set(base["test"]) == {"one-sample signed-rank"}
    for block in re.findall(r"\| [^\n]+\|\n\|[-|]+\|\n((?:\|[^\n]*\|\n?)*)", md):
        assert block.strip() and not re.fullmatch(r"[| \n]*", block)  # every table has rows
    assert "nominal*" in out["compare"].stdout and "±" in out["compare"].stdout
    # a sweep's name picks all its points, and --by follows: the points compared per variant
    assert "--by chosen: mine is a sweep of 4 points" in out["compare_sweep"].stdout


def test_plot_draws_a_sweep_by_its_name(built):
    root, out, _ = built
    assert (root / "plots" / "mine_error_band.png").exists() and "mine_error_band.png" in out["plot_sweep"].stdout
    assert any(p.name.endswith("_front_t1.5.png") for p in (root / "plots").iterdir())


def test_no_title_overlaps_in_any_figure(built):
    _, _, drawn = built
    names = set(drawn)
    for stem in ("sweep_mine", "sweep_mine_heatmap", "fig3_velocity", "fig4_control", "boxplots_mean_abs_error",
                 "parameters_best_run", "fig2_pareto_exp1", "mine_error_band", "exp1_error_band"):
        assert f"{stem}.png" in names, stem
    assert any(n.startswith("cd_") for n in names) and any("_front_t1.5" in n for n in names)
    assert {n: b for n, b in drawn.items() if b} == {}
