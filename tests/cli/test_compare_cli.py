"""`motorde compare` writes its tables and figures under --out, and rejects bad input with exit 2."""
from pathlib import Path

from typer.testing import CliRunner

from motorde_cli.main import app

RESULTS = Path(__file__).resolve().parents[2] / "results"


def test_writes_tables_figures_and_a_summary(tmp_path):
    out = tmp_path / "cmp"
    res = CliRunner().invoke(app, ["compare", str(RESULTS), "--experiment", "exp1", "--by", "variant",
                                   "--n-boot", "100", "--out", str(out)])
    assert res.exit_code == 0, res.output
    for stem in ("compare_summary", "compare_pairwise", "compare_friedman", "compare_posthoc"):
        for ext in ("csv", "md", "tex"):
            assert (out / "tables" / f"{stem}.{ext}").stat().st_size > 0
    assert (out / "figures" / "cd_exp1.png").exists() and (out / "figures" / "cd_exp1.pdf").exists()
    assert "cd_exp1.png" in (out / "COMPARE.md").read_text()
    assert "Friedman over 30 seeds" in res.stdout and "left out of Friedman: oracle" in res.stdout


def test_bad_metric_and_bad_by_exit_2(tmp_path):
    for args, text in ((["--metric", "nope"], "--metric: 'nope'"), (["--by", "seed"], "--by: 'seed'"),
                       (["--experiment", "exp9"], "--experiment: 'exp9'")):
        res = CliRunner().invoke(app, ["compare", str(RESULTS), *args, "--out", str(tmp_path / "x")])
        assert res.exit_code == 2 and text in res.output, res.output
        assert not (tmp_path / "x").exists()
