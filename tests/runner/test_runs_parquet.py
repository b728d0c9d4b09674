"""runs.parquet beside runs.csv holds the same rows, with typed columns."""
import numpy as np
import pandas as pd

from motorde.runner.runner import run_experiment

CFG = {"experiment": "pq", "seeds": 2, "plant": {"t_final": 0.1}, "optimiser": {"G_max": 2, "NP": 8, "engine": "numpy"},
       "algorithms": [{"name": "mde", "variants": [{"name": "rand/1/bin", "F": 0.5}]}, {"name": "oracle"}]}


def test_parquet_equals_csv(tmp_path):
    run_experiment(CFG, out=str(tmp_path))
    csv = pd.read_csv(tmp_path / "pq" / "runs.csv")
    pq = pd.read_parquet(tmp_path / "pq" / "runs.parquet")
    assert list(pq.columns) == list(csv.columns) and len(pq) == len(csv) == 3
    assert pq["diverged"].dtype == bool and pq["seed"].dtype.kind == "i"
    for col in csv.columns:
        if csv[col].dtype.kind == "f":
            np.testing.assert_array_equal(pq[col].to_numpy(float), csv[col].to_numpy(float))  # CSV keeps 17 digits
        else:
            assert pq[col].astype(str).tolist() == csv[col].astype(str).tolist(), col
