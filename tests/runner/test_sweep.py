"""`sweep:` blocks: grid expansion, stable point names, per-point folders and columns, and the
same validation as normal keys (errors name sweep.<key>)."""
from __future__ import annotations

import json

import pytest
import yaml
from typer.testing import CliRunner

from motorde.core.errors import ConfigError
from motorde.runner.config import resolve_points
from motorde.runner.runner import run_experiment
from motorde_cli.main import app
from tests.helpers import read_runs, small_raw, write_config

RAW = small_raw("sw", seeds=1, G_max=5, oracle=False,
                sweep={"optimiser.CR": [0.5, 0.8], "u_max": [30, 48]})


def test_grid_points_and_names():
    _, points = resolve_points(RAW)
    assert [p.name for p in points] == ["sw__optimiser.CR=0.5__u_max=30", "sw__optimiser.CR=0.5__u_max=48",
                                        "sw__optimiser.CR=0.8__u_max=30", "sw__optimiser.CR=0.8__u_max=48"]
    assert points[1].labels == {"optimiser.CR": 0.5, "controller.u_max": 48}
    assert points[1].cfg["optimiser"]["CR"] == 0.5 and points[1].cfg["controller"]["u_max"] == 48.0
    assert points[1].cfg["experiment"] == points[1].name


def test_names_are_stable_and_filesystem_safe():
    raw = small_raw("sw", sweep={"plant.noise_std": [[0.0, 0.01, 0.0], [0.0, 0.05, 0.0]]})
    names = [p.name for p in resolve_points(raw)[1]]
    assert names == [p.name for p in resolve_points(raw)[1]]
    assert names[0] == "sw__plant.noise_std=0.0_0.01_0.0"
    assert all("/" not in n and " " not in n and "[" not in n for n in names)


def test_long_names_are_shortened_with_a_hash():
    raw = small_raw("sw", sweep={"plant.noise_std": [[0.000123456789] * 3], "bounds.p_max": [[2.000000001] * 6],
                                 "bounds.p_min": [[0.000000001] * 5 + [-150.0]]})
    (p,) = resolve_points(raw)[1]
    assert len(p.name) <= 150 and p.name.startswith("sw__plant.noise_std=")


def test_batch_writes_one_folder_per_point_with_swept_columns(tmp_path):
    report = run_experiment(RAW, out=str(tmp_path))
    assert report.executed == 4 and len(report.points) == 4
    for name, labels, folder, n in report.points:
        df = read_runs(folder / "runs.csv")
        assert n == len(df) == 1 and folder.name == name
        assert df["experiment"].tolist() == [name]
        assert df["optimiser.CR"].tolist() == [labels["optimiser.CR"]]
        assert df["controller.u_max"].tolist() == [labels["controller.u_max"]]
        assert yaml.safe_load((folder / "resolved_config.yaml").read_text())["sweep_point"] == labels
    assert set(report.frame["experiment"]) == {p[0] for p in report.points}
    again = run_experiment(RAW, out=str(tmp_path))
    assert again.executed == 0 and again.skipped == 4


def test_a_point_equals_the_plain_config(tmp_path):
    """A sweep only substitutes values: point CR=0.5, u_max=30 is the same run as a config saying so."""
    run_experiment(RAW, out=str(tmp_path))
    plain = small_raw("plain", seeds=1, G_max=5, oracle=False, optimiser={"CR": 0.5}, controller={"u_max": 30})
    rep = run_experiment(plain, out=str(tmp_path))
    point = read_runs(tmp_path / "sw__optimiser.CR=0.5__u_max=30" / "runs.csv")
    assert rep.frame["run_key"].tolist() == point["run_key"].tolist()
    assert rep.frame["mean_abs_error"].tolist() == point["mean_abs_error"].tolist()


def test_F_shorthand_sets_every_mde_variant():
    raw = small_raw("sw", sweep={"F": [0.3, 0.7]})
    raw["algorithms"][0]["variants"].append({"name": "rand/1/bin", "F": 0.5})
    _, points = resolve_points(raw)
    assert [[v["F"] for v in p.cfg["algorithms"][0]["variants"]] for p in points] == [[0.3, 0.3], [0.7, 0.7]]


