"""Every claim verdict and every Table 2-8 statistic of two results folders, side by side.

Issue 26 changed the DE index sampler (``optimiser.index_sampler``: argsort before, sequential
now). Both samplers draw the same distribution, so regenerating the results changes every MDE
run's random stream and nothing else: a free test of how much each verdict and each statistic owes
to one particular stream at 30 seeds. :func:`compare` builds the statistics report of each folder
(``report.build_report``, without figures, into a scratch folder: neither results folder is
written) and lines the two up:

- claims (``claims.csv``): the verdict of every claim, old and new; a changed verdict is a flip,
  and a claim that flips under a new stream alone is fragile;
- Tables 2-5 (``table2_exp1`` .. ``table5_exp4``): per variant, mean, std, best, worst, mean_nds and
  the diverged runs; a statistic flips when it moves to the other side of the paper's value, and
  the variant's rank by mean is shown, since claim C5 rests on it;
- Tables 6-8 (``table6_wilcoxon`` .. ``table8_wilcoxon``): per comparison, R+, R- and p; a row
  flips when the winner changes (R+ > R- against R+ < R-) or p crosses the level of the claim
  the row belongs to (``claims.ALPHA``: C1, C2, C3, C4).

``python scripts/stream_robustness.py OLD NEW --into docs/reproduction.md`` (``make
stream-robustness``) writes the Markdown between the two ``MARKERS`` of that file.
"""
from __future__ import annotations

import math
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from motorde.core.errors import UserError

STAT_TABLES = ("table2_exp1", "table3_exp2", "table4_exp3", "table5_exp4")
TEST_TABLES = ("table6_wilcoxon", "table7_wilcoxon", "table8_wilcoxon")
STATS = ("mean", "std", "best", "worst", "mean_nds")
MARKERS = ("<!-- stream-robustness:begin -->", "<!-- stream-robustness:end -->")
FLIP = "**flip**"


@dataclass
class Folder:
    """The report tables of one results folder: claims and Tables 2-8 (None where absent)."""

    path: Path
    claims: pd.DataFrame | None
    tables: dict[str, pd.DataFrame | None]


def load(results_dir: Path, n_boot: int = 2000) -> Folder:
    """Build ``results_dir``'s report without figures in a scratch folder and read its tables."""
    results_dir = Path(results_dir)
    if not results_dir.is_dir():
        raise UserError(f"results folder {results_dir}: not a folder; allowed: a folder of `motorde run` results")
    from motorde.analysis.report import build_report  # matplotlib and the statistics: only when used

    scratch = Path(tempfile.mkdtemp(prefix="motorde-stream-"))
    try:
        build_report(results_dir, scratch / "report", n_boot=n_boot, figures=False, force=True)
        tables = scratch / "report" / "tables"

        def read(name: str) -> pd.DataFrame | None:
            p = tables / f"{name}.csv"
            return pd.read_csv(p) if p.is_file() else None

        return Folder(results_dir, read("claims"), {n: read(n) for n in STAT_TABLES + TEST_TABLES})
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def _num(v) -> float:
    try:
        return float(v)
    except (TypeError, ValueError):
        return math.nan


def _fmt(v, digits: int = 4) -> str:
    """A statistic to ``digits`` significant digits; ``digits`` 0: a count."""
    x = _num(v)
    if math.isnan(x):
        return "—"
    if digits == 0:
        return f"{x:.0f}"
    if x != 0 and (abs(x) < 1e-3 or abs(x) >= 1e5):
        return f"{x:.2g}"
    return f"{x:.{digits}g}" if abs(x) >= 1 else f"{x:.{digits}f}"


def _side(ours, paper) -> int | None:
    """+1 above the paper's value, -1 below, 0 equal, None when either is missing."""
    a, b = _num(ours), _num(paper)
    if math.isnan(a) or math.isnan(b):
        return None
    return (a > b) - (a < b)


