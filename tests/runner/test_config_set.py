"""`--set dotted.key=value`: applied over the file and its base chain (later items win), the
value parsed as YAML, and the overridden value part of every run key."""
from __future__ import annotations

import pytest
import yaml

from motorde.core.errors import ConfigError
from motorde.runner.overrides import parse_set
from motorde.runner.runner import expand, prepare
from tests.helpers import small_raw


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


@pytest.mark.parametrize("config", ["configs/exp1.yaml", "configs/benchmarks.yaml", "configs/cvt_mde.yaml"])
def test_index_sampler_argsort_keeps_the_keys_of_runs_before_the_option(config):
    # optimiser.index_sampler (issue 26) came with a new default: runs made before it drew their
    # indices by argsort, so at argsort the key is left out of the hash (config.hashed_settings,
    # the families' LATE_OPTION_VALUES) and such stored runs keep their keys; the default changes them
    from pathlib import Path

    from motorde.runner.config import hashed_settings

    path = Path(__file__).resolve().parents[2] / config
    old = prepare(path, sets=["optimiser.index_sampler=argsort"])
    new = prepare(path)
    assert new["optimiser"]["index_sampler"] == "sequential"
    assert "index_sampler" not in hashed_settings(old)["optimiser"]
    assert hashed_settings(new)["optimiser"]["index_sampler"] == "sequential"
    old_keys, new_keys = {s.key for s in expand(old)}, {s.key for s in expand(new)}
    assert len(old_keys) == len(new_keys) and not old_keys & new_keys


def test_an_exponent_float_inside_a_list_is_a_number(tmp_path):
    """YAML 1.2's 5e-2 is a number at any depth of a --set value, not only at the top."""
    assert parse_set("plant.noise_std=[0, 5e-2, 0]") == ("plant.noise_std", [0, 0.05, 0])
    p = _write(tmp_path / "c.yaml", small_raw("k"))
    assert prepare(p, sets=["plant.noise_std=[0, 5e-2, 0]"])["plant"]["noise_std"] == [0, 0.05, 0]


_BOMB = "[" + ", ".join(["&a0 [x, x, x, x, x, x, x, x, x, x]"] + [
    f"&a{i} [" + ", ".join([f"*a{i - 1}"] * 10) + "]" for i in range(1, 9)]) + "]"  # 10^9 values


@pytest.mark.parametrize("item, why", [
    ("sweep={u_max: " + _BOMB + "}", "aliases"),   # 493 bytes; the sweep check used to expand it (a hang)
    ("plant.noise_std=" + "[" * 3000 + "]" * 3000, "levels deep"),  # used to raise RecursionError
    ("description=" + "x" * 70_000, "bytes"),
])
def test_a_set_value_is_read_under_the_loader_limits(tmp_path, item, why):
    """A --set value is parsed by the configs' own loader: an alias bomb, a deep nesting or a huge
    value is refused at once, in one error naming --set, as it is in a file."""
    p = _write(tmp_path / "c.yaml", small_raw("k"))
    with pytest.raises(ConfigError) as exc:
        prepare(p, sets=[item])
    assert exc.value.path == f"--set {item.split('=')[0]}" and why in exc.value.allowed
    assert len(str(exc.value)) < 400
