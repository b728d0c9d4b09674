"""`motorde doctor RESULTS [--fix]` finds damaged and foreign run files, orphan npz, stale locks,
temp files and a runs.csv that disagrees with the json files; --fix repairs the safe ones and a
second check is clean (exit 0) but for the foreign runs, which are never touched."""
from __future__ import annotations

import re

from typer.testing import CliRunner

from motorde_cli.main import app
from reliability_helpers import read_runs, result_columns, small_raw, write_config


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
    run_experiment(raw, out=str(out))
    want = result_columns(read_runs(out / "doc" / "runs.csv"))
    runs = out / "doc" / "runs"
    keys = set(read_runs(out / "doc" / "runs.csv")["run_key"])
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
    findings = [line for line in res.stdout.splitlines() if not line.startswith(("this machine: ", "platform: "))]
    assert res.returncode == 0 and len(findings) == 1 and findings[0].startswith("foreign: "), res.stdout
    assert run_cli("run", write_config(tmp_path / "doc.yaml", raw), "--out", out, "--quiet").returncode == 0
    assert result_columns(read_runs(csv)).equals(want)


def test_doctor_on_a_missing_folder(tmp_path):
    res = run_cli("doctor", tmp_path / "nope")
    assert res.returncode == 2 and res.stderr.strip().startswith("error: results folder")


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
