"""Rebuilding runs.csv never drops a finished run that has no per-run files (a committed results
folder, or a deleted ``runs/``): a partial batch keeps those rows unchanged, a run computed again
replaces its row, and rows of another config are not adopted."""
from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from typer.testing import CliRunner

from motorde_cli.main import app
from tests.helpers import read_runs, result_columns, run_cli, small_raw, write_config


ROOT = Path(__file__).resolve().parents[2]


def _lines(path) -> list[str]:
    return path.read_text().splitlines()


def test_partial_batch_keeps_rows_without_run_files(tmp_path):
    cfg = write_config(tmp_path / "c.yaml", small_raw("keep", seeds=3))
    out = tmp_path / "results"
    assert run_cli("run", cfg, "--out", out, "--quiet").returncode == 0
    csv = out / "keep" / "runs.csv"
    before = shutil.copy(csv, tmp_path / "before.csv")
    full = _lines(csv)
    assert len(full) == 1 + 3 + 1  # header, 3 mde seeds, the oracle
    shutil.rmtree(out / "keep" / "runs")  # what a fresh clone of a committed results/ looks like

    p = run_cli("run", cfg, "--out", out, "--seeds", "1", "--quiet")
    assert p.returncode == 0, p.stderr
    after = _lines(csv)
    assert len(after) == len(full)
    # the rows of seeds 1 and 2 were not recomputed: they are kept byte for byte
    kept = [ln for ln in full if ",mde," in ln and not ln.split(",")[3] == "0"]
    assert len(kept) == 2 and all(ln in after for ln in kept)
    # the recomputed runs (seed 0, the oracle) give the same results as before
    assert result_columns(read_runs(csv)).equals(result_columns(read_runs(before)))


def test_rows_of_another_config_stay_keyed_by_their_config_hash(tmp_path):
    out = tmp_path / "results"
    first = write_config(tmp_path / "a.yaml", small_raw("same", seeds=2))
    assert CliRunner().invoke(app, ["run", str(first), "--out", str(out), "--quiet"]).exit_code == 0
    before = _lines(out / "same" / "runs.csv")
    shutil.rmtree(out / "same" / "runs")
    # same experiment name, another setting: its run keys differ, so the old rows are not its runs,
    # but they are stored nowhere else: they stay, after the current config's, under their own hash
    other = write_config(tmp_path / "b.yaml", small_raw("same", seeds=1, t_final=0.2))
    p = CliRunner().invoke(app, ["run", str(other), "--out", str(out), "--quiet"])
    assert p.exit_code == 0 and "2 run(s) executed" in p.stderr, p.output
    assert "2 row(s) in" in p.stderr and "(and 3 row(s) of other configs, kept)" in p.stderr, p.stderr
    after = _lines(out / "same" / "runs.csv")
    assert after[1 + 2:] == before[1:]  # the old rows, byte for byte and in their order
    df = read_runs(out / "same" / "runs.csv")
    assert df["config_hash"].nunique() == 2 and list(df["config_hash"]) == sorted(df["config_hash"], key=list(
        dict.fromkeys(df["config_hash"])).index)  # grouped by config hash, the current config first
    # not adopted: the current config's runs were computed, and a re-run of the first config
    # recomputes its own (there are no run files for its rows), keeping the second config's rows
    p = CliRunner().invoke(app, ["run", str(first), "--out", str(out), "--quiet"])
    assert p.exit_code == 0 and "3 run(s) executed" in p.stderr and "(and 2 row(s)" in p.stderr, p.stderr
    assert len(read_runs(out / "same" / "runs.csv")) == 5


def test_text_columns_are_kept_as_written(tmp_path):
    """A kept row is written back as it was read: a platform hash that reads as a number
    (123e45678901) or a version such as 1.10 is text, not a float."""
    import pandas as pd

    from motorde.runner.runner import run_experiment

    out = tmp_path / "results"
    run_experiment(small_raw("txt", seeds=1, G_max=2, oracle=False), out=str(out))
    csv = out / "txt" / "runs.csv"
    shutil.rmtree(out / "txt" / "runs")
    df = pd.read_csv(csv, dtype=str, keep_default_na=False)
    df["platform"], df["numpy_version"], df["config_hash"] = "123e45678901", "1.10", "0012345678901234"
    df.to_csv(csv, index=False)
    before = _lines(csv)
    run_experiment(small_raw("txt", seeds=1, G_max=2, oracle=False, t_final=0.2), out=str(out))
    assert _lines(csv)[2:] == before[1:]


