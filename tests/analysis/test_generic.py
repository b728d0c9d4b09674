"""The report of any family (analysis/generic.py): which experiments it takes, the metrics it
summarises (the family's, else every numeric column), and which arrays are time series."""
from __future__ import annotations

import numpy as np
import pandas as pd
from motorde.analysis import generic
from motorde.analysis.results import Experiment


def experiment(family: str, rows: list[dict], tmp_path) -> Experiment:
    df = pd.DataFrame(rows)
    return Experiment("e", tmp_path, df, {"family": family})


RUNS = [{"algorithm": "mde", "variant": v, "seed": s, "mean_abs_error": e, "max_abs_error": 2 * e, "mean_nds": n,
         "n_evaluations": 100, "diverged": False, "wall_seconds": 0.1, "run_key": f"k{v}{s}"}
        for v, s, e, n in [("a", 0, 1.0, 2.0), ("a", 1, 3.0, np.nan), ("a", 2, 2.0, 4.0), ("b", 0, 5.0, 1.0)]]


def test_the_online_family_names_its_metrics_and_arrays(tmp_path):
    exp = experiment("online", RUNS, tmp_path)
    info = generic.family_info(exp)
    # the family's METRICS that these runs have, in its order
    assert info.metrics == ("mean_abs_error", "max_abs_error", "mean_nds", "n_evaluations")
    assert info.arrays["e"] == "tracking error r - x_out"
    assert generic.is_generic(exp) and generic.primary_metric(exp) == "mean_abs_error"


def test_a_family_unknown_here_summarises_every_numeric_column(tmp_path):
    rows = [{**r, "loss": r["mean_abs_error"] + 1} for r in RUNS]
    exp = experiment("no_such_family_here", rows, tmp_path)
    metrics = generic.family_info(exp).metrics
    assert metrics[0] == "mean_abs_error" and "loss" in metrics
    assert not {"seed", "wall_seconds", "diverged", "run_key"} & set(metrics)
    assert generic.is_generic(exp)


def test_the_paper_families_are_not_generic(tmp_path):
    for family in ("dc_motor", "cvt", "benchmarks"):
        assert not generic.is_generic(experiment(family, RUNS, tmp_path))


def test_the_metrics_table_gives_median_and_iqr_of_the_finite_values(tmp_path):
    table = generic.metrics_table("e", experiment("online", RUNS, tmp_path)).frame.set_index("variant")
    assert table.loc["a", "runs"] == 3
    assert table.loc["a", "mean_abs_error median"] == 2.0 and table.loc["a", "mean_abs_error IQR"] == 1.0
    assert table.loc["a", "mean_nds median"] == 3.0  # the NaN run is left out of this metric only
    assert table.loc["b", "max_abs_error median"] == 10.0 and table.loc["b", "max_abs_error IQR"] == 0.0


def test_only_arrays_along_a_time_axis_are_series():
    arrays = {"t": np.arange(5.0), "x": np.zeros((5, 2)), "window_t": np.arange(3.0), "window_J1": np.ones(3),
              "front_J": np.zeros((4, 2)), "flag": np.array(["a"] * 5), "cube": np.zeros((5, 2, 2)), "u": np.ones(5)}
    keys = generic.series_keys(arrays, {"u": "input"})
    assert keys == [("u", "t"), ("window_J1", "window_t"), ("x", "t")]  # the family's order first


def test_no_runs_no_metrics_table(tmp_path):
    exp = Experiment("e", tmp_path, pd.DataFrame([], columns=["algorithm", "variant", "seed", "mean_abs_error"]),
                     {"family": "online"})
    assert generic.metrics_table("e", exp) is None
