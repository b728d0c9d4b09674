"""The plugin loader (motorde/core/plugins.py): import, ownership of names, versions, one-line
errors, the entry-point group."""
from __future__ import annotations

import sys
import textwrap

import pytest

from motorde.core import plugins
from motorde.optimisers import registry

OPTIMISER = """
from dataclasses import dataclass
import motorde

@dataclass(frozen=True)
class S:
    NP: int
    G_max: int
    violation_measure: str = "count"
    engine: str = "numpy"
    step: float = 0.1

def optimise(problem, pop, archive, rng, s):
    return pop, archive

motorde.register_optimiser({name!r}, S, optimise, {{"step": motorde.Field(float, 0.1, "step")}})
"""


@pytest.fixture
def plugin_dir(tmp_path, monkeypatch):
    monkeypatch.syspath_prepend(str(tmp_path))
    made = []

    def make(module: str, text: str):
        (tmp_path / f"{module}.py").write_text(textwrap.dedent(text))
        made.append(module)
        return tmp_path / f"{module}.py"

    yield make
    for m in made:
        plugins.forget(m)


def test_a_plugin_registers_and_owns_its_name(plugin_dir):
    path = plugin_dir("pl_owns", OPTIMISER.format(name="pl_owns_opt"))
    assert plugins.load([str(path)]) == ["pl_owns"]
    assert "pl_owns_opt" in registry.ONLINE_OPTIMISERS
    assert plugins.owner("optimiser", "pl_owns_opt") == "pl_owns"
    assert plugins.owner("optimiser", "nsga2") == plugins.BUILTIN
    assert plugins.loaded()["pl_owns"].startswith("sha256:")  # no __version__: the file's hash
    plugins.load(["pl_owns"])  # once per process, by path or by name
    plugins.forget("pl_owns")
    assert "pl_owns_opt" not in registry.ONLINE_OPTIMISERS


def test_a_declared_version_is_used(plugin_dir):
    plugin_dir("pl_ver", "__version__ = '2.5'\n" + OPTIMISER.format(name="pl_ver_opt"))
    plugins.load(["pl_ver"])
    assert plugins.loaded()["pl_ver"] == "2.5"


def test_a_name_taken_by_motorde_is_one_line_naming_the_plugin(plugin_dir):
    plugin_dir("pl_dup", OPTIMISER.format(name="nsga2"))
    with pytest.raises(plugins.PluginError) as exc:
        plugins.load(["pl_dup"])
    msg = str(exc.value)
    assert msg.startswith("plugin pl_dup: ") and "'nsga2'" in msg and "motorde itself" in msg and "\n" not in msg
    assert registry.ONLINE_OPTIMISERS["nsga2"].settings_cls.__name__ == "NSGA2Settings"


def test_a_name_taken_by_another_plugin_names_both(plugin_dir):
    plugin_dir("pl_first", OPTIMISER.format(name="pl_shared"))
    plugin_dir("pl_second", OPTIMISER.format(name="pl_shared"))
    plugins.load(["pl_first"])
    with pytest.raises(plugins.PluginError, match=r"^plugin pl_second: .*'pl_shared'.*plugin pl_first"):
        plugins.load(["pl_second"])


def test_import_failures_are_one_line(plugin_dir):
    with pytest.raises(plugins.PluginError, match=r"^plugin pl_absent: cannot be imported \(no such module\)$"):
        plugins.load(["pl_absent"])
    plugin_dir("pl_needs", "import pl_not_installed_anywhere\n")
    with pytest.raises(plugins.PluginError, match="needs module 'pl_not_installed_anywhere'"):
        plugins.load(["pl_needs"])
    plugin_dir("pl_raises", "x = 1\ny = 1 / 0\n")
    with pytest.raises(plugins.PluginError) as exc:
        plugins.load(["pl_raises"])
    assert str(exc.value) == "plugin pl_raises: import failed at pl_raises.py:2 (ZeroDivisionError: division by zero)"
    with pytest.raises(plugins.PluginError, match="file not found"):
        plugins.load(["/nonexistent/pl_nofile.py"])


def test_a_contract_break_is_named(plugin_dir):
    plugin_dir("pl_badopt", "import motorde\nmotorde.register_optimiser('pl_bad', dict, lambda *a: a)\n")
    with pytest.raises(plugins.PluginError, match=r"^plugin pl_badopt: optimiser 'pl_bad': .*not a dataclass"):
        plugins.load(["pl_badopt"])
    plugin_dir("pl_badfam", "import motorde, types\nmotorde.register_family('pl_fam', types.ModuleType('m'))\n")
    with pytest.raises(plugins.PluginError, match=r"^plugin pl_badfam: family 'pl_fam' .*no SCHEMA"):
        plugins.load(["pl_badfam"])


def test_entry_points_are_loaded_once(tmp_path, monkeypatch):
    """An installed distribution's entry point in group motorde.plugins, with its version."""
    (tmp_path / "pl_ep.py").write_text(textwrap.dedent(OPTIMISER.format(name="pl_ep_opt")))
    info = tmp_path / "pl_ep_dist-3.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: pl-ep-dist\nVersion: 3.1\n")
    (info / "entry_points.txt").write_text("[motorde.plugins]\npl_ep = pl_ep\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setattr(plugins, "_entry_points_loaded", False)
    try:
        plugins.load_entry_points()
        assert plugins.owner("optimiser", "pl_ep_opt") == "pl_ep"
        assert plugins.loaded()["pl_ep"] == "3.1"
    finally:
        plugins.forget("pl_ep")
    assert "pl_ep" not in sys.modules
