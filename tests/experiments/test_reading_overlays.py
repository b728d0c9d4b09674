"""Reading overlays (configs/readings/*.yaml): each documents itself, applies cleanly to every
config of its family, and moves run keys exactly when it changes a value; `default` changes
none; precedence file < overlay < --set."""
from __future__ import annotations

from pathlib import Path

import pytest

from motorde.core.errors import ConfigError
from motorde.experiments.overrides import load_reading, reading_names
from motorde.experiments.runner import expand, prepare

ROOT = Path(__file__).resolve().parents[2]
CONFIGS = {"dc_motor": ["exp1", "exp2", "exp3", "exp4"], "cvt": ["cvt_goal_attainment", "cvt_mde"]}
NAMES = reading_names(ROOT)


def _keys(path, **kw):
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
    for exp in CONFIGS[family]:
        path = ROOT / "configs" / f"{exp}.yaml"
        changed = _keys(path, readings=[name]) != _keys(path)
        assert changed == (name != "default"), (name, exp)


def test_precedence_file_then_overlay_then_set():
    path = ROOT / "configs" / "exp1.yaml"
    cfg = prepare(path, readings=["survival-j1"])
    assert cfg["optimiser"]["survival"] == "j1"
    cfg = prepare(path, readings=["survival-j1"], sets=["optimiser.survival=pareto"])
    assert cfg["optimiser"]["survival"] == "pareto"
    assert _keys(path, readings=["survival-j1"]) == _keys(path, sets=["optimiser.survival=j1", "filter.kind=ema"])


def test_an_unknown_reading_lists_the_known_ones():
    with pytest.raises(ConfigError) as exc:
        prepare(ROOT / "configs" / "exp1.yaml", readings=["survival-j2"])
    assert exc.value.path == "--reading" and "survival-j1" in exc.value.allowed


def test_an_overlay_of_another_family_is_rejected():
    dc = next(n for n in NAMES if n != "default")
    with pytest.raises(ConfigError):
        prepare(ROOT / "configs" / "cvt_goal_attainment.yaml", readings=[dc])
