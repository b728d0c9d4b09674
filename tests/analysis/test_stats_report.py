"""`motorde stats` end to end: a small real run, and synthetic partial / faulty results."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import matplotlib.image as mpimg
import numpy as np
import pandas as pd
import pytest
import yaml

from motorde.analysis import figures, report
from motorde.analysis.published import PERFORMANCE_TABLES, WILCOXON_TABLES
from motorde.analysis.results import load_results

ROOT = Path(__file__).resolve().parents[2]
VARIANTS = ["rand/1/bin", "best/1/bin", "rand/1/exp", "best/1/exp", "current-to-best/1/bin",
            "current-to-rand/1/bin", "current-to-best/1", "current-to-rand/1", "rand/2/dir"]
# the small real run holds exp1-exp3: Table 5 (exp4) and Table 8 (exp1 vs exp4) are left out
TABLE_NAMES = (["data_quality", "pvalue_check", "claims", "fidelity"] + [f"{t}_{e}" for t, e in
               zip(PERFORMANCE_TABLES, ("exp1", "exp2", "exp3"))] + [f"{t}_wilcoxon" for t in WILCOXON_TABLES[:2]])


@pytest.fixture(autouse=True)
def _stand_for_the_paper(monkeypatch):
    """The small and synthetic exp1-exp4 here stand for the paper's experiments: the report compares
    them with the paper although their settings are not the shipped ones (that check has its own
    tests, test_paper_match.py)."""
    from motorde.analysis.results import Experiment

    monkeypatch.setattr(Experiment, "paper_match", lambda self: (self.name in ("exp1", "exp2", "exp3", "exp4"), ""))


# --- a synthetic runs.csv generator (no simulation) ---------------------------------------------

def write_synthetic(results: Path, experiment: str, runs: list[dict], seeds: int, algorithms: list[dict]) -> Path:
    """``<results>/<experiment>/runs.csv`` + resolved_config.yaml from explicit per-run values."""
    d = results / experiment
    d.mkdir(parents=True, exist_ok=True)
    rows = []
    for r in runs:
        e = r["mean_abs_error"]
        rows.append({"experiment": experiment, "algorithm": r.get("algorithm", "mde"), "variant": r["variant"],
                     "seed": r["seed"], "mean_abs_error": e, "max_abs_error": 3 * e, "std_abs_error": 0.5 * e,
                     "n_error_samples": 581, "mean_nds": r.get("mean_nds", 4.0), "u_min": 5.0, "u_max": 30.0,
                     "u_violations": r.get("u_violations", 0), "infeasible_choices": 0,
                     "diverged": bool(np.isinf(e)), "n_evaluations": 1000, "wall_seconds": 1.0,
                     "motorde_version": "0.1.0", "git_commit": "synthetic", "config_hash": "x", "run_key": "k" * 64})
    pd.DataFrame(rows).to_csv(d / "runs.csv", index=False)
    cfg = {"experiment": experiment, "family": "dc_motor", "seeds": seeds, "algorithms": algorithms,
           "controller": {"u_min": 0.0, "u_max": 36.0, "w_ref": 52.35}, "plant": {"noise_std": [0, 0, 0]}}
    (d / "resolved_config.yaml").write_text(yaml.safe_dump(cfg))
    return d


def mde_algorithms(variants=VARIANTS) -> list[dict]:
    return [{"name": "mde", "variants": [{"name": v} for v in variants]}]


def synthetic_results(tmp: Path, n: int = 30, shift: float = 0.1, rng_seed: int = 0) -> Path:
    """exp2 worse than exp1 in every seed by shift + 0.001 seed (distinct differences, no ties)."""
    rng = np.random.default_rng(rng_seed)
    base = {v: rng.uniform(0.1, 0.3, n) for v in VARIANTS}
    for exp, add in (("exp1", 0.0), ("exp2", shift)):
        runs = [{"variant": v, "seed": s, "mean_abs_error": float(base[v][s] + (add + 0.001 * s if add else 0.0))}
                for v in VARIANTS for s in range(n)]
        write_synthetic(tmp, exp, runs, n, mde_algorithms())
    return tmp


def table(res: report.ReportResult, name: str) -> pd.DataFrame:
    return next(t.frame for t in res.tables if t.name == name)


# --- synthetic: statistics without simulation ---------------------------------------------------

def test_all_pairs_better_gives_r_plus_465_and_exact_p(tmp_path):
    res = report.build_report(synthetic_results(tmp_path / "r"), figures=False, n_boot=200)
    row = table(res, "table6_wilcoxon").iloc[0]
    assert (row["R+"], row["R-"], row["p"]) == (465, 0, pytest.approx(2 / 2 ** 30))


def test_claim_c1_reproduced_when_every_variant_is_better(tmp_path):
    res = report.build_report(synthetic_results(tmp_path / "r"), figures=False, n_boot=200)
    assert next(c for c in res.claims if c["claim"] == "C1")["verdict"] == "reproduced"


def test_missing_exp4_leaves_c3_not_tested(tmp_path):
    res = report.build_report(synthetic_results(tmp_path / "r"), figures=False, n_boot=200)
    assert next(c for c in res.claims if c["claim"] == "C3")["verdict"] == "not tested: missing exp4 (nsga2)"


def test_missing_seed_is_named_in_data_quality(tmp_path):
    r = synthetic_results(tmp_path / "r")
    df = pd.read_csv(r / "exp2" / "runs.csv")
    df[~((df["variant"] == "rand/1/bin") & (df["seed"] == 7))].to_csv(r / "exp2" / "runs.csv", index=False)
    res = report.build_report(r, figures=False, n_boot=200)
    dq = table(res, "data_quality")
    assert dq[(dq["experiment"] == "exp2") & (dq["variant"] == "rand/1/bin")]["missing seeds"].item() == "7"


def test_missing_seed_reduces_the_pairs_of_that_test(tmp_path):
    r = synthetic_results(tmp_path / "r")
    df = pd.read_csv(r / "exp2" / "runs.csv")
    df[~((df["variant"] == "rand/1/bin") & (df["seed"] == 7))].to_csv(r / "exp2" / "runs.csv", index=False)
    res = report.build_report(r, figures=False, n_boot=200)
    row = table(res, "table6_wilcoxon").iloc[0]
    assert (row["pairs"], row["unpaired / missing"]) == (29, "7")


def test_diverged_runs_are_counted_and_make_worst_inf(tmp_path):
    r = synthetic_results(tmp_path / "r")
    df = pd.read_csv(r / "exp1" / "runs.csv")
    hit = (df["variant"] == "rand/2/dir") & df["seed"].isin([0, 5])
    df.loc[hit, "mean_abs_error"] = np.inf
    df.loc[hit, "diverged"] = True
    df.to_csv(r / "exp1" / "runs.csv", index=False)
    res = report.build_report(r, figures=False, n_boot=200)
    t2 = table(res, "table2_exp1").set_index("variant")
    assert (t2.loc["rand/2/dir", "diverged"], t2.loc["rand/2/dir", "worst"]) == (2, np.inf)


def test_nan_rows_are_counted_as_faulty(tmp_path):
    r = synthetic_results(tmp_path / "r")
    df = pd.read_csv(r / "exp1" / "runs.csv")
    df.loc[(df["variant"] == "best/1/bin") & (df["seed"] == 3), "mean_abs_error"] = np.nan
    df.to_csv(r / "exp1" / "runs.csv", index=False)
    res = report.build_report(r, figures=False, n_boot=200)
    dq = table(res, "data_quality")
    assert dq[(dq["experiment"] == "exp1") & (dq["variant"] == "best/1/bin")]["faulty (NaN)"].item() == 1


def test_runs_csv_without_required_column_is_skipped_with_a_warning(tmp_path):
    r = synthetic_results(tmp_path / "r")
    pd.read_csv(r / "exp2" / "runs.csv").drop(columns=["mean_abs_error"]).to_csv(r / "exp2" / "runs.csv", index=False)
    res = report.build_report(r, figures=False, n_boot=200)
    assert any("exp2" in w and "mean_abs_error" in w for w in res.warnings)


def test_a_failing_cvt_report_is_not_hidden(tmp_path, monkeypatch):
    """A bug in the CVT report is an error of `motorde stats`, not a warning that hides it."""
    r = synthetic_results(tmp_path / "r")
    write_synthetic(r, "cvt_mde", [{"variant": "mde", "seed": 0, "mean_abs_error": 1.0}], 1, mde_algorithms(["mde"]))

    def boom(results_dir, out_dir, **kw):
        raise RuntimeError("broken")
    monkeypatch.setattr(report, "write_cvt_report", boom)
    with pytest.raises(RuntimeError, match="broken"):
        report.build_report(r, figures=False, n_boot=200)


def test_cvt_claims_are_appended_to_the_claims(tmp_path, monkeypatch):
    r = synthetic_results(tmp_path / "r")
    write_synthetic(r, "cvt_mde", [{"variant": "mde", "seed": 0, "mean_abs_error": 1.0}], 1, mde_algorithms(["mde"]))
    monkeypatch.setattr(report, "write_cvt_report", lambda results_dir, out_dir, **kw: [
        {"claim": "CVT1", "statement": "s", "verdict": "reproduced", "evidence": "e"}])
    res = report.build_report(r, figures=False, n_boot=200)
    assert "CVT1" in pd.read_csv(res.out_dir / "claims.csv")["claim"].tolist()


def test_cli_missing_results_dir_exits_2_with_one_line(tmp_path):
    p = subprocess.run([sys.executable, "-m", "motorde_cli.main", "stats", str(tmp_path / "nope")],
                       capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert (p.returncode, len(p.stderr.strip().splitlines())) == (2, 1)


def test_cli_empty_results_dir_exits_2(tmp_path):
    p = subprocess.run([sys.executable, "-m", "motorde_cli.main", "stats", str(tmp_path)],
                       capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert p.returncode == 2


# --- a small real run ---------------------------------------------------------------------------

@pytest.fixture(scope="module")
def real(tmp_path_factory):
    from motorde.runner.runner import run_experiment

    root = tmp_path_factory.mktemp("stats")
    results = root / "results"
    for exp in ("exp1", "exp2", "exp3"):
        cfg = yaml.safe_load((ROOT / "configs" / f"{exp}.yaml").read_text())
        cfg["plant"]["t_final"] = 0.3
        cfg.setdefault("metrics", {})["t_start"] = 0.1
        run_experiment(cfg, out=str(results), seeds=2, variants=["current-to-rand/1", "rand/2/dir"], jobs=1,
                       backend="sequential")
    with pytest.MonkeyPatch.context() as mp:
        from motorde.analysis.results import Experiment

        mp.setattr(Experiment, "paper_match", lambda self: (True, ""))  # as _stand_for_the_paper
        res = report.build_report(results, root / "report", n_boot=300)
    return res, load_results(results)


def test_tables_of_absent_experiments_are_not_written(real):
    tables = real[0].out_dir / "tables"
    assert not (tables / "table5_exp4.csv").exists() and not (tables / "table8_wilcoxon.csv").exists()
    assert "exp4" in (real[0].out_dir / "REPORT.md").read_text().split("## Data quality")[-1]  # named as absent


@pytest.mark.parametrize("name", TABLE_NAMES)
@pytest.mark.parametrize("ext", ["csv", "md", "tex"])
def test_every_table_is_written_in_every_format(real, name, ext):
    path = real[0].out_dir / "tables" / f"{name}.{ext}"
    assert path.exists() and path.stat().st_size > 0


def test_tex_tables_contain_a_tabular(real):
    assert r"\begin{tabular}" in (real[0].out_dir / "tables" / "table2_exp1.tex").read_text()


def test_real_run_wilcoxon_uses_the_two_paired_seeds(real):
    t6 = table(real[0], "table6_wilcoxon")
    assert sorted(t6[t6["pairs"] > 0]["pairs"].unique().tolist()) == [2]


def test_png_figures_are_non_blank_images(real):
    pngs = [p for p in real[0].figures if p.suffix == ".png"]
    assert pngs and all(mpimg.imread(p)[..., :3].std() > 0 for p in pngs)


def test_pdf_figures_are_pdfs(real):
    pdfs = [p for p in real[0].figures if p.suffix == ".pdf"]
    assert pdfs and all(p.read_bytes()[:4] == b"%PDF" for p in pdfs)


def test_rerunning_stats_rewrites_identical_files(real, tmp_path):
    # same runs -> byte-identical report (PDFs carry no creation date), so a committed report
    # changes only when the results do
    first = real[0]
    again = report.build_report(first.out_dir.parent / "results", tmp_path / "again", n_boot=300)
    files = sorted(p.relative_to(first.out_dir) for p in first.out_dir.rglob("*") if p.is_file() and p.name != "REPORT.md")
    assert files
    for rel in files:
        assert (again.out_dir / rel).read_bytes() == (first.out_dir / rel).read_bytes(), rel


def test_expected_figures_exist(real):
    stems = {p.stem for p in real[0].figures}
    assert {"fig2_pareto_exp1", "fig3_velocity", "fig4_control", "boxplots_mean_abs_error",
            "parameters_best_run"} <= stems


@pytest.mark.parametrize("maker", ["pareto", "velocity", "control", "boxplots", "parameters"])
def test_figure_axes_are_labelled(real, maker):
    exps = real[1]
    sel = figures.best_runs(exps)
    fig = {"pareto": lambda: figures.make_pareto(exps["exp1"]), "velocity": lambda: figures.make_velocity(sel),
           "control": lambda: figures.make_control(sel), "boxplots": lambda: figures.make_boxplots(exps),
           "parameters": lambda: figures.make_parameters(sel)}[maker]()
    axes = fig.get_axes()
    try:
        assert axes and all(ax.get_xlabel() and ax.get_ylabel() for ax in axes)
    finally:
        figures.plt.close(fig)


def test_claims_csv_lists_c1_to_c6(real):
    assert pd.read_csv(real[0].out_dir / "claims.csv")["claim"].tolist() == [f"C{i}" for i in range(1, 7)]


def test_claim_verdicts_are_from_the_allowed_set(real):
    allowed = {"reproduced", "partly reproduced", "not reproduced", "reversed"}
    for v in pd.read_csv(real[0].out_dir / "claims.csv")["verdict"]:
        assert v in allowed or v.startswith("not tested: "), v


def test_report_md_embeds_claims_and_figures(real):
    text = (real[0].out_dir / "REPORT.md").read_text()
    assert "## Claims" in text and "figures/fig3_velocity.png" in text


def test_variants_not_run_are_named(real):
    dq = table(real[0], "data_quality")
    assert dq[(dq["experiment"] == "exp1") & (dq["variant"] == "best/1/bin")]["missing seeds"].item() == "not run"


# --- reports are inert: hostile names -----------------------------------------------------------

# the first three are also folder names (a folder name cannot hold a /)
HOSTILE = ["[click](javascript:alert(1))", "<img src=x onerror=alert(1)>", "<svg onload=alert(3)>",
           "<script>alert(2)</script>", "a\nb | c", "_x_ **y** `z`"]


class _Live:
    """Every live thing in an HTML document: script elements, event-handler attributes, links
    and sources whose scheme is not http(s)/relative/data:image."""

    def __init__(self, html: str):
        from html.parser import HTMLParser

        self.scripts: list[str] = []
        self.handlers: list[tuple[str, str]] = []
        self.urls: list[str] = []
        self.links: list[str] = []
        live = self

        class Parser(HTMLParser):
            in_script = False

            def handle_starttag(self, tag, attrs):
                if tag == "script":
                    self.in_script = True
                    live.scripts.append("")
                for name, value in attrs:
                    if name.lower().startswith("on"):
                        live.handlers.append((tag, name))
                    if name.lower() in ("href", "src", "action", "formaction", "xlink:href"):
                        live.urls.append((value or "").strip())
                        if tag == "a":
                            live.links.append((value or "").strip())

            def handle_endtag(self, tag):
                if tag == "script":
                    self.in_script = False

            def handle_data(self, data):
                if self.in_script:
                    live.scripts[-1] += data

        Parser(convert_charrefs=True).feed(html)

    def bad_urls(self) -> list[str]:
        import re

        return [u for u in self.urls if re.match(r"^[A-Za-z][A-Za-z0-9+.-]*:", u)
                and not u.lower().startswith(("http:", "https:", "data:image/png;base64,"))]


def test_a_report_of_hostile_names_is_inert(tmp_path):
    """Experiment folders and variant names that are Markdown links to javascript:, HTML tags,
    handlers and newlines: index.html has no script but its own sort script, no handler and no
    link other than http(s) or relative; REPORT.md rendered as a Markdown viewer that passes
    HTML through renders none either; and every table keeps its rows."""
    import re

    from markdown_it import MarkdownIt

    results = tmp_path / "results"
    for i, name in enumerate(HOSTILE[:3]):
        runs = [{"variant": v, "seed": s, "mean_abs_error": 0.1 + 0.01 * s + 0.001 * j}
                for j, v in enumerate(HOSTILE) for s in range(3)]
        write_synthetic(results, name, runs, 3, [{"name": "mde", "variants": [{"name": v} for v in HOSTILE]}])
    res = report.build_report(results, figures=False, n_boot=100)
    html = (res.out_dir / "index.html").read_text()
    live = _Live(html)
    template = (ROOT / "motorde" / "analysis" / "templates" / "report.html.j2").read_text()
    assert len(live.scripts) == 1 and live.scripts[0].strip() in template  # the sort script only
    assert live.handlers == [] and live.bad_urls() == [], (live.handlers, live.bad_urls())
    assert all(not u.lower().startswith("javascript") for u in live.links)
    md = (res.out_dir / "REPORT.md").read_text()
    rendered = _Live(MarkdownIt("commonmark", {"html": True}).enable("table").render(md))
    assert rendered.scripts == [] and rendered.handlers == [] and rendered.bad_urls() == [], \
        (rendered.scripts, rendered.handlers, rendered.bad_urls())
    # a newline or a | in a variant name never splits a row: each user table has one row per variant
    for name in HOSTILE[:3]:
        table = next(t for t in res.tables if t.name == f"user_{name}")
        text = (res.out_dir / "tables" / f"{_file(table.name)}.md").read_text()
        rows = [ln for ln in text.splitlines() if ln.startswith("| ")]
        assert len(rows) == 1 + len(HOSTILE), text
        cells = {len(re.split(r"(?<!\\)\|", ln)) for ln in rows}  # split on the | that are not escaped
        assert cells == {len(table.frame.columns) + 2}, text
    # and every file of the report stays in its folder, with a plain name
    assert all(p.resolve().is_relative_to(res.out_dir.resolve()) for p in res.out_dir.rglob("*"))


def _file(name: str) -> str:
    from motorde.core.names import file_slug

    return file_slug(name)
