"""Shell completion offers values: through click's completion protocol (the variables the installed
bash script sets), as a shell would ask for them."""
from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

from motorde_cli.main import app

ROOT = Path(__file__).resolve().parents[2]
RESULTS = ROOT / "results"


def complete(line: str) -> list[str]:
    words = line.split()
    cword = len(words) if line.endswith(" ") else len(words) - 1
    env = {"_MOTORDE_COMPLETE": "complete_bash", "COMP_WORDS": line, "COMP_CWORD": str(cword)}
    res = CliRunner().invoke(app, [], env=env, prog_name="motorde")
    assert res.exit_code == 0, res.output
    return res.stdout.split()


@pytest.fixture(autouse=True)
def _at_root(monkeypatch):
    monkeypatch.chdir(ROOT)  # configs/ and results/ as from a clone's root


def test_list_what_by_and_families():
    assert complete("motorde list ") == ["configs", "algorithms", "variants", "runs", "families", "plants", "controllers"]
    assert complete("motorde list ru") == ["runs"]
    assert complete(f"motorde compare {RESULTS} --by ") == ["auto", "experiment", "variant", "point"]
    assert complete("motorde options c") == ["cvt"]


def test_variants_of_the_config_typed():
    assert complete("motorde run configs/exp4.yaml --variant ") == ["nsga2", "pso"]
    got = complete("motorde run configs/exp1.yaml --variant current")
    assert got == ["current-to-best/1/bin", "current-to-rand/1/bin", "current-to-best/1", "current-to-rand/1"]


def test_configs_readings_experiments_and_run_ids():
    assert "configs/exp1.yaml" in complete("motorde run configs/ex")
    assert "survival-j1" in complete("motorde run configs/exp1.yaml --reading surv")
    assert complete(f"motorde plot {RESULTS} --experiment exp") == ["exp1", "exp2", "exp3", "exp4"]
    row = pd.read_csv(RESULTS / "exp2" / "runs.csv").iloc[0]
    want = f"exp2/mde__{row['variant'].replace('/', '-')}__s{int(row['seed']):03d}"
    assert want in complete(f"motorde show {want[:-2]}")
