"""`motorde options` prints text in square brackets as written, never cuts long keys, and has json/md."""
import json

from typer.testing import CliRunner

from motorde_cli.main import app
from motorde_cli.options_cmd import option_rows, render_options


def test_brackets_and_long_keys_survive_80_columns():
    res = CliRunner().invoke(app, ["options", "dc_motor"], terminal_width=80)
    assert res.exit_code == 0
    assert "plant.x0 = [0.0, 0.0, 0.0]" in res.stdout
    assert "x(0) = [q, dq, i]" in res.stdout          # rich markup used to swallow "[q, dq, i]"
    assert "plant.load_window = [1.0, 2.0]" in res.stdout
    assert "…" not in res.stdout
    for key, _, _ in option_rows("dc_motor"):
        assert f"\n{key} = " in "\n" + res.stdout, key


def test_json_and_md():
    res = CliRunner().invoke(app, ["options", "dc_motor", "--format", "json"])
    recs = {r["key"]: r for r in json.loads(res.stdout)}
    assert recs["plant.x0"]["default"] == [0.0, 0.0, 0.0]
    assert recs["experiment"]["required"] is True and recs["experiment"]["default"] is None
    md = CliRunner().invoke(app, ["options", "cvt", "--format", "md"]).stdout
    assert md.startswith("| key | default | meaning |")
    assert CliRunner().invoke(app, ["options", "dc_motor", "--format", "yaml"]).exit_code == 2


def test_every_algorithms_parameters_are_listed():
    from motorde.optimisers import registry

    keys = {r["key"] for r in json.loads(render_options("dc_motor", "json"))}
    for name, entry in registry.ONLINE_OPTIMISERS.items():  # NSGA-II and PSO
        assert {f"algorithms[{name}].params.{k}" for k in entry.params_schema} <= keys
    assert {"algorithms[mde].variants[].F", "algorithms[mde].variants[].K", "algorithms[oracle]",
            "algorithms[nominal]"} <= keys
    bench = {r["key"] for r in json.loads(render_options("benchmarks", "json"))}
    assert "algorithms[pso].params.chi" in bench
    cvt = {r["key"] for r in json.loads(render_options("cvt", "json"))}
    assert "algorithms[goal_attainment].protocols" in cvt
