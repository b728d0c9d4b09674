"""`base:` inheritance: the chain merges under the file (file wins), the resolved config and run
keys equal those of the equivalent full config, and a cycle is one error line."""
from __future__ import annotations

import copy

import pytest
import yaml

from motorde.core.errors import UserError
from motorde.runner.overrides import deep_merge
from motorde.runner.runner import expand, prepare
from reliability_helpers import small_raw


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