def _committed_exp1(tmp_path):
    """A copy of the committed results/exp1/runs.csv, as a fresh clone has it (no runs/)."""
    out = tmp_path / "results"
    (out / "exp1").mkdir(parents=True)
    shutil.copy(ROOT / "results" / "exp1" / "runs.csv", out / "exp1" / "runs.csv")
    return out, _lines(out / "exp1" / "runs.csv")


@pytest.mark.parametrize("override", [{"sets": ["optimiser.survival=j1"]}, {"readings": ["survival-j1"]}])
def test_set_and_reading_keep_every_committed_row(tmp_path, override):
    """The README's --set and --reading examples without --out used to shrink the committed
    results/exp1/runs.csv (272 rows) to the rows of the overridden config."""
    from motorde.runner.runner import run_experiment

    out, committed = _committed_exp1(tmp_path)
    rep = run_experiment(ROOT / "configs" / "exp1.yaml", out=str(out), variants=["oracle"], **override)
    assert rep.executed == 1 and len(rep.frame) == 1 and rep.other_rows == len(committed) - 1
    after = _lines(out / "exp1" / "runs.csv")
    assert after[0].split(",")[:4] == committed[0].split(",")[:4]
    # every committed row, each value as written, after the new one; the columns a newer store
    # adds (the platform fingerprint, when the committed file predates it) are empty for them
    import io

    import pandas as pd

    text = lambda lines: pd.read_csv(io.StringIO("\n".join(lines) + "\n"), dtype=str, keep_default_na=False)  # noqa: E731
    old, kept = text(committed), text(after).iloc[1:].reset_index(drop=True)
    assert kept[list(old.columns)].equals(old)
    assert (kept.drop(columns=list(old.columns)) == "").all().all()
    if after[0] == committed[0]:
        assert after[2:] == committed[1:]  # same columns: byte for byte


def test_a_last_row_without_its_newline_is_kept(tmp_path):
    out, committed = _committed_exp1(tmp_path)
    csv = out / "exp1" / "runs.csv"
    csv.write_text(csv.read_text()[:-1])  # the final newline lost, the last row whole
    from motorde.runner.config import resolve_config
    from motorde.runner.overrides import load_with_base
    from motorde.runner.store import write_runs_csv

    cfg = resolve_config({**load_with_base(ROOT / "configs" / "exp1.yaml"), "out": str(out)})
    assert len(write_runs_csv(cfg, out / "exp1")) == len(committed) - 1
    assert _lines(csv) == committed  # the last row was whole: nothing to keep beside
    assert not list((out / "exp1").glob("runs-unparsed-*"))


@pytest.mark.parametrize("damage, rows", [("no-run-key-column", 1), ("ragged-row", 2), ("cut-mid-row", 3)])
def test_a_runs_csv_that_cannot_be_read_whole_is_kept_beside(tmp_path, damage, rows):
    """Its readable rows stay in the new runs.csv (with the run just computed), the file itself
    beside it as it was, and the batch says so in a warning."""
    from motorde.runner.runner import run_experiment

    raw = small_raw("keep", seeds=2)
    out = tmp_path / "results"
    run_experiment(raw, out=str(out))
    csv = out / "keep" / "runs.csv"
    shutil.rmtree(out / "keep" / "runs")
    lines = _lines(csv)  # header, mde seeds 0 and 1, the oracle
    if damage == "no-run-key-column":
        i = lines[0].split(",").index("run_key")
        lines = [",".join(f for j, f in enumerate(ln.split(",")) if j != i) for ln in lines]
    elif damage == "ragged-row":
        lines[2] += ",extra"
    else:
        lines[-1] = lines[-1][:40]
    bad = "\n".join(lines) + ("" if damage == "cut-mid-row" else "\n")
    csv.write_text(bad)
    rep = run_experiment(raw, out=str(out), seeds=1, variants=["oracle"])
    kept = sorted((out / "keep").glob("runs-unparsed-*.csv"))
    assert len(kept) == 1 and kept[0].read_text() == bad
    assert len(rep.warnings) == 1 and kept[0].name in rep.warnings[0], rep.warnings
    assert len(read_runs(csv)) == rows
    # the next rebuild reads a whole file: nothing more is kept
    assert not run_experiment(raw, out=str(out), seeds=1, variants=["oracle"]).warnings
    assert sorted((out / "keep").glob("runs-unparsed-*.csv")) == kept


