"""The report as data: sections of text, tables and figures, rendered to REPORT.md here and to
index.html by :mod:`motorde.analysis.html_report`, so both always show the same content.

Text is a small Markdown subset (``code``, **bold**, _italic_, [links](target), "- " list items);
tables are :class:`motorde.analysis.tables.Table`; figures are PNG paths inside the report folder.
Names from the data (experiments, variants, warnings) go into text through
:func:`~motorde.analysis.tables.md_text` or :func:`~motorde.analysis.tables.md_code`, headings
and table cells always, so nothing in a name is live markup in REPORT.md or index.html.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from urllib.parse import quote

from motorde.analysis.tables import Table, md_code, md_text, to_markdown


@dataclass
class Figure:
    path: Path               # the PNG (a PDF of the same stem sits beside it)
    caption: str = ""


@dataclass
class Section:
    title: str
    text: list[str] = field(default_factory=list)        # paragraphs / "- " list items, Markdown subset
    tables: list[Table] = field(default_factory=list)
    figures: list[Figure] = field(default_factory=list)
    children: list["Section"] = field(default_factory=list)
    anchor: str = ""

    def __post_init__(self) -> None:
        if not self.anchor:
            self.anchor = slug(self.title)


@dataclass
class Document:
    title: str
    sections: list[Section]
    root: Path               # the report folder; figure paths are written relative to it


def slug(text: str) -> str:
    """GitHub's heading anchors: lower case, punctuation dropped, spaces to '-'."""
    s = re.sub(r"[^\w\- ]", "", text.strip().lower())
    return s.replace(" ", "-")


def _md_section(sec: Section, depth: int, root: Path) -> list[str]:
    md = [f"{'#' * depth} {md_text(sec.title)}", ""]
    for i, para in enumerate(sec.text):
        md.append(para)
        nxt = sec.text[i + 1] if i + 1 < len(sec.text) else ""
        if not (para.startswith("- ") and nxt.startswith("- ")):  # a list's items stay together
            md.append("")
    for t in sec.tables:
        md += [to_markdown(t), ""]
    for f in sec.figures:
        rel = f.path.relative_to(root).as_posix()
        md += [f"![{md_text(f.path.stem)}]({quote(rel, safe='/')})", "", md_code(rel) + " (also `.pdf`)"
               + (f": {f.caption}" if f.caption else ""), ""]
    for child in sec.children:
        md += _md_section(child, depth + 1, root)
    return md


def to_markdown_document(doc: Document) -> str:
    md = [f"# {md_text(doc.title)}", ""]
    for sec in doc.sections:
        md += _md_section(sec, 2, doc.root)
    while md and md[-1] == "":
        md.pop()
    return "\n".join(md) + "\n"


def write_markdown(doc: Document, path: Path) -> Path:
    path.write_text(to_markdown_document(doc), encoding="utf-8")
    return path
