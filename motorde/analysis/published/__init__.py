"""The papers' published values, stored as data files beside this module.

``dcm_tables.yaml`` holds Tables 2-8 of the DC-motor paper exactly as printed (garbled rows are
flagged, never corrected; reading note 15). Report code reads values only through this module.
The CVT paper's tables are design data the experiments read, so they live below them, in
:mod:`motorde.problems.data`.
"""
from __future__ import annotations

from functools import lru_cache
from importlib import resources

import yaml

PERFORMANCE_TABLES = ("table2", "table3", "table4", "table5")
WILCOXON_TABLES = ("table6", "table7", "table8")


@lru_cache(maxsize=None)
def load_tables(name: str = "dcm_tables") -> dict:
    """The parsed YAML file ``<name>.yaml`` of this package."""
    text = resources.files(__name__).joinpath(f"{name}.yaml").read_text(encoding="utf-8")
    return yaml.safe_load(text)


def dcm() -> dict:
    return load_tables("dcm_tables")


def performance_table(table: str) -> dict:
    """Table 2-5: ``{experiment, caption, rows: [...]}``; rows carry variant, mean, std, best, worst."""
    return dcm()["performance"][table]


def wilcoxon_table(table: str) -> dict:
    """Table 6-8: ``{first, caption, rows: [{variant, against, r_plus, r_minus, p (text)}]}``."""
    return dcm()["wilcoxon"][table]


def performance_row(table: str, variant: str, algorithm: str | None = None) -> dict | None:
    for row in performance_table(table)["rows"]:
        if row["variant"] == variant and (algorithm is None or row.get("algorithm", algorithm) == algorithm):
            return row
    return None


def table_for_experiment(experiment: str) -> str | None:
    """Which of Tables 2-5 publishes ``experiment`` (exp1 -> table2, ...)."""
    for name in PERFORMANCE_TABLES:
        if performance_table(name)["experiment"] == experiment:
            return name
    return None


def n_runs() -> int:
    return int(dcm()["n_runs"])


def flag_meaning(flag: str) -> str:
    return dcm()["flag_meanings"].get(flag, flag)
