"""`--set dotted.key=value`: applied over the file and its base chain (later items win), the
value parsed as YAML, and the overridden value part of every run key."""
from __future__ import annotations

import pytest
import yaml

from motorde.core.errors import ConfigError
from motorde.runner.overrides import parse_set
from motorde.runner.runner import expand, prepare
from reliability_helpers import small_raw


def _write(path, data):
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def test_values_are_parsed_as_yaml():
    assert parse_set("optimiser.CR=0.6") == ("optimiser.CR", 0.6)
    assert parse_set("memory.enabled=false") == ("memory.enabled", False)
    assert parse_set("decision.weights=[0.5, 0.5]") == ("decision.weights", [0.5, 0.5])
    assert parse_set("optimiser.survival=j1") == ("optimiser.survival", "j1")
    assert parse_set("a.b=x=y") == ("a.b", "x=y")  # only the first '=' splits
    assert parse_set("goal_attainment.ftol=1e-6") == ("goal_attainment.ftol", 1e-6)  # not YAML 1.1's string


def test_precedence_base_then_file_then_set(tmp_path):
    base = small_raw("p")
    base["optimiser"].update(CR=0.5, NP=12)
    _write(tmp_path / "base.yaml", base)
    child = _write(tmp_path / "child.yaml", {"base": "base.yaml", "optimiser": {"CR": 0.6}})
    cfg = prepare(child, sets=["optimiser.NP=16", "optimiser.CR=0.7", "optimiser.CR=0.9"])
    assert (cfg["optimiser"]["CR"], cfg["optimiser"]["NP"]) == (0.9, 16)


def test_set_changes_the_run_key_only_when_the_value_changes(tmp_path):
    p = _write(tmp_path / "c.yaml", small_raw("k"))
    default = [s.key for s in expand(prepare(p))]
    same = [s.key for s in expand(prepare(p, sets=["optimiser.survival=pareto"]))]
    other = [s.key for s in expand(prepare(p, sets=["optimiser.survival=j1"]))]
    execution = [s.key for s in expand(prepare(p, sets=["jobs=2", "description=x"]))]
    assert same == default == execution
    assert len(set(other) & set(default)) == 0


def test_indexed_set_reaches_a_variant(tmp_path):
    p = _write(tmp_path / "c.yaml", small_raw("k"))
    cfg = prepare(p, sets=["algorithms[0].variants[0].F=0.7"])
    assert cfg["algorithms"][0]["variants"][0]["F"] == 0.7


@pytest.mark.parametrize("item, path, allowed", [
    ("optimiser.survival=best", "--set optimiser.survival", "pareto, j1"),
    ("optimiser.CR=1.5", "--set optimiser.CR", "[0, 1]"),
    ("optimiser.survivl=j1", "--set optimiser.survivl", "did you mean 'survival'"),
    ("optimiser.NP=many", "--set optimiser.NP", "an integer"),
    ("noequals", "--set", "dotted.key=value"),
    ("bad key=1", "--set", "dotted.key=value"),
    ("base=other.yaml", "--set base", "no base here"),
    ("optimiser.CR=[0.5", "--set optimiser.CR", "a YAML value"),
])
def test_bad_set_items_name_the_field(tmp_path, item, path, allowed):
    p = _write(tmp_path / "c.yaml", small_raw("k"))
    with pytest.raises(ConfigError) as exc:
        prepare(p, sets=[item])
    assert exc.value.path == path
    assert allowed in exc.value.allowed
