"""Loading a results folder (motorde.analysis.results) for `stats`, `compare`, `show`, `list runs`
and `plot`: every file is read under the bounded loader, so a FIFO, a run json that holds no
result row, a resolved_config.yaml of the wrong shape or an over-long RESULTS name is named in a
warning or one error line, never a hang or a traceback; a runs.csv holding the rows of several
configs is read one config at a time; the platform fingerprints of a runs frame, and the note
when they differ."""
from __future__ import annotations

import os
import shutil
import threading

import pandas as pd
import pytest
import yaml
from typer.testing import CliRunner

from motorde.analysis.results import load_results, platform_note, platforms
from motorde.core.machine import FINGERPRINT_COLUMNS
from motorde_cli.main import app
from tests.helpers import read_runs, small_raw

RAW = small_raw("res", seeds=2, G_max=2)


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    from motorde.runner.runner import run_experiment

    out = tmp_path_factory.mktemp("res") / "results"
    run_experiment(RAW, out=str(out))
    return out


@pytest.fixture
def results(finished, tmp_path):
    out = tmp_path / "results"
    shutil.copytree(finished, out)
    return out


def _cli(*args, seconds: float = 60):
    """The command in-process, in a thread: a command that blocks fails the test instead of the suite."""
    box = []
    t = threading.Thread(target=lambda: box.append(CliRunner().invoke(app, [str(a) for a in args])), daemon=True)
    t.start()
    t.join(seconds)
    assert box, f"motorde {' '.join(map(str, args[:2]))} still running after {seconds} s (blocked)"
    res = box[0]
    assert res.exception is None or isinstance(res.exception, SystemExit), repr(res.exception)
    return res


def _commands(results, tmp_path):
    run_id = "mde__current-to-rand-1__s000"
    return {"stats": ["stats", results, "--out", tmp_path / "report", "--no-figures", "--quiet", "--n-boot", "100"],
            "compare": ["compare", results, "--by", "variant"],
            "show": ["show", run_id, results],
            "list runs": ["list", "runs", results],
            "plot": ["plot", results, "--run", run_id, "--out", tmp_path / "plots"]}


@pytest.mark.parametrize("command", ["stats", "compare", "show", "list runs", "plot"])
def test_an_over_long_results_name_is_one_line(tmp_path, command):
    res = _cli(*_commands(tmp_path / ("r" * 300), tmp_path)[command])  # used to raise ENAMETOOLONG
    assert res.exit_code == 2 and "Traceback" not in res.output
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: results dir") and "too long" in lines[0], res.output


@pytest.mark.parametrize("what", ["runs.csv", "json", "resolved_config.yaml"])
@pytest.mark.parametrize("command", ["stats", "compare", "show", "list runs"])
def test_a_fifo_in_place_of_a_file_does_not_block(results, tmp_path, what, command):
    exp = results / "res"
    target = {"runs.csv": exp / "runs.csv", "resolved_config.yaml": exp / "resolved_config.yaml",
              "json": sorted((exp / "runs").glob("*.json"))[-1]}[what]
    target.unlink()
    os.mkfifo(target)
    if what == "json":
        (exp / "runs.csv").unlink()  # so that the json files are read
    res = _cli(*_commands(results, tmp_path)[command])
    assert "Traceback" not in res.output
    if command != "show":  # the run named may be the one whose json is a FIFO
        assert res.exit_code == 0, res.output
    if what == "runs.csv" and command in ("stats", "compare"):  # those print the loader's warnings
        assert "runs.csv unreadable (is a FIFO" in res.output, res.output


@pytest.mark.parametrize("text", ["[1, 2]", "null", "1e999", '"a row"'])
def test_a_run_json_that_is_not_an_object_is_skipped_with_a_warning(results, text):
    exp = results / "res"
    (exp / "runs.csv").unlink()  # the json files are read
    odd = sorted((exp / "runs").glob("*.json"))[0]
    odd.write_text(text)
    warnings: list[str] = []
    runs = load_results(results, warnings)["res"].runs
    assert len(runs) == 2 and any(odd.name in w and "not a result row" in w for w in warnings), warnings
    for cmd in (["list", "runs", results], ["stats", results, "--no-figures", "--quiet", "--n-boot", "100"]):
        res = _cli(*cmd)
        assert res.exit_code == 0, res.output


