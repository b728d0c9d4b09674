"""The fidelity score: how close a results set is to the DC-motor paper, in four numbers.

Definitions (docs/statistics.md, "Fidelity score"):

  log_ratio   median over the rows of Tables 2-5 of |log(ours / paper)| of mean(|e|); 0 is
              exact, log 2 = 0.69 is a factor of 2 either way. Rows flagged as garbled in the
              source are left out (flags in GARBLED_FLAGS: a misspelt label leaves the numbers
              intact and is kept), and so are rows without a finite value on both sides.
  spearman    per table, Spearman's rank correlation between our and the paper's mean(|e|)
              over the same rows (average ranks for ties): +1 = the same variant order.
  nds_ratio   median over the rows with a published mean(NDS) (Table 2) of ours / paper.
  claims      the number of claims C1-C6 whose verdict is "reproduced" (and "partly").

Every component is computed from what is present: a table whose experiment is missing adds no
rows and has no Spearman value (NaN), and the ``rows`` count says how many rows each number rests on.
A component resting on fewer than ``MIN_ROWS`` (4) rows is not computed (NaN): a rank
correlation of 2 or 3 rows is +-1 or a coarse step, not a measurement (Table 5, with its two
rows, never has one; its order is the readings study's ``hold_t5_order``).
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from motorde.analysis import published
from motorde.analysis.tables import Table

GARBLED_FLAGS = frozenset({"name_missing", "best_above_worst", "std_garbled"})
CLAIMS = tuple(f"C{i}" for i in range(1, 7))
MIN_ROWS = 4  # a component on fewer rows is not computed


def ranks(x: np.ndarray) -> np.ndarray:
    """1-based ranks of x (n,), ties given the mean of the ranks they span."""
    x = np.asarray(x, float)
    order = np.argsort(x, kind="stable")
    r = np.empty(x.size)
    sx = x[order]
    i = 0
    while i < x.size:
        j = i
        while j + 1 < x.size and sx[j + 1] == sx[i]:
            j += 1
        r[order[i:j + 1]] = 0.5 * (i + j) + 1.0
        i = j + 1
    return r


def spearman(a, b) -> float:
    """Spearman's rho of two equal-length samples: Pearson's r of their ranks (NaN below 2
    points or when either side is constant)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if a.size < 2:
        return float("nan")
    ra, rb = ranks(a) - (a.size + 1) / 2.0, ranks(b) - (b.size + 1) / 2.0
    den = math.sqrt(float(ra @ ra) * float(rb @ rb))
    return float(ra @ rb) / den if den > 0 else float("nan")


def _rows(summaries: dict) -> list[dict]:
    """One record per published row of Tables 2-5: ours and the paper's mean and mean_nds."""
    out = []
    for tname in published.PERFORMANCE_TABLES:
        pub = published.performance_table(tname)
        for r in pub["rows"]:
            alg = r.get("algorithm", pub.get("algorithm", "mde"))
            s = summaries.get((pub["experiment"], alg, r["variant"]))
            out.append({"table": tname, "variant": r["variant"], "paper": r.get("mean"),
                        "ours": s.mean if s is not None and s.n_runs else float("nan"),
                        "nds_paper": r.get("mean_nds"),
                        "nds_ours": s.mean_nds if s is not None and s.n_runs else float("nan"),
                        "garbled": bool(set(r.get("flags") or []) & GARBLED_FLAGS)})
    return out


def _usable(ours, paper) -> bool:
    return isinstance(paper, (int, float)) and paper > 0 and np.isfinite(ours) and ours > 0


def score(summaries: dict, claim_rows: list[dict]) -> dict:
    """The fidelity score of a results set (module docstring). ``summaries``: {(experiment,
    algorithm, variant): Summary} of the report's Tables 2-5; ``claim_rows``: claims.evaluate rows."""
    from motorde.analysis.claims import PARTLY, REPRODUCED, REVERSED, is_tested

    rows = _rows(summaries)
    used = [r for r in rows if not r["garbled"] and _usable(r["ours"], r["paper"])]
    logs = [abs(math.log(r["ours"] / r["paper"])) for r in used]
    rho = {}
    for tname in published.PERFORMANCE_TABLES:
        t = [r for r in used if r["table"] == tname]
        rho[tname] = (spearman([r["ours"] for r in t], [r["paper"] for r in t]) if len(t) >= MIN_ROWS
                      else float("nan"), len(t))
    nds = [r["nds_ours"] / r["nds_paper"] for r in rows if _usable(r["nds_ours"], r["nds_paper"])]
    verdicts = {r["claim"]: r["verdict"] for r in claim_rows if r.get("claim") in CLAIMS}
    return {
        "log_ratio": (float(np.median(logs)) if len(logs) >= MIN_ROWS else float("nan"), len(logs)),
        "spearman": rho,
        "nds_ratio": (float(np.median(nds)) if len(nds) >= MIN_ROWS else float("nan"), len(nds)),
        "claims_reproduced": sum(v == REPRODUCED for v in verdicts.values()),
        "claims_partly": sum(v == PARTLY for v in verdicts.values()),
        "claims_reversed": sum(v == REVERSED for v in verdicts.values()),
        "claims_tested": sum(is_tested(v) for v in verdicts.values()),
        "garbled_left_out": sum(r["garbled"] for r in rows),
    }


def fidelity_frame(sc: dict) -> pd.DataFrame:
    """The score as a table: component, value, rows it rests on, what the value means."""
    lr, n = sc["log_ratio"]
    few = f"fewer than {MIN_ROWS} rows: not computed"
    recs = [{"component": "median |log(ours/paper)| of mean(|e|), Tables 2-5", "value": lr, "rows": n,
             "meaning": f"0 = exact; x{math.exp(lr):.2f} typical factor either way; "
                        f"{sc['garbled_left_out']} garbled paper row(s) left out" if np.isfinite(lr) else few}]
    for tname, (rho, m) in sc["spearman"].items():
        recs.append({"component": f"Spearman rho of the variant order, Table {tname[5:]}", "value": rho, "rows": m,
                     "meaning": "+1 = the paper's order, -1 = reversed" if m >= MIN_ROWS else few})
    nr, nn = sc["nds_ratio"]
    recs.append({"component": "median ours/paper of mean(NDS)", "value": nr, "rows": nn,
                 "meaning": "1 = the paper's front sizes" if nn >= MIN_ROWS else few})
    recs.append({"component": "claims C1-C6 reproduced", "value": float(sc["claims_reproduced"]), "rows": 6,
                 "meaning": f"{sc['claims_partly']} partly, {sc['claims_reversed']} reversed; "
                            f"{sc['claims_tested']} of 6 tested"})
    return pd.DataFrame(recs, columns=["component", "value", "rows", "meaning"])


def fidelity_table(summaries: dict, claim_rows: list[dict]) -> Table:
    """The report's ``fidelity`` table (tables/fidelity.*, REPORT.md, `motorde stats`)."""
    return Table("fidelity", "Fidelity score against the DC-motor paper", fidelity_frame(score(summaries, claim_rows)),
                 ["Definitions: docs/statistics.md, 'Fidelity score'."])
