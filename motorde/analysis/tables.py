"""The one writer of report tables (DC-motor and CVT): the same table as .csv (full precision),
.md and .tex (formatted to ``Table.digits`` significant digits)."""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

FORMATS = ("csv", "md", "tex")


@dataclass
class Table:
    name: str                 # file stem, e.g. "table2_exp1"
    title: str
    frame: pd.DataFrame
    notes: list[str] = field(default_factory=list)
    digits: int = 4           # significant digits of the md/tex cells (the csv keeps full precision)


def fmt(value, digits: int = 4) -> str:
    """A cell for md/tex: 4 significant digits, ints as ints, inf/NaN spelt out, '' for None."""
    if value is None:
        return ""
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        v = float(value)
        if math.isnan(v):
            return "–"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        if v == int(v) and abs(v) < 1e6:
            return str(int(v))
        if v != 0 and (abs(v) < 1e-3 or abs(v) >= 1e5):
            return f"{v:.{digits - 1}e}"
        return f"{v:.{digits}g}"
    return str(value)


def _cells(frame: pd.DataFrame, digits: int = 4) -> list[list[str]]:
    return [[fmt(v, digits) for v in row] for row in frame.astype(object).itertuples(index=False, name=None)]


def visible(text: str) -> str:
    """``text`` on one line: control characters (a newline in a name) as their backslash escapes."""
    return "".join(ch if ch.isprintable() else repr(ch)[1:-1] for ch in str(text))


_ASCII_PUNCT = set("!\"#$%&'()*+,-./:;<=>?@[\\]^_`{|}~")


def _md_live(s: str, i: int) -> bool:
    """Whether ``s[i]`` could start Markdown markup or raw HTML where it stands (CommonMark and
    GitHub's rules, taken on the safe side): a backtick or a backslash before punctuation always;
    ``*`` or ``_`` that could open emphasis (followed by a non-space, ``_`` not inside a word);
    ``<`` opening a tag, comment or autolink; ``&`` opening an entity; ``]`` closing a link text
    or image (followed by ``(``, ``[`` or ``:``). Other characters read as they are, so text
    without markup (``p < 0.001``, ``[0, 36] V``, ``random/*``) is written unchanged."""
    ch, nxt = s[i], s[i + 1] if i + 1 < len(s) else ""
    prev = s[i - 1] if i else ""
    if ch == "`":
        return True
    if ch == "\\":
        return nxt in _ASCII_PUNCT
    if ch == "*":
        return bool(nxt) and not nxt.isspace()
    if ch == "_":
        return bool(nxt) and not nxt.isspace() and not prev.isalnum()
    if ch == "<":
        return bool(nxt) and (nxt.isalpha() or nxt in "/!?")
    if ch == "&":
        return bool(nxt) and (nxt.isalpha() or nxt == "#")
    if ch == "]":
        return bool(nxt) and nxt in "([:"
    return False


def md_text(text: str) -> str:
    """A name or other text from the data, for Markdown (REPORT.md, COMPARE.md): every character
    that could start markup or raw HTML there is backslash-escaped (:func:`_md_live`) and control
    characters are shown as escapes, so the text reads as typed and nothing in it is live (a
    ``<script>`` or ``[x](javascript:...)`` in an experiment name stays text, also in a viewer
    that renders HTML)."""
    s = visible(text)
    return "".join("\\" + ch if _md_live(s, i) else ch for i, ch in enumerate(s))


def md_code(text: str) -> str:
    """``text`` as a Markdown code span (inert by nature); a backtick in it would end the span."""
    return "`" + visible(text).replace("`", "'") + "`"


def md_cell(text: str) -> str:
    """A table cell: :func:`md_text` and ``|`` escaped, so a cell never splits its row."""
    return md_text(text).replace("|", "\\|")


def to_markdown(table: Table, heading: bool = True) -> str:
    cols = [str(c) for c in table.frame.columns]
    esc = md_cell
    lines = [f"**{md_text(table.title)}**", ""] if heading else []
    lines.append("| " + " | ".join(esc(c) for c in cols) + " |")
    lines.append("|" + "|".join("---" for _ in cols) + "|")
    for row in _cells(table.frame, table.digits):
        lines.append("| " + " | ".join(esc(c) for c in row) + " |")
    if table.frame.empty:
        lines.append("| " + " | ".join("" for _ in cols) + " |")
    for note in table.notes:
        lines += ["", f"_{note}_"]
    return "\n".join(lines) + "\n"


_TEX = {"\\": r"\textbackslash{}", "&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#", "_": r"\_",
        "{": r"\{", "}": r"\}", "~": r"\textasciitilde{}", "^": r"\textasciicircum{}", "–": "--",
        "≤": r"$\leq$", "−": "-", "±": r"$\pm$", "|": r"\textbar{}"}


def tex_escape(text: str) -> str:
    return "".join(_TEX.get(ch, ch) for ch in str(text))


def to_latex(table: Table) -> str:
    cols = list(table.frame.columns)
    spec = "l" + "r" * (len(cols) - 1)
    lines = [r"\begin{table}[htbp]", r"\centering", f"\\caption{{{tex_escape(table.title)}}}",
             f"\\label{{tab:{tex_escape(table.name)}}}", r"\small", f"\\begin{{tabular}}{{{spec}}}",
             r"\hline", " & ".join(tex_escape(c) for c in cols) + r" \\", r"\hline"]
    for row in _cells(table.frame, table.digits):
        lines.append(" & ".join(tex_escape(c) for c in row) + r" \\")
    lines += [r"\hline", r"\end{tabular}"]
    for note in table.notes:
        lines.append(f"\\par\\footnotesize {tex_escape(note)}")
    lines.append(r"\end{table}")
    return "\n".join(lines) + "\n"


def write_table(table: Table, out_dir: Path) -> dict[str, Path]:
    """Write ``<out_dir>/<name>.{csv,md,tex}``; returns the paths by format. The name (it may come
    from an experiment's folder name) is made a plain file name inside ``out_dir``."""
    from motorde.core.names import file_slug, inside

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    stem = file_slug(table.name)
    paths = {fmt_: inside(out_dir, f"{stem}.{fmt_}") for fmt_ in FORMATS}
    table.frame.to_csv(paths["csv"], index=False)
    paths["md"].write_text(to_markdown(table), encoding="utf-8")
    paths["tex"].write_text(to_latex(table), encoding="utf-8")
    return paths


def compact_seeds(seeds) -> str:
    """[0, 1, 2, 5, 7, 8] -> '0-2, 5, 7-8'."""
    s = sorted(set(int(x) for x in seeds))
    parts, i = [], 0
    while i < len(s):
        j = i
        while j + 1 < len(s) and s[j + 1] == s[j] + 1:
            j += 1
        parts.append(str(s[i]) if i == j else f"{s[i]}-{s[j]}")
        i = j + 1
    return ", ".join(parts)
