"""Report sections added by plugins (``motorde.register_section``; docs/plugins.md, "A report section").

A section is ``build(experiments, figures) -> Section | list[Section] | None``: ``experiments``
the loaded results ({name: :class:`~motorde.analysis.results.Experiment`}, each with ``runs``
(the runs.csv frame), ``config`` (the resolved config), ``family`` and ``load_arrays(row)``),
``figures`` the folder its figures go to (PNG, and PDF beside it by ``figures.save``). It returns
:class:`~motorde.analysis.report_doc.Section` objects holding text, :class:`~motorde.analysis.tables.Table`
and :class:`~motorde.analysis.report_doc.Figure`; None (or an empty list) when the results hold
nothing it reports on. ``motorde stats`` places them after the generic and paper sections, in the
order the sections were registered, and writes their tables to ``tables/`` like its own.

A section that raises does not stop the report: the report warns, in one line naming the section
and its plugin, and goes on.
"""
from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Callable

from motorde.core import plugins
from motorde.core.errors import UserError

if TYPE_CHECKING:  # the report's document (and pandas with it) is loaded where a report is built:
    from motorde.analysis.report_doc import Section  # a plugin registering a section needs neither

SECTIONS: plugins.Registry = plugins.Registry("section")


def register_section(name: str, build: Callable) -> None:
    """Add report section ``name``; UserError if ``build`` is not callable or the name is taken."""
    if not callable(build):
        raise UserError(f"report section {name!r}: build is not callable")
    SECTIONS.register(name, build)


def build_sections(experiments: dict, figures: Path, warnings: list[str]) -> list[Section]:
    """Every registered section for ``experiments``, in registration order; a section that fails
    (raises, or returns something else than Sections) is left out with a warning."""
    from motorde.analysis.report_doc import Section

    plugins.load_entry_points()
    out: list[Section] = []
    for name, build in SECTIONS.items():
        who = plugins.owner("section", name) or plugins.SESSION
        try:
            made = build(experiments, figures)
        except Exception as exc:  # noqa: BLE001 - a plugin's code: its failure is a warning, not the report's end
            first = str(exc).strip().splitlines()
            warnings.append(f"report section {name} (plugin {who}) raised {type(exc).__name__}"
                            + (f": {first[0]}" if first else "") + "; left out")
            continue
        made = [] if made is None else [made] if isinstance(made, Section) else list(made)
        if not all(isinstance(s, Section) for s in made):
            warnings.append(f"report section {name} (plugin {who}) returned something other than Sections; left out")
            continue
        out += made
    return out