def claim_rows(old: Folder, new: Folder) -> list[dict]:
    """One row per claim of either folder: paper, claim, statement, verdict old/new, flip."""
    def by_key(df):
        return {} if df is None else {(r["paper"], r["claim"]): r for r in df.to_dict("records")}

    o, n = by_key(old.claims), by_key(new.claims)
    rows = []
    for key in list(o) + [k for k in n if k not in o]:
        a, b = o.get(key, {}), n.get(key, {})
        va, vb = a.get("verdict", "absent"), b.get("verdict", "absent")
        rows.append({"paper": key[0], "claim": key[1], "statement": a.get("statement", b.get("statement", "")),
                     "old": va, "new": vb, "compared": bool(a) and bool(b),
                     "flip": bool(a) and bool(b) and va != vb})  # a claim of one folder only is no flip
    return rows


def stat_rows(name: str, old: Folder, new: Folder) -> list[dict]:
    """Table 2-5 ``name``: per variant, each statistic old/new, whether it crossed the paper's value,
    and the variant's rank by mean (1 = lowest mean |e|) old/new."""
    a, b = old.tables.get(name), new.tables.get(name)
    if a is None and b is None:
        return []
    a = a if a is not None else pd.DataFrame(columns=["variant"])
    b = b if b is not None else pd.DataFrame(columns=["variant"])
    ra = a.set_index("variant")["mean"].rank(method="min") if len(a) else pd.Series(dtype=float)
    rb = b.set_index("variant")["mean"].rank(method="min") if len(b) else pd.Series(dtype=float)
    ia, ib = a.set_index("variant"), b.set_index("variant")
    rows = []
    for var in list(ia.index) + [v for v in ib.index if v not in ia.index]:
        ro, rn = (ia.loc[var].to_dict() if var in ia.index else {}), (ib.loc[var].to_dict() if var in ib.index else {})
        row = {"variant": var, "rank": (ra.get(var), rb.get(var)),
               "diverged": (ro.get("diverged"), rn.get("diverged"))}
        for s in STATS:
            paper = ro.get(f"{s} (paper)", rn.get(f"{s} (paper)"))
            so, sn = _side(ro.get(s), paper), _side(rn.get(s), paper)
            row[s] = (ro.get(s), rn.get(s), so is not None and sn is not None and so != sn)
        rows.append(row)
    return rows


def _alpha(table: str, comparison: str) -> float | None:
    from motorde.analysis.claims import ALPHA

    if table == "table6_wilcoxon":
        return ALPHA.get("C1")
    if table == "table7_wilcoxon":
        return ALPHA.get("C2")
    if comparison.endswith(":nsga2"):
        return ALPHA.get("C3")
    if comparison.endswith(":pso"):
        return ALPHA.get("C4")
    return None


def test_rows(name: str, old: Folder, new: Folder) -> list[dict]:
    """Table 6-8 ``name``: per comparison, R+, R-, p old/new and whether it flips (winner, or p
    on the other side of its claim's level)."""
    a, b = old.tables.get(name), new.tables.get(name)
    if a is None and b is None:
        return []
    ia = a.set_index("comparison") if a is not None else pd.DataFrame()
    ib = b.set_index("comparison") if b is not None else pd.DataFrame()
    rows = []
    for comp in list(ia.index) + [c for c in ib.index if c not in ia.index]:
        ro = ia.loc[comp].to_dict() if comp in ia.index else {}
        rn = ib.loc[comp].to_dict() if comp in ib.index else {}
        alpha = _alpha(name, comp)

        def state(r):
            rp, rm, p = _num(r.get("R+")), _num(r.get("R-")), _num(r.get("p"))
            if math.isnan(p):
                return None
            return ((rp > rm) - (rp < rm), None if alpha is None else p < alpha)

        so, sn = state(ro), state(rn)
        rows.append({"comparison": comp, "alpha": alpha, "R+": (ro.get("R+"), rn.get("R+")),
                     "R-": (ro.get("R-"), rn.get("R-")), "p": (ro.get("p"), rn.get("p")),
                     "flip": so is not None and sn is not None and so != sn})
    return rows


def _pair(pair, digits: int = 4) -> str:
    a, b = (_fmt(v, digits) for v in pair)
    return a if a == b else f"{a} → {b}"


def _rank(pair) -> str:
    a, b = (("—" if math.isnan(_num(v)) else str(int(_num(v)))) for v in pair)
    return a if a == b else f"{a} → {b}"