def test_indexed_variant_path():
    raw = small_raw("sw", sweep={"algorithms[0].variants[0].K": [0.2, 0.6]})
    _, points = resolve_points(raw)
    assert [p.cfg["algorithms"][0]["variants"][0]["K"] for p in points] == [0.2, 0.6]


@pytest.mark.parametrize("sweep,path,piece", [
    ({"optimiser.CRR": [0.5]}, "sweep.optimiser.CRR", "did you mean 'optimiser.CR'"),
    ({"optimiser.CR": [0.5, 1.5]}, "sweep.optimiser.CR", "[0, 1]"),
    ({"optimiser.CR": 0.5}, "sweep.optimiser.CR", "non-empty list"),
    ({"optimiser.CR": []}, "sweep.optimiser.CR", "non-empty list"),
    ({"optimiser.CR": [0.5, 0.5]}, "sweep.optimiser.CR", "distinct"),
    ({"jobs": [1, 2]}, "sweep.jobs", "not sweepable"),
    ({"window.dw": [0.052]}, "sweep.window.dw", "whole multiple"),
    ({"F": [0.0]}, "sweep.F", "(0, 2]"),
    ({"algorithms[0].variants[5].F": [0.5]}, "sweep.algorithms[0].variants[5].F", "no such entry"),
    ({"optimiser.NP": ["many"]}, "sweep.optimiser.NP", "an integer"),
])
def test_bad_sweeps_are_config_errors(sweep, path, piece):
    raw = small_raw("sw", sweep=sweep)
    with pytest.raises(ConfigError) as err:
        resolve_points(raw)
    assert err.value.path == path and piece in str(err.value)


def test_unique_leaf_name_is_accepted_and_ambiguous_one_is_not():
    assert resolve_points(small_raw("sw", sweep={"alpha": [0.5]}))[1][0].labels == {"filter.alpha": 0.5}
    from motorde.core.schema import Field
    from motorde.runner.config import canonical_sweep_key

    schema = {"a": {"x": Field(float, 0.0)}, "b": {"x": Field(float, 0.0)}}
    with pytest.raises(ConfigError, match=r"ambiguous.*a\.x, b\.x"):
        canonical_sweep_key("x", schema)


def test_grid_point_invalid_only_in_combination():
    # (t_f = 0.06 alone is now invalid: metrics.t_start = 0.1 must lie below it)
    raw = small_raw("sw", sweep={"plant.t_final": [0.15, 0.12], "window.dw": [0.05, 0.13]})
    with pytest.raises(ConfigError, match=r"^sweep: 'sw__plant.t_final=0.12__window.dw=0.13'"):
        resolve_points(raw)


def test_cli_validate_counts_points_and_run_rejects_bad_sweep(tmp_path):
    runner = CliRunner()
    good = write_config(tmp_path / "good.yaml", RAW)
    r = runner.invoke(app, ["validate", str(good)])
    assert r.exit_code == 0 and "4 runs, 4 sweep points" in r.output
    bad = write_config(tmp_path / "bad.yaml", small_raw("sw", sweep={"controller.u_maxx": [30]}))
    r = runner.invoke(app, ["run", str(bad), "--out", str(tmp_path / "res"), "--quiet"])
    assert r.exit_code == 2 and "sweep.controller.u_maxx" in r.output and "did you mean" in r.output
    assert not (tmp_path / "res").exists()


def test_list_values_are_json_in_runs_csv(tmp_path):
    raw = small_raw("nz", seeds=1, G_max=3, oracle=False, plant={"t_final": 0.1},
                    sweep={"plant.noise_std": [[0.0, 0.01, 0.0]]})
    report = run_experiment(raw, out=str(tmp_path))
    (_, _, folder, _), = report.points
    assert json.loads(read_runs(folder / "runs.csv")["plant.noise_std"][0]) == [0.0, 0.01, 0.0]
