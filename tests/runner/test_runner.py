"""``runner.runner``: what a batch runs (`--variant`), `--set` against a swept key, and the code
provenance (git_commit)."""
from __future__ import annotations

import subprocess
from pathlib import Path

import pytest
from typer.testing import CliRunner

from motorde.core.errors import ConfigError, UserError
from motorde.runner.runner import git_commit, plan, prepare_points
from motorde_cli.main import app
from tests.helpers import small_raw, write_config


CONFIGS = Path(__file__).resolve().parents[2] / "configs"


def _runs(config, variants):
    ((_, specs),) = plan(CONFIGS / config, variants=variants)
    return sorted({(s.algorithm["name"], s.variant["name"]) for s in specs})


def test_single_variant_algorithms_are_filtered():
    assert _runs("exp4.yaml", ["pso"]) == [("pso", "pso")]
    assert _runs("exp4.yaml", ["nsga2", "pso"]) == [("nsga2", "nsga2"), ("pso", "pso")]


def test_the_oracle_runs_only_when_named_or_unfiltered():
    assert _runs("exp1.yaml", ["current-to-rand/1"]) == [("mde", "current-to-rand/1")]
    assert _runs("exp1.yaml", ["current-to-rand/1", "oracle"]) == [("mde", "current-to-rand/1"), ("oracle", "oracle")]
    everything = _runs("exp1.yaml", None)
    assert ("oracle", "oracle") in everything and ("nominal", "nominal") in everything and len(everything) == 11


def test_an_algorithm_name_selects_all_its_variants_and_unknown_names_fail():
    assert len(_runs("exp1.yaml", ["mde"])) == 9
    with pytest.raises(UserError, match="--variant: 'sade' is not in this config"):
        _runs("exp1.yaml", ["sade"])


# --- regression: --set of a swept key is refused ---
# `--set` of a key the config sweeps is refused (the sweep would overwrite it at every point,
# so the run would silently not be what the command line says); other keys still compose.
RAW = small_raw("sw", seeds=1, G_max=5, oracle=False, sweep={"optimiser.CR": [0.5, 0.8], "u_max": [30, 48]})


@pytest.mark.parametrize("item, named", [("optimiser.CR=0.9", "sweep.optimiser.CR"),
                                         ("controller.u_max=40", "sweep.u_max")])   # a leaf-name sweep key too
def test_set_of_a_swept_key_is_an_error_naming_the_sweep(item, named):
    with pytest.raises(ConfigError) as err:
        prepare_points(RAW, sets=[item])
    assert err.value.path == f"--set {item.split('=')[0]}" and named in err.value.allowed


def test_set_of_another_key_composes_with_the_sweep():
    _, points = prepare_points(RAW, sets=["optimiser.NP=20"])
    assert len(points) == 4 and all(p.cfg["optimiser"]["NP"] == 20 for p in points)


def test_cli_gives_one_line_and_exit_2(tmp_path):
    cfg = write_config(tmp_path / "sw.yaml", RAW)
    res = CliRunner().invoke(app, ["run", str(cfg), "--dry-run", "--set", "optimiser.CR=0.9"])
    assert res.exit_code == 2, res.output
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and "--set optimiser.CR" in lines[0] and "Traceback" not in res.output


# --- git_commit ---
# runner.git_commit: the provenance of a run's code; results the runs wrote do not make it dirty.
def _git(repo, *args):
    subprocess.run(["git", *args], cwd=repo, check=True, capture_output=True,
                   env={"GIT_AUTHOR_NAME": "t", "GIT_AUTHOR_EMAIL": "t@t", "GIT_COMMITTER_NAME": "t",
                        "GIT_COMMITTER_EMAIL": "t@t", "HOME": str(repo), "PATH": "/usr/bin:/bin"})


def test_a_changed_results_file_is_not_dirty_code(tmp_path):
    (tmp_path / "results" / "exp1").mkdir(parents=True)
    (tmp_path / "pkg").mkdir()
    (tmp_path / "results" / "exp1" / "runs.csv").write_text("a\n1\n")
    (tmp_path / "pkg" / "code.py").write_text("x = 1\n")
    _git(tmp_path, "init", "-q")
    _git(tmp_path, "add", "-A")
    _git(tmp_path, "commit", "-q", "-m", "c")
    head = git_commit(tmp_path / "pkg")
    assert len(head) == 12 and not head.endswith("+dirty")
    (tmp_path / "results" / "exp1" / "runs.csv").write_text("a\n1\n2\n")  # what a batch writes
    assert git_commit(tmp_path / "pkg") == head
    (tmp_path / "pkg" / "code.py").write_text("x = 2\n")                  # code that computes runs
    assert git_commit(tmp_path / "pkg") == head + "+dirty"


def test_outside_git_it_is_unknown(tmp_path):
    assert git_commit(tmp_path) == "unknown"
