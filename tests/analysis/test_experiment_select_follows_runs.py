"""Experiment.select keeps the groups it cut, but only for the runs frame it cut them from:
replacing ``runs`` (the reading study's seed cut does) gives the new frame's rows."""
from pathlib import Path

import pandas as pd

from motorde.analysis.results import Experiment


def test_select_follows_a_replaced_runs_frame():
    runs = pd.DataFrame({"algorithm": ["mde", "mde", "mde", "pso"], "variant": ["a", "a", "b", "pso"],
                         "seed": [0, 1, 0, 0], "mean_abs_error": [1.0, 2.0, 3.0, 4.0]})
    exp = Experiment("exp1", Path("."), runs)
    assert exp.select("mde", "a")["seed"].tolist() == [0, 1]
    assert exp.select("mde")["mean_abs_error"].tolist() == [1.0, 2.0, 3.0]
    exp.runs = exp.runs[exp.runs["seed"] < 1].reset_index(drop=True)
    assert exp.select("mde", "a")["seed"].tolist() == [0]
    assert exp.select("mde")["mean_abs_error"].tolist() == [1.0, 3.0]
    assert exp.select("pso", "pso")["mean_abs_error"].tolist() == [4.0]
