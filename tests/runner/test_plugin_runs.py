"""Plugins in batches: the workers import them, their names and versions enter provenance and run
keys only when a run uses them, so motorde's own runs keep their committed keys."""
from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

import motorde
from motorde.core import plugins
from motorde.runner.runner import plan
from tests.helpers import small_raw

ROOT = Path(__file__).resolve().parents[2]
PLUGIN = '''
"""A plugin optimiser that keeps its population: the window's seeds decide."""
from dataclasses import dataclass
import motorde
__version__ = "{version}"

@dataclass(frozen=True)
class S:
    NP: int
    G_max: int
    violation_measure: str = "count"
    engine: str = "numpy"

def keep(problem, pop, archive, rng, s):
    rng.random()
    return pop, archive

motorde.register_optimiser("pl_keep", S, keep)
'''


@pytest.fixture
def keep_plugin(tmp_path):
    path = tmp_path / "pl_keep_mod.py"
    path.write_text(PLUGIN.format(version="1.0"))
    yield path
    plugins.forget("pl_keep_mod")


def test_committed_run_keys_do_not_change_while_a_plugin_is_loaded(keep_plugin):
    plugins.load([str(keep_plugin)])
    committed = pd.read_csv(ROOT / "results" / "exp4" / "runs.csv")
    planned = {s.key for _, specs in plan(ROOT / "configs" / "exp4.yaml", seeds=int(committed.seed.max()) + 1)
               for s in specs}
    assert set(committed.run_key) <= planned


def test_plugin_runs_at_jobs_2_carry_its_version(keep_plugin, tmp_path):
    """The issue's crash: a registered optimiser at jobs=2 was a KeyError in the loky worker."""
    raw = small_raw("plk", seeds=2, t_final=0.1, G_max=2, oracle=False)
    raw["algorithms"] = [{"name": "pl_keep"}]
    raw["plugins"] = [str(keep_plugin)]
    res = motorde.run(raw, out=tmp_path / "a", jobs=2)
    assert res.executed == 2 and list(res.frame["plugins"]) == ["pl_keep_mod=1.0"] * 2
    assert {"base_seed", "point", "source"} <= set(res.frame.columns)
    keys = set(res.frame["run_key"])
    # a new version of the plugin is another computation: new keys
    plugins.forget("pl_keep_mod")
    keep_plugin.write_text(PLUGIN.format(version="1.1"))
    again = {s.key for _, specs in plan(raw) for s in specs}
    assert again and not again & keys
    # the same config without any plugin named or used hashes as before plugins existed
    plain = small_raw("plk", seeds=2, t_final=0.1, G_max=2, oracle=False)
    assert "plugins" not in next(iter(plan(plain)))[0].cfg


def test_a_config_naming_a_missing_plugin_is_one_line(tmp_path):
    raw = {**small_raw("plm"), "plugins": ["pl_nowhere_to_be_found"]}
    with pytest.raises(plugins.PluginError, match=r"^plugin pl_nowhere_to_be_found: cannot be imported"):
        plan(raw)
    from motorde.core.errors import ConfigError

    with pytest.raises(ConfigError, match="^plugins: "):
        plan({**small_raw("plm"), "plugins": "not-a-list"})