def _wrong_shape(results, shape: str):
    rc = results / "res" / "resolved_config.yaml"
    good = yaml.safe_load(rc.read_text())
    bad = yaml.safe_load(shape)
    rc.write_text(yaml.safe_dump({**good, **bad} if isinstance(bad, dict) else bad))
    return rc


@pytest.mark.parametrize("shape", ["plant: 5", "controller: [1, 2]", "algorithms: 3", "algorithms: [5]",
                                   "algorithms: [{name: mde, variants: 3}]", "seeds: many", "family: [x]",
                                   "[1, 2]", "plant: {noise_std: [a, b, c]}"])
def test_a_resolved_config_of_the_wrong_shape_is_ignored(results, tmp_path, shape):
    """stats and show used to crash on it (AttributeError, TypeError)."""
    rc = _wrong_shape(results, shape)
    warnings: list[str] = []
    assert load_results(results, warnings)["res"].config.get("experiment") != "res"
    assert any("resolved_config.yaml not usable" in w for w in warnings), warnings
    for name in ("stats", "show"):
        res = _cli(*_commands(results, tmp_path)[name])
        assert res.exit_code == 0 and "Traceback" not in res.output, (name, res.output)
    from motorde.analysis.results import config_shape_problem

    assert config_shape_problem(yaml.safe_load(rc.read_text())) is not None


def test_plot_with_a_resolved_config_of_the_wrong_shape(results, tmp_path):
    _wrong_shape(results, "controller: [1, 2]")  # plot read w_ref and the u bounds from it (AttributeError)
    res = _cli("plot", results, "--experiment", "res", "--out", tmp_path / "plots")  # the one-figure band
    assert res.exit_code == 0 and "Traceback" not in res.output, res.output


def test_the_shipped_configs_have_a_usable_shape():
    from motorde.analysis.results import config_shape_problem, shipped_config

    for name in ("exp1", "exp4", "cvt_goal_attainment", "benchmarks"):
        assert config_shape_problem(shipped_config(name)[1]) is None, name


def test_runs_of_several_configs_are_read_one_config_at_a_time(results):
    """runs.csv keeps every config's rows (keyed by config_hash): the loader uses those of the
    folder's resolved_config.yaml and names the others in a warning."""
    from motorde.runner.runner import run_experiment

    before = read_runs(results / "res" / "runs.csv")
    run_experiment(small_raw("res", seeds=1, G_max=2, optimiser={"CR": 0.5}), out=str(results))
    assert len(read_runs(results / "res" / "runs.csv")) == len(before) + 2
    warnings: list[str] = []
    exp = load_results(results, warnings)["res"]
    assert len(exp.runs) == 2 and exp.config["optimiser"]["CR"] == 0.5
    assert any("holds the rows of 2 configs" in w and "3 of config_hash" in w for w in warnings), warnings
    # without a resolved config (a fresh clone) the first group is read, and no config is guessed
    (results / "res" / "resolved_config.yaml").unlink()
    exp = load_results(results, [])["res"]
    assert len(exp.runs) == 2 and exp.config_source == ""


# --- platform fingerprints ----------------------------------------------------------------------


def _frame(*platform_ids):
    rows = [{"experiment": "e", "seed": i, **{c: f"{c}-{p}" for c in FINGERPRINT_COLUMNS}, "platform": p}
            for i, p in enumerate(platform_ids)]
    return pd.DataFrame(rows)


def test_one_fingerprint_no_note():
    assert platform_note(_frame("a", "a", "a")) is None
    t = platforms(_frame("a", "a"))
    assert len(t) == 1 and t["runs"].item() == 2


def test_two_fingerprints_are_named_most_runs_first():
    note = platform_note(_frame("b", "a", "a"))
    assert note.startswith("the runs come from 2 platform fingerprints")
    assert note.index("a (2 run(s)") < note.index("b (1 run(s)")
    assert "cpu_isa-a" in note and "BLAS blas_core-b" in note


def test_rows_without_a_fingerprint_are_unrecorded():
    old = pd.DataFrame([{"experiment": "e", "seed": 0}])
    both = pd.concat([_frame("a"), old], ignore_index=True)
    t = platforms(both)
    assert set(t["platform"]) == {"a", "unrecorded"}
    assert "unrecorded (1 run(s)" in platform_note(both)
    assert platform_note(old) is None  # all unrecorded: one (unknown) machine
