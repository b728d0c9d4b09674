"""Every family's resolved_config.yaml can be fed back as a config and gives the same run keys
(issue 13, defect 5; the benchmarks family used to refuse its own, so did the others)."""
from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from motorde_cli.main import app

ROOT = Path(__file__).resolve().parents[2]
CONFIGS = ["exp1.yaml", "exp4.yaml", "benchmarks.yaml", "cvt_mde.yaml", "cvt_goal_attainment.yaml",
           "ablations/noise_exp1.yaml"]


@pytest.mark.parametrize("name", CONFIGS)
def test_resolved_config_round_trip(tmp_path, name):
    from motorde.runner.config import load_yaml, resolve_points
    from motorde.runner.runner import expand
    from motorde.runner.store import write_runs_csv

    _, points = resolve_points(load_yaml(ROOT / "configs" / name))
    for p in points:
        folder = tmp_path / p.name
        write_runs_csv(p.cfg, folder, p.labels)  # writes resolved_config.yaml as a batch does
        again = folder / "resolved_config.yaml"
        res = CliRunner().invoke(app, ["validate", str(again)])
        assert res.exit_code == 0, res.output
        _, back = resolve_points(load_yaml(again))
        assert len(back) == 1 and back[0].name == p.name
        assert [s.key for s in expand(back[0].cfg)] == [s.key for s in expand(p.cfg)]


def test_a_changed_derived_entry_is_refused(tmp_path):
    import yaml

    from motorde.runner.config import load_yaml, resolve_points
    from motorde.runner.store import write_runs_csv

    _, points = resolve_points(load_yaml(ROOT / "configs" / "benchmarks.yaml"))
    write_runs_csv(points[0].cfg, tmp_path, None)
    raw = yaml.safe_load((tmp_path / "resolved_config.yaml").read_text())
    raw["algorithms"][0]["variants"] = raw["algorithms"][0]["variants"][:1]
    p = tmp_path / "edited.yaml"
    p.write_text(yaml.safe_dump(raw))
    res = CliRunner().invoke(app, ["validate", str(p)])
    assert res.exit_code == 2 and "algorithms[0].variants" in res.output and "derives itself" in res.output