# --- the property: no sequence of commands decreases the stored run keys -------------------------

def _stored_keys(results) -> tuple[set[str], set[str]]:
    """(run keys of the runs.csv files, run keys of the run json files) under ``results``."""
    import json

    in_csv, in_json = set(), set()
    for exp in results.iterdir():
        if (exp / "runs.csv").is_file():
            in_csv |= set(read_runs(exp / "runs.csv")["run_key"].astype(str))
        for j in sorted((exp / "runs").glob("*.json")) if (exp / "runs").is_dir() else []:
            in_json.add(json.loads(j.read_text())["run_key"])
    return in_csv, in_json


def _operations():
    from hypothesis import strategies as st

    runs = st.sampled_from([
        ("run", {}), ("run", {"seeds": 1}), ("run", {"sets": ["optimiser.CR=0.5"]}),
        ("run", {"readings": ["OVERLAY"]}), ("run", {"variants": ["oracle"], "sets": ["plant.t_final=0.2"]}),
        ("run", {"readings": ["OVERLAY"], "sets": ["optimiser.CR=0.5"], "seeds": 1})])
    others = st.sampled_from([("stats", {}), ("doctor --fix", {}), ("fresh clone", {})])
    return st.lists(st.one_of(runs, others), min_size=2, max_size=5)


def test_no_sequence_of_commands_decreases_the_stored_run_keys():
    """Any sequence of `run` (with and without --set and --reading), `stats` and `doctor --fix`
    on one results folder, with fresh clones between them (runs/ removed, runs.csv kept), never
    decreases the set of stored run keys (runs.csv rows and run files), and after each command
    runs.csv holds every one of them."""
    import tempfile

    from hypothesis import HealthCheck, given, settings

    from motorde.analysis.report import build_report
    from motorde.core.errors import UserError
    from motorde.runner.doctor import doctor
    from motorde.runner.runner import run_experiment

    with tempfile.TemporaryDirectory(prefix="motorde-keys-") as d:
        overlay = Path(d) / "j1.yaml"
        overlay.write_text("reading: {name: j1, family: dc_motor, about: survival j1}\noptimiser: {survival: j1}\n")
        raw = small_raw("prop", seeds=2, G_max=2)

        @settings(max_examples=6, deadline=None, database=None, suppress_health_check=list(HealthCheck))
        @given(_operations())
        def check(ops):
            with tempfile.TemporaryDirectory(dir=d) as out:
                results = Path(out) / "results"
                stored: set[str] = set()
                for op, kw in ops:
                    if op == "run":
                        kw = {k: [str(overlay) if r == "OVERLAY" else r for r in v] if k == "readings" else v
                              for k, v in kw.items()}
                        run_experiment(raw, out=str(results), **kw)
                    elif not results.is_dir():
                        continue
                    elif op == "stats":
                        try:
                            build_report(results, figures=False, n_boot=100)
                        except UserError:  # a smaller report is refused: nothing changes
                            pass
                    elif op == "doctor --fix":
                        doctor(results, fix=True)
                    else:
                        for runs in results.glob("*/runs"):
                            shutil.rmtree(runs)
                    in_csv, in_json = _stored_keys(results)
                    assert stored <= in_csv | in_json, (op, kw, stored - in_csv - in_json)
                    # and runs.csv, the file that is committed, holds every one of them
                    stored |= in_json
                    assert stored <= in_csv, (op, kw, stored - in_csv)
                    stored = in_csv

        check()
