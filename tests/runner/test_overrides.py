"""``runner.overrides``: `base:` inheritance, `--set dotted.key=value` and the reading overlays
(configs/readings/*.yaml); precedence base < file < overlay < --set, and every bad item one error."""
from __future__ import annotations

import copy
from pathlib import Path

import pytest
import yaml

from motorde.core.errors import ConfigError, UserError
from motorde.runner.overrides import deep_merge, load_reading, parse_set, reading_names
from motorde.runner.runner import expand, prepare
from tests.helpers import small_raw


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


# --- `base:` inheritance ---
# `base:` inheritance: the chain merges under the file (file wins), the resolved config and run
# keys equal those of the equivalent full config, and a cycle is one error line.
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


# --- reading overlays ---
# Reading overlays (configs/readings/*.yaml): each documents itself, applies cleanly to every
# config of its family, and moves run keys exactly when it changes a value; `default` changes
# none; precedence file < overlay < --set.
ROOT = Path(__file__).resolve().parents[2]
CONFIGS = {"dc_motor": ["exp1", "exp2", "exp3", "exp4"], "cvt": ["cvt_goal_attainment", "cvt_mde"]}
NAMES = reading_names(ROOT)
GENERATED = "# generated by `motorde readings"


def _overlay_keys(path, **kw):
    return {s.key for s in expand(prepare(path, **kw))}


def test_the_documented_readings_exist():
    assert {"default", "survival-j1", "no-filter", "as-printed"} <= set(NAMES)


@pytest.mark.parametrize("name", NAMES)
def test_each_overlay_documents_itself_and_applies(name):
    text = (ROOT / "configs" / "readings" / f"{name}.yaml").read_text()
    assert text.startswith("#"), "an overlay opens with a comment saying what it reads and why"
    meta_name, values = load_reading(name, ROOT)
    assert meta_name == name and values
    import yaml
    family = yaml.safe_load(text)["reading"]["family"]
    moved = []
    for exp in CONFIGS[family]:
        path = ROOT / "configs" / f"{exp}.yaml"
        changed = _overlay_keys(path, readings=[name]) != _overlay_keys(path)
        # the generated fit (configs/readings/paper_fit.yaml) may leave a config whose own
        # values it repeats alone (decision.set: population in exp2); the curated overlays move all
        assert changed == (name != "default") or (GENERATED in text and not changed), (name, exp)
        moved.append(changed)
    assert any(moved) == (name != "default"), name


def test_precedence_file_then_overlay_then_set():
    path = ROOT / "configs" / "exp1.yaml"
    cfg = prepare(path, readings=["survival-j1"])
    assert cfg["optimiser"]["survival"] == "j1"
    cfg = prepare(path, readings=["survival-j1"], sets=["optimiser.survival=pareto"])
    assert cfg["optimiser"]["survival"] == "pareto"
    assert _overlay_keys(path, readings=["survival-j1"]) == _overlay_keys(path, sets=["optimiser.survival=j1", "filter.kind=ema"])


def test_an_unknown_reading_lists_the_known_ones():
    with pytest.raises(ConfigError) as exc:
        prepare(ROOT / "configs" / "exp1.yaml", readings=["survival-j2"])
    assert exc.value.path == "--reading" and "survival-j1" in exc.value.allowed


def test_an_overlay_of_another_family_is_rejected():
    dc = next(n for n in NAMES if n != "default")
    with pytest.raises(ConfigError):
        prepare(ROOT / "configs" / "cvt_goal_attainment.yaml", readings=[dc])


def _overlay(path: Path, family: str = "dc_motor", **values) -> Path:
    import yaml

    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump({"reading": {"name": path.stem, "family": family, "about": "a test"}, **values}))
    return path


@pytest.mark.parametrize("odd", ["fifo", "12 MB", "5000 deep"])
def test_odd_files_in_the_readings_folder_neither_hang_nor_crash(tmp_path, odd):
    """Every *.yaml of configs/readings/ is looked at to list the overlays (an unknown --reading
    names them): each is read by the bounded loader, so a FIFO there is skipped unopened and a
    huge or deeply nested file is not an overlay (they used to hang or raise RecursionError)."""
    import os

    folder = tmp_path / "configs" / "readings"
    _overlay(folder / "good.yaml", optimiser={"survival": "j1"})
    odd_file = folder / "odd.yaml"
    if odd == "fifo":
        os.mkfifo(odd_file)
    elif odd == "12 MB":
        odd_file.write_text("a: [" + "1, " * 4_000_000 + "1]\n")
    else:
        odd_file.write_text("a: " + "[" * 5000 + "]" * 5000 + "\n")
    assert "good" in reading_names(tmp_path)
    with pytest.raises(ConfigError) as exc:
        load_reading("missing", tmp_path)
    assert "good" in exc.value.allowed
    if odd != "fifo":  # named directly, it is one error line
        with pytest.raises(UserError):
            load_reading("odd", tmp_path)


def test_an_over_long_reading_name_is_one_error():
    with pytest.raises(ConfigError) as exc:
        prepare(ROOT / "configs" / "exp1.yaml", readings=["r" * 300])  # used to raise ENAMETOOLONG
    assert exc.value.path == "--reading"


@pytest.mark.parametrize("family", ["cvt", "no_such_family"])
def test_the_overlay_family_is_checked(tmp_path, family):
    """A cvt overlay whose keys a DC-motor config also has (plant.t_final) used to apply to it
    silently, and an unknown family used to validate."""
    path = _overlay(tmp_path / "x.yaml", family, plant={"t_final": 1.0})
    with pytest.raises(ConfigError) as exc:
        prepare(ROOT / "configs" / "exp1.yaml", readings=[str(path)])
    assert "family" in str(exc.value)
