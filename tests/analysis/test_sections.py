"""Report sections from plugins (analysis/sections.py): registered once, built in order, and a
failing one left out with a one-line warning naming it."""
from __future__ import annotations

import pandas as pd
import pytest

import motorde
from motorde.analysis import sections
from motorde.core import plugins
from motorde.core.errors import UserError


@pytest.fixture
def registered():
    names = []

    def add(name, build):
        motorde.register_section(name, build)
        names.append(name)

    yield add
    for n in names:
        del sections.SECTIONS[n]


def test_sections_are_built_in_order_and_a_failing_one_is_a_warning(registered, tmp_path):
    seen = {}

    def first(experiments, figures):
        seen["args"] = (experiments, figures)
        return motorde.Section("First", ["text"], [motorde.Table("t_first", "T", pd.DataFrame({"a": [1]}))])

    def broken(experiments, figures):
        raise ValueError("no such column\nsecond line")

    registered("sec_first", first)
    registered("sec_broken", broken)
    registered("sec_none", lambda experiments, figures: None)
    registered("sec_two", lambda experiments, figures: [motorde.Section("A"), motorde.Section("B")])
    registered("sec_bad", lambda experiments, figures: "not a section")
    warnings: list[str] = []
    built = sections.build_sections({"x": None}, tmp_path, warnings)
    assert [s.title for s in built] == ["First", "A", "B"]
    assert seen["args"] == ({"x": None}, tmp_path)
    assert warnings == [
        "report section sec_broken (plugin __main__) raised ValueError: no such column; left out",
        "report section sec_bad (plugin __main__) returned something other than Sections; left out"]


def test_a_name_is_registered_once(registered):
    registered("sec_once", lambda experiments, figures: None)
    with pytest.raises(plugins.PluginError, match="registers section 'sec_once', which plugin __main__ already"):
        motorde.register_section("sec_once", lambda experiments, figures: None)
    with pytest.raises(UserError, match="build is not callable"):
        motorde.register_section("sec_not_callable", 3)
