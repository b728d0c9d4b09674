"""`motorde doctor RESULTS [--fix]` finds damaged and foreign run files, orphan npz, stale locks,
temp files and a runs.csv that disagrees with the json files; --fix repairs the safe ones and a
second check is clean (exit 0) but for the foreign runs, which are never touched, and the note
on their rows, which runs.csv keeps under their own config hash."""
from __future__ import annotations

import re

import pytest

from typer.testing import CliRunner

from motorde_cli.main import app
from tests.helpers import read_runs, result_columns, small_raw, write_config


def run_cli(*args):
    """In-process (a subprocess costs seconds of start-up): .returncode, .stdout, .stderr."""
    res = CliRunner().invoke(app, [str(a) for a in args])
    assert res.exception is None or isinstance(res.exception, SystemExit), repr(res.exception)
    res.returncode = res.exit_code
    return res


def test_doctor_finds_and_fixes(tmp_path):
    from motorde.runner.runner import run_experiment

    out = tmp_path / "results"
    other = small_raw("doc", seeds=1, G_max=2, oracle=False, optimiser={"CR": 0.5})
    run_experiment(other, out=str(out))  # a run of another config in the same folder
    raw = small_raw("doc", seeds=3, G_max=2, oracle=False)
    mine = run_experiment(raw, out=str(out)).frame
    want = result_columns(read_runs(out / "doc" / "runs.csv"))
    assert len(want) == 4  # the other config's row is kept, after the current config's three
    runs = out / "doc" / "runs"
    keys = set(mine["run_key"])
    foreign = [p for p in runs.glob("*.json") if not any(k[:12] in p.name for k in keys)]
    assert len(foreign) == 1
    ours = sorted(p for p in runs.glob("*.json") if p not in foreign)
    ours[0].write_bytes(ours[0].read_bytes()[:50])                      # damaged
    ours[1].unlink()                                                    # orphan npz
    (runs / "mde__x__s009__000000000000.lock").write_text("")           # stale lock
    (runs / f".{ours[2].name}.k3j.tmp").write_text("half")              # temp
    csv = out / "doc" / "runs.csv"
    csv.write_text(csv.read_text()[:-30])                               # runs.csv cut short

    res = run_cli("doctor", out)
    assert res.returncode == 1 and "Traceback" not in res.stderr, res.stderr
    kinds = re.findall(r"^([a-z-]+): ", res.stdout, flags=re.M)
    assert sorted(set(kinds)) == ["csv", "damaged", "foreign", "orphan", "platform", "stale-lock", "temp"], res.stdout
    assert "run with --fix" in res.stderr

    res = run_cli("doctor", out, "--fix")
    assert res.returncode == 0, res.stdout + res.stderr
    assert res.stdout.count("(fixed)") == 5 and "foreign" in res.stdout
    assert (out / "doc" / "damaged" / ours[0].name).exists() and foreign[0].exists()

    res = run_cli("doctor", out)
    lines = [line for line in res.stdout.splitlines() if not line.startswith(("this machine: ", "platform: "))]
    # the cut runs.csv was kept beside the rebuilt one: a note, as are the other config's rows
    assert res.returncode == 0 and [ln.split(":")[0] for ln in lines] == ["foreign", "kept-csv", "other-configs"], \
        res.stdout
    assert run_cli("run", write_config(tmp_path / "doc.yaml", raw), "--out", out, "--quiet").returncode == 0
    assert result_columns(read_runs(csv)).equals(want)


def test_doctor_on_a_missing_folder(tmp_path):
    res = run_cli("doctor", tmp_path / "nope")
    assert res.returncode == 2 and res.stderr.strip().startswith("error: results folder")


def test_doctor_on_an_over_long_name(tmp_path):
    res = run_cli("doctor", tmp_path / ("r" * 300))  # used to raise ENAMETOOLONG
    assert res.returncode == 2 and res.stderr.strip().startswith("error: results folder") and "too long" in res.stderr


def _finished(tmp_path, seeds=4):
    from motorde.runner.runner import run_experiment

    out = tmp_path / "results"
    run_experiment(small_raw("doc", seeds=seeds, G_max=2), out=str(out))
    return out, out / "doc"


