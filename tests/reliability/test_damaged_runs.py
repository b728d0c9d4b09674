"""A damaged run file is never "finished" (issue 13, defect 4): a json cut to 50 bytes, an empty
json, a json of another run, a cut or missing npz, a FIFO in place of either are recomputed with
a warning naming the run,
and the batch ends equal to an uninterrupted one; `stats` on a cut or mis-headed runs.csv warns
and reads the json files."""
from __future__ import annotations

import os
import re

import pytest

from typer.testing import CliRunner

from motorde_cli.main import app
from tests.helpers import read_runs, result_columns, small_raw, write_config

runner = CliRunner()

RAW = small_raw("dmg", seeds=5, G_max=3, oracle=False)


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    from motorde.runner.runner import run_experiment

    out = tmp_path_factory.mktemp("dmg")
    run_experiment(RAW, out=str(out))
    cfg = write_config(out / "dmg.yaml", RAW)
    return cfg, out / "dmg", result_columns(read_runs(out / "dmg" / "runs.csv"))


def _damage(runs, how: str) -> str:
    first = sorted(runs.glob("*.json"))[0]
    npz = first.with_suffix(".npz")
    if how == "json-50-bytes":
        first.write_bytes(first.read_bytes()[:50])
    elif how == "json-empty":
        first.write_bytes(b"")
    elif how == "json-of-another-run":
        first.write_bytes(sorted(runs.glob("*.json"))[1].read_bytes())
    elif how == "npz-cut":
        npz.write_bytes(npz.read_bytes()[: npz.stat().st_size // 2])
    elif how == "npz-missing":
        npz.unlink()
    elif how == "npz-bit-flip":
        data = bytearray(npz.read_bytes())
        data[len(data) // 3] ^= 0xFF
        npz.write_bytes(bytes(data))
    elif how in ("json-fifo", "npz-fifo"):  # checking a run must never open it (a FIFO used to block run)
        target = first if how == "json-fifo" else npz
        target.unlink()
        os.mkfifo(target)
    return first.stem


@pytest.mark.parametrize("how", ["json-50-bytes", "json-empty", "json-of-another-run", "npz-cut", "npz-missing",
                                 "npz-bit-flip", "json-fifo", "npz-fifo"])
def test_damaged_run_is_recomputed_with_a_warning(finished, how):
    cfg, exp, want = finished
    run_id = _damage(exp / "runs", how)
    res = runner.invoke(app, ["run", str(cfg), "--out", str(exp.parent), "--quiet"])
    assert res.exit_code == 0 and res.exception is None, res.output
    assert re.search(rf"warning: damaged run \S*{re.escape(run_id)}: .*; recomputed", res.output), res.output
    assert "1 run(s) executed, 4 finished run(s) skipped, 5 row(s)" in res.output, res.output
    assert result_columns(read_runs(exp / "runs.csv")).equals(want)


@pytest.mark.parametrize("how", ["cut-mid-row", "wrong-header"])
def test_stats_warns_and_reads_the_json_files(finished, tmp_path, how):
    _, exp, _ = finished
    csv = exp / "runs.csv"
    text = csv.read_text()
    saved = text
    try:
        if how == "cut-mid-row":
            first_row_end = text.index("\n", text.index("\n") + 1)
            csv.write_text(text[: first_row_end + 40])  # the header, one row and 40 bytes of the next
        else:
            csv.write_text(text.replace("run_key", "key", 1))
        res = runner.invoke(app, ["stats", str(exp.parent), "--out", str(tmp_path / "report"), "--no-figures",
                                  "--quiet", "--n-boot", "100"])
        assert res.exit_code == 0 and res.exception is None, res.output
        assert "reading runs/*.json instead" in res.output, res.output
        assert "5 run(s) read from runs/*.json" in res.output, res.output
    finally:
        csv.write_text(saved)
