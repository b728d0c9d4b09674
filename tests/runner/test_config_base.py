"""`base:` inheritance: the chain merges under the file (file wins), the resolved config and run
keys equal those of the equivalent full config, and a cycle is one error line."""
from __future__ import annotations

import copy

import pytest
import yaml

from motorde.core.errors import UserError
from motorde.runner.overrides import deep_merge
from motorde.runner.runner import expand, prepare
from tests.helpers import small_raw


def _write(path, data):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _keys(cfg):
    return [s.key for s in expand(cfg)]


def test_deep_merge_merges_mappings_and_replaces_the_rest():
    lower = {"a": {"x": 1, "y": [1, 2]}, "b": 1}
    upper = {"a": {"y": [3]}, "c": None}
    assert deep_merge(lower, upper) == {"a": {"x": 1, "y": [3]}, "b": 1, "c": None}
    assert lower == {"a": {"x": 1, "y": [1, 2]}, "b": 1}  # inputs untouched


def test_base_config_equals_the_full_config(tmp_path):
    full = small_raw("full")
    _write(tmp_path / "parent" / "full.yaml", full)
    child = _write(tmp_path / "child.yaml", {"base": "parent/full.yaml", "optimiser": {"CR": 0.6}})
    expected = copy.deepcopy(full)
    expected["optimiser"]["CR"] = 0.6
    via_base, direct = prepare(child), prepare(expected)
    assert via_base == direct
    assert _keys(via_base) == _keys(direct)
    assert _keys(via_base) != _keys(prepare(full))  # the override took effect


def test_chain_precedence_nearest_file_wins(tmp_path):
    """grand (CR 0.5, NP 12, G_max 10) < parent (CR 0.6, NP 14) < child (CR 0.7)."""
    grand = small_raw("grand")
    grand["optimiser"].update(CR=0.5, NP=12)
    _write(tmp_path / "a" / "grand.yaml", grand)
    # a relative base is resolved from the folder of the file that names it, not the cwd
    _write(tmp_path / "a" / "b" / "parent.yaml", {"base": "../grand.yaml", "optimiser": {"CR": 0.6, "NP": 14}})
    child = _write(tmp_path / "child.yaml", {"base": "a/b/parent.yaml", "optimiser": {"CR": 0.7}})
    cfg = prepare(child)
    assert (cfg["optimiser"]["CR"], cfg["optimiser"]["NP"], cfg["optimiser"]["G_max"]) == (0.7, 14, 10)
    assert cfg["experiment"] == "grand"


def test_a_cycle_is_one_user_error(tmp_path):
    _write(tmp_path / "a.yaml", {"base": "b.yaml"})
    _write(tmp_path / "b.yaml", {"base": "a.yaml"})
    with pytest.raises(UserError, match=r"base: cycle a.yaml -> b.yaml -> a.yaml") as exc:
        prepare(tmp_path / "a.yaml")
    assert "\n" not in str(exc.value)


@pytest.mark.parametrize("base, expected", [("missing.yaml", "an existing YAML file"), (3, "a path")])
def test_a_bad_base_names_the_field(tmp_path, base, expected):
    p = _write(tmp_path / "c.yaml", {"base": base})
    with pytest.raises(UserError, match=rf"c.yaml: base: .* allowed: {expected}"):
        prepare(p)


def test_an_over_long_base_name_is_one_error(tmp_path):
    p = _write(tmp_path / "c.yaml", {**small_raw("k"), "base": "b" * 300 + ".yaml"})  # used to raise ENAMETOOLONG
    with pytest.raises(UserError, match=r"c.yaml: base: .* allowed: an existing YAML file"):
        prepare(p)


def test_a_chain_too_long_is_named_whole(tmp_path):
    """A 1,000-long chain is refused after MAX_BASE_CHAIN links, naming its first and last files
    (it used to fail 35 links down with "nested too deeply", naming one link)."""
    _write(tmp_path / "b0.yaml", small_raw("k"))
    for i in range(1, 1001):
        (tmp_path / f"b{i}.yaml").write_text(f"base: b{i - 1}.yaml\nseeds: 2\n")
    with pytest.raises(UserError) as exc:
        prepare(tmp_path / "b1000.yaml")
    msg = str(exc.value)
    assert "a chain of more than" in msg and "b1000.yaml -> b999.yaml" in msg, msg
    from motorde.runner.overrides import MAX_BASE_CHAIN

    assert msg.startswith(str(tmp_path / "b1000.yaml")) and f"b{1000 - MAX_BASE_CHAIN}.yaml" in msg, msg
    p = tmp_path / f"b{MAX_BASE_CHAIN}.yaml"  # a chain of exactly MAX_BASE_CHAIN bases is fine
    assert prepare(p)["seeds"] == 2
