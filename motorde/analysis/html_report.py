"""index.html: the report document (:mod:`motorde.analysis.report_doc`) as one self-contained page.

Rendered with jinja2 (``templates/report.html.j2``, autoescaped). Figures are embedded as base64
PNG data, every table sorts by a click on its header (numbers by value, through ``data-v``), and
long cells such as a claim's evidence sit in a <details> element, one click away.
"""
from __future__ import annotations

import base64
import math
import re
from pathlib import Path

import numpy as np
from jinja2 import Environment, PackageLoader, select_autoescape
from markupsafe import Markup, escape

from motorde.analysis.report_doc import Document, Section
from motorde.analysis.tables import Table, fmt

FOLD_COLUMNS = {"ours", "explanation", "statement", "reasons"}  # long text: folded behind a click
# an evidence cell naming a report file links to that table or figure on the page
_TARGET = re.compile(r"^(tables|figures)/([\w.\-]+)\.(csv|png)$")
FOLD_AT = 90  # characters; shorter cells are shown as they are

_INLINE = [
    (re.compile(r"`([^`]+)`"), r"<code>\1</code>"),
    (re.compile(r"\*\*([^*]+)\*\*"), r"<strong>\1</strong>"),
    (re.compile(r"(?<![\w/])_([^_]+)_(?![\w/])"), r"<em>\1</em>"),
]
_LINK = re.compile(r"\[([^\]]+)\]\(([^)\s]+)\)")
# a backslash escape of the Markdown subset (tables.md_text writes them into names from the data)
_ESCAPED = re.compile(r"\\([\\`*_\[\]()<>&|#!~])")
_SCHEME = re.compile(r"^[A-Za-z][A-Za-z0-9+.-]*:")


def safe_href(url: str) -> bool:
    """Whether a link target may be live in the page: http(s), or relative (a path or #anchor).
    Any other scheme (javascript:, data:, file:, ...) and network-path forms (//host) are not."""
    if url.startswith(("//", "/\\", "\\")):
        return False
    m = _SCHEME.match(url)
    return m is None or m.group(0).lower() in ("http:", "https:")


def inline(text: str) -> Markup:
    """The Markdown subset of report text as HTML; the text itself is escaped first. Backslash
    escapes stay literal characters, and a link whose target is not http(s) or relative is shown
    as text, not made a link."""
    keep: list[str] = []

    def hold(ch: str) -> str:
        keep.append(ch)
        return f"\x00{len(keep) - 1}\x00"

    raw = _ESCAPED.sub(lambda m: hold(m.group(1)), str(text).replace("\x00", ""))
    out = str(escape(raw))
    for pat, rep in _INLINE:
        out = pat.sub(rep, out)

    def link(m: re.Match) -> str:
        target = str(Markup(m.group(2)).unescape())
        if not safe_href(target):
            return m.group(0)
        return f'<a href="{escape(target)}">{m.group(1)}</a>'

    out = _LINK.sub(link, out)
    out = re.sub("\x00(\\d+)\x00", lambda m: str(escape(keep[int(m.group(1))])), out)
    return Markup(out)


def _sort_value(v) -> str:
    if isinstance(v, (bool, np.bool_)):
        return str(int(v))
    if isinstance(v, (int, float, np.integer, np.floating)):
        x = float(v)
        if math.isnan(x):
            return ""
        return "1e308" if x == math.inf else ("-1e308" if x == -math.inf else repr(x))
    return ""


def _anchors(sections) -> set[str]:
    out = set()
    for sec in sections:
        out |= {f"table-{t.name}" for t in sec.tables}
        out |= {f"figure-{f.path.stem}" for f in sec.figures if Path(f.path).exists()}
        out |= _anchors(sec.children)
    return out


def table_view(t: Table, anchors: set[str] = frozenset()) -> dict:
    cols = [str(c) for c in t.frame.columns]
    rows = []
    for rec in t.frame.astype(object).itertuples(index=False, name=None):
        cells = []
        for c, v in zip(cols, rec):
            text = fmt(v)
            m = _TARGET.match(text) if c.lower() == "evidence" else None
            target = (f"table-{m.group(2)}" if m.group(1) == "tables" else f"figure-{m.group(2)}") if m else ""
            href = f"#{target}" if target in anchors else ""
            cells.append({"text": text, "v": _sort_value(v), "href": href,
                          "fold": c.lower() in FOLD_COLUMNS and len(text) > FOLD_AT})
        rows.append(cells)
    return {"name": t.name, "title": t.title, "columns": cols, "rows": rows, "notes": [inline(n) for n in t.notes]}


def _png(path: Path) -> str:
    return "data:image/png;base64," + base64.b64encode(Path(path).read_bytes()).decode("ascii")


def section_view(sec: Section, depth: int, anchors: set[str] = frozenset()) -> dict:
    items = []
    for para in sec.text:
        items.append({"li": para.startswith("- "), "html": inline(para[2:] if para.startswith("- ") else para)})
    return {"title": sec.title, "anchor": sec.anchor, "depth": min(depth, 6), "text": items,
            "tables": [table_view(t, anchors) for t in sec.tables],
            "figures": [{"src": _png(f.path), "name": f.path.stem, "caption": f.caption} for f in sec.figures
                        if Path(f.path).exists()],
            "children": [section_view(c, depth + 1, anchors) for c in sec.children]}


def render(doc: Document) -> str:
    env = Environment(loader=PackageLoader("motorde.analysis", "templates"), autoescape=select_autoescape(["j2", "html"]),
                      trim_blocks=True, lstrip_blocks=True, keep_trailing_newline=True)
    tpl = env.get_template("report.html.j2")
    anchors = _anchors(doc.sections)
    return tpl.render(title=doc.title, sections=[section_view(s, 2, anchors) for s in doc.sections])


def write_html(doc: Document, path: Path) -> Path:
    path.write_text(render(doc), encoding="utf-8")
    return path
