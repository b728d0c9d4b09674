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


def test_a_newline_in_a_variant_name_never_splits_a_table_row(tmp_path):
    """COMPARE.md (like REPORT.md) escapes names for Markdown and HTML, newlines included."""
    import re

    import numpy as np
    import pandas as pd

    d = tmp_path / "r" / "mine"
    d.mkdir(parents=True)
    names = ["plain", "two\nlines | and a pipe", "<script>alert(1)</script>"]
    pd.DataFrame([{"experiment": "mine", "algorithm": "mde", "variant": v, "seed": s,
                   "mean_abs_error": 0.1 + 0.01 * i + 0.001 * s} for i, v in enumerate(names)
                  for s in range(6)]).to_csv(d / "runs.csv", index=False)
    out = tmp_path / "cmp"
    res = CliRunner().invoke(app, ["compare", str(tmp_path / "r"), "--by", "variant", "--n-boot", "100",
                                   "--out", str(out), "--no-figures"])
    assert res.exit_code == 0, res.output
    md = (out / "COMPARE.md").read_text()
    assert not re.search(r"(?<!\\)<script", md) and "two\nlines" not in md  # escaped: \<script>
    for block in re.findall(r"((?:^\|.*\n)+)", md, flags=re.M):  # every table: one cell count
        rows = block.splitlines()
        assert len({len(re.split(r"(?<!\\)\|", r)) for r in rows}) == 1, block
    summary = next(b for b in re.findall(r"((?:^\|.*\n)+)", md, flags=re.M) if "mean" in b.splitlines()[0])
    assert len(summary.splitlines()) == 2 + len(names), summary
    assert np.isfinite(pd.read_csv(out / "tables" / "compare_summary.csv")["mean"]).all()


def test_a_bootstrap_count_out_of_range_is_one_line(tmp_path):
    res = CliRunner().invoke(app, ["compare", str(RESULTS), "--n-boot", "1000000000"])  # used to raise MemoryError
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert res.exit_code == 2 and len(lines) == 1 and "--n-boot: 1000000000 is not valid" in lines[0], res.output