def test_fix_never_drops_rows_it_cannot_key(tmp_path):
    """A runs.csv without its run_key column, and no run files (a committed folder): --fix used
    to rebuild it from nothing (5 rows -> 0). Now the file is kept beside, as it was, and said so."""
    import shutil

    out, exp = _finished(tmp_path)
    shutil.rmtree(exp / "runs")
    csv = exp / "runs.csv"
    df = read_runs(csv)
    df.drop(columns=["run_key"]).to_csv(csv, index=False)
    text = csv.read_text()
    assert len(df) == 5
    res = run_cli("doctor", out, "--fix")
    assert "header lacks column(s) run_key" in res.stdout and "Traceback" not in res.stdout + res.stderr
    kept = list(exp.glob("runs-unparsed-*.csv"))
    assert len(kept) == 1 and kept[0].read_text() == text and kept[0].name in res.stdout, res.stdout
    assert run_cli("doctor", out).stdout.count("kept-csv: ") == 1  # and it stays a note


def test_duplicated_run_keys_and_a_stale_parquet_are_found_and_fixed(tmp_path):
    import pandas as pd

    out, exp = _finished(tmp_path)
    csv = exp / "runs.csv"
    df = read_runs(csv)
    pd.concat([df, df.iloc[[1]]]).to_csv(csv, index=False)  # one run on two rows
    res = run_cli("doctor", out)
    assert res.returncode == 1 and "1 run key(s) on more than one row" in res.stdout, res.stdout
    assert "runs.parquet disagrees with runs.csv" in res.stdout, res.stdout
    assert run_cli("doctor", out, "--fix").returncode == 0
    assert read_runs(csv)["run_key"].is_unique and len(read_runs(csv)) == 5
    assert run_cli("doctor", out).returncode == 0


def test_fix_keeps_the_rows_of_other_configs(tmp_path):
    """Rows of another config that exist nowhere else (no run files) stay through --fix."""
    import shutil

    from motorde.runner.runner import run_experiment

    out, exp = _finished(tmp_path, seeds=2)
    shutil.rmtree(exp / "runs")
    theirs = set(read_runs(exp / "runs.csv")["run_key"])
    run_experiment(small_raw("doc", seeds=1, G_max=2, optimiser={"CR": 0.5}), out=str(out))
    lines = (exp / "runs.csv").read_text().splitlines(keepends=True)
    (exp / "runs.csv").write_text("".join(lines + lines[1:2]))  # a row twice: --fix rebuilds it
    res = run_cli("doctor", out, "--fix")
    assert "(fixed)" in res.stdout, res.stdout
    assert theirs <= set(read_runs(exp / "runs.csv")["run_key"])


@pytest.mark.parametrize("what", ["runs.csv", "resolved_config.yaml", "json", "npz", "lock"])
def test_a_fifo_in_place_of_a_file_does_not_block(tmp_path, what):
    """Nothing is opened before it is known to be a regular file (a FIFO there used to block)."""
    import os

    out, exp = _finished(tmp_path, seeds=1)
    j = sorted((exp / "runs").glob("*.json"))[0]
    target = {"runs.csv": exp / "runs.csv", "resolved_config.yaml": exp / "resolved_config.yaml", "json": j,
              "npz": j.with_suffix(".npz"), "lock": j.with_suffix(".lock")}[what]
    if target.exists():
        target.unlink()
    os.mkfifo(target)
    res = _in_time(lambda: run_cli("doctor", out, "--fix"))
    assert res.returncode in (0, 1) and "Traceback" not in res.stdout + res.stderr, res.stdout + res.stderr


def _in_time(call, seconds=60):
    """``call()`` in a thread; fail (instead of hanging the suite) when it has not returned in time."""
    import threading

    box = []
    t = threading.Thread(target=lambda: box.append(call()), daemon=True)
    t.start()
    t.join(seconds)
    assert box, f"still running after {seconds} s (blocked)"
    return box[0]


def test_doctor_shows_this_machine_beside_the_stored_fingerprints(tmp_path):
    from motorde.core.machine import fingerprint
    from motorde.runner.runner import run_experiment

    out = tmp_path / "results"
    run_experiment(small_raw("fp", seeds=2, G_max=2, oracle=False), out=str(out))
    csv = out / "fp" / "runs.csv"
    df = read_runs(csv)
    df.loc[1, ["platform", "cpu_isa"]] = ["0123456789ab", "x86-64-v4"]  # as if made elsewhere
    df.to_csv(csv, index=False)
    for j in (out / "fp" / "runs").glob("*.json"):  # the notes read the json rows first
        j.unlink()
        j.with_suffix(".npz").unlink()
    res = run_cli("doctor", out)
    first = res.stdout.splitlines()[0]
    assert first.startswith(f"this machine: {fingerprint()['platform']}: cpu_isa=")
    notes = [line for line in res.stdout.splitlines() if line.startswith("platform:")]
    assert len(notes) == 2
    assert any("1 run(s) on 0123456789ab: cpu_isa=x86-64-v4" in n for n in notes)
    assert any(f"1 run(s) on {fingerprint()['platform']}:" in n for n in notes)