def markdown(old: Folder, new: Folder, old_label: str = "old stream", new_label: str = "new stream") -> str:
    """The side-by-side report (Markdown)."""
    claims = claim_rows(old, new)
    fragile = [f"{r['paper']} {r['claim']}" for r in claims if r["flip"]]
    out = [f"Old: `{old.path}` ({old_label}); new: `{new.path}` ({new_label}). A cell shows old → new "
           "where they differ.", ""]
    n_flip_stats = n_stats = n_flip_tests = n_tests = 0
    stat_tables = {name: stat_rows(name, old, new) for name in STAT_TABLES}
    test_tables = {name: test_rows(name, old, new) for name in TEST_TABLES}
    for rows in stat_tables.values():
        for r in rows:
            n_stats += len(STATS)
            n_flip_stats += sum(r[s][2] for s in STATS)
    for rows in test_tables.values():
        n_tests += len(rows)
        n_flip_tests += sum(r["flip"] for r in rows)
    compared = [r for r in claims if r["compared"]]
    alone = [f"{r['paper']} {r['claim']}" for r in claims if not r["compared"]]
    out.append(f"**{len(compared) - len(fragile)} of {len(compared)} claim verdicts are the same under both streams**"
               + (f"; fragile (the verdict flips under a new stream alone): {', '.join(fragile)}." if fragile
                  else "; none flips.")
               + (f" Not compared (in one folder only): {', '.join(alone)}." if alone else ""))
    out.append(f"Tables 2-5: {n_flip_stats} of {n_stats} statistics cross the paper's value. "
               f"Tables 6-8: {n_flip_tests} of {n_tests} comparisons change winner or significance.")
    out += ["", "**Claims**", "", "| paper | claim | statement | verdict (old) | verdict (new) | |",
            "|---|---|---|---|---|---|"]
    for r in claims:
        out.append(f"| {r['paper']} | {r['claim']} | {r['statement']} | {r['old']} | {r['new']} | "
                   f"{FLIP if r['flip'] else ''} |")
    for name, rows in stat_tables.items():
        if not rows:
            continue
        out += ["", f"**{name}** (a statistic marked {FLIP} moved to the other side of the paper's value; "
                "rank: by mean, 1 = lowest)", "",
                "| variant | " + " | ".join(STATS) + " | diverged | rank |", "|---" * (len(STATS) + 3) + "|"]
        for r in rows:
            cells = [_pair(r[s][:2]) + (f" {FLIP}" if r[s][2] else "") for s in STATS]
            out.append(f"| {r['variant']} | " + " | ".join(cells) + f" | {_pair(r['diverged'], 0)} | {_rank(r['rank'])} |")
    for name, rows in test_tables.items():
        if not rows:
            continue
        out += ["", f"**{name}** (level: the claim's; {FLIP}: the winner or the decision at that level changed)", "",
                "| comparison | level | R+ | R- | p | |", "|---|---|---|---|---|---|"]
        for r in rows:
            level = "—" if r["alpha"] is None else f"{r['alpha']:g}"
            out.append(f"| {r['comparison']} | {level} | {_pair(r['R+'], 0)} | {_pair(r['R-'], 0)} | "
                       f"{_pair(r['p'], 2)} | {FLIP if r['flip'] else ''} |")
    return "\n".join(out) + "\n"


def write_into(doc: Path, text: str) -> None:
    """Replace what lies between ``MARKERS`` in ``doc`` by ``text`` (UserError if they are missing)."""
    doc = Path(doc)
    body = doc.read_text()
    begin, end = MARKERS
    i, j = body.find(begin), body.find(end)
    if i < 0 or j < i:
        raise UserError(f"--into {doc}: lacks the markers {begin} ... {end}; allowed: a file that has both, in order")
    doc.write_text(body[:i + len(begin)] + "\n" + text + body[j:])


def compare(old_dir: Path, new_dir: Path, n_boot: int = 2000, old_label: str = "old stream",
            new_label: str = "new stream") -> str:
    """:func:`markdown` of two results folders."""
    return markdown(load(old_dir, n_boot), load(new_dir, n_boot), old_label, new_label)
