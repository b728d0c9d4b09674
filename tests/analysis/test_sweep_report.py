"""`motorde stats` groups the points of a parameter sweep into one table."""
import pandas as pd

from motorde.analysis import report
from motorde.runner.runner import run_experiment


def test_sweep_points_are_grouped_by_swept_key(tmp_path):
    cfg = {"experiment": "sw", "seeds": 2, "plant": {"t_final": 0.1}, "optimiser": {"G_max": 2, "engine": "numpy"},
           "algorithms": [{"name": "mde", "variants": [{"name": "rand/1/bin", "F": 0.5}]}],
           "sweep": {"controller.u_max": [30.0, 48.0]}}
    run_experiment(cfg, out=str(tmp_path / "r"))
    res = report.build_report(tmp_path / "r", figures=False, n_boot=100)
    table = next(t for t in res.tables if t.name == "sweep_sw")
    df = table.frame
    assert sorted(df["controller.u_max"].tolist()) == [30.0, 48.0]
    assert (df["runs"] == 2).all()
    csv = pd.read_csv(res.out_dir / "tables" / "sweep_sw.csv")
    assert len(csv) == 2
