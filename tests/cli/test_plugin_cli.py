"""`motorde --plugin MODULE` anywhere on the line, for every command; a broken plugin is one line."""
from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from tests.helpers import read_runs, run_cli, small_raw, write_config

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "my_optimiser.py"


def test_plugin_names_reach_validate_list_and_options(tmp_path):
    raw = small_raw("plc", oracle=False)
    raw["algorithms"] = [{"name": "gauss_search", "params": {"sigma": 0.1}}]
    cfg = write_config(tmp_path / "plc.yaml", raw)
    without = run_cli("validate", cfg)
    assert without.returncode == 2 and "gauss_search" in without.stderr
    ok = run_cli("validate", cfg, "--plugin", EXAMPLE)  # after the command's arguments
    assert ok.returncode == 0, ok.stderr
    listed = run_cli("--plugin", EXAMPLE, "list", "algorithms", "dc_motor")  # before the command
    assert listed.returncode == 0 and "gauss_search" in listed.stdout
    shown = run_cli("options", f"--plugin={EXAMPLE}", "--format", "json")
    assert shown.returncode == 0 and "sigma" in shown.stdout


def test_a_broken_plugin_is_one_line_and_exit_2(tmp_path):
    bad = tmp_path / "pl_broken.py"
    bad.write_text("import motorde\nraise RuntimeError('half-written plugin')\n")
    cfg = write_config(tmp_path / "ok.yaml", small_raw("ok"))
    proc = run_cli("validate", cfg, "--plugin", bad)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
    assert "plugin pl_broken: import failed at pl_broken.py:2 (RuntimeError: half-written plugin)" in proc.stderr


# A family of its own in one file: a noisy quadratic searched by a random walk, one variant per
# step size. It stores a per-run array, names its metric, and registers nothing else.
TOY_FAMILY = '''
"""A toy family: algorithm walk minimises (x - target)^2 plus noise by a random walk."""
import numpy as np
import motorde
from motorde.core.seeding import STREAM_OPTIMISER, run_generator

__version__ = "2.0"
SCHEMA = {"toy": {"target": motorde.Field(float, 1.0, "Where the minimum is."),
                  "steps": motorde.Field(int, 20, "Steps of the walk.", low=2)}}
METRICS = ("loss", "steps_taken")
ARRAYS = {"x": "the walk", "t": "step times"}


def resolve_algorithms(entries):
    out = []
    for i, e in enumerate(entries):
        if not isinstance(e, dict) or e.get("name") != "walk":
            raise motorde.ConfigError(f"algorithms[{i}]", e, "an entry {name: walk, variants: [...]}")
        variants = [dict(v) for v in e.get("variants", [{"name": "s0.1", "step": 0.1}])]
        out.append({"name": "walk", "params": {}, "variants": variants})
    return out


def check(cfg):
    if cfg["toy"]["target"] > 100:
        raise motorde.ConfigError("toy.target", cfg["toy"]["target"], "a value up to 100")


def deterministic(cfg, algorithm):
    return False


def execute(cfg, algorithm, variant, seed):
    rng = run_generator(cfg["base_seed"], seed, STREAM_OPTIMISER)
    n = cfg["toy"]["steps"]
    x = np.cumsum(rng.standard_normal(n) * variant["step"])
    loss = float(np.min((x - cfg["toy"]["target"]) ** 2))
    return {"loss": loss, "steps_taken": n}, {"x": x, "t": np.arange(n) * 0.1}


motorde.register_family("toy", __import__(__name__))
'''


@pytest.fixture
def toy_plugin(tmp_path):
    """The toy family's plugin file, imported by the commands this process runs, forgotten after."""
    from motorde.core import plugins

    plugin = tmp_path / "pl_toyfam.py"
    plugin.write_text(TOY_FAMILY)
    yield plugin
    plugins.forget("pl_toyfam")
    plugins.reset_requested()


def test_a_plugin_family_through_every_command(tmp_path, toy_plugin):
    """validate, options, list, run, compare, plot, show and doctor with the family's plugin named
    by --plugin (in this process, as a notebook's CliRunner would); validate without it, and stats
    in a process that cannot import it, in subprocesses."""
    from typer.testing import CliRunner

    from motorde.analysis.results import run_id_of
    from motorde_cli.main import app

    def cli(*args):
        return CliRunner().invoke(app, [str(a) for a in args])

    plugin = toy_plugin
    raw = {"experiment": "toyexp", "family": "toy", "seeds": 3, "toy": {"target": 0.5, "steps": 30},
           "algorithms": [{"name": "walk", "variants": [{"name": "small", "step": 0.05},
                                                        {"name": "large", "step": 0.5}]}]}
    cfg = write_config(tmp_path / "toy.yaml", raw)
    without = run_cli("validate", cfg)
    assert without.returncode == 2 and len(without.stderr.strip().splitlines()) == 1
    assert "family" in without.stderr and "'toy'" in without.stderr
    bad = write_config(tmp_path / "bad.yaml", {**raw, "toy": {"target": 500.0}})
    refused = cli("validate", bad, "--plugin", plugin)
    assert refused.exit_code == 2 and "toy.target" in refused.output and "Traceback" not in refused.output
    options = cli("options", "toy", "--plugin", plugin)
    assert options.exit_code == 0 and "toy.target" in options.stdout and "Where the minimum is." in options.stdout
    families = cli("list", "families", "--plugin", plugin)
    assert "toy" in families.stdout and "pl_toyfam" in families.stdout

    out = tmp_path / "res"
    ran = cli("run", cfg, "--plugin", plugin, "--out", out, "--quiet")
    assert ran.exit_code == 0, ran.output
    runs = read_runs(out / "toyexp" / "runs.csv")
    assert len(runs) == 6 and set(runs["plugins"]) == {"pl_toyfam=2.0"}
    cmp = cli("compare", out, "--metric", "loss")
    assert cmp.exit_code == 0 and "walk:small vs walk:large" in cmp.stdout, cmp.output
    plot = cli("plot", out, "--experiment", "toyexp", "--variant", "small", "--seed", "2", "--out", tmp_path / "plots")
    assert plot.exit_code == 0 and [p.name.rsplit("_", 1)[-1] for p in (tmp_path / "plots").glob("*.png")] == ["x.png"]
    band = cli("plot", out, "--experiment", "toyexp")  # |e(t)| across runs: this family stores no e
    assert band.exit_code == 2 and "Traceback" not in band.output and len(band.output.strip().splitlines()) == 1
    assert "family toy stores no tracking error e(t)" in band.output
    rid = run_id_of(runs[(runs["variant"] == "large") & (runs["seed"] == 0)].iloc[0])
    shown = cli("show", rid, out)
    assert shown.exit_code == 0 and "plugins              pl_toyfam=2.0" in shown.stdout.split("provenance:")[1]
    doctor = cli("doctor", out, "--plugin", plugin)
    assert doctor.exit_code == 0 and "not usable" not in doctor.stdout, doctor.output

    # a process that cannot import the plugin still reports its runs: summary, every numeric
    # column as a metric, data quality and the arrays' figure
    plugin.unlink()
    stats = run_cli("stats", out, "--out", tmp_path / "report")
    assert stats.returncode == 0, stats.stderr
    report = (tmp_path / "report" / "REPORT.md").read_text()
    assert "toyexp: per-run loss per algorithm and variant" in report and "## Data quality" in report
    summary = pd.read_csv(tmp_path / "report" / "tables" / "user_toyexp.csv").set_index("variant")
    for v in ("small", "large"):
        assert summary.loc[v, "median"] == pytest.approx(runs[runs["variant"] == v]["loss"].median(), rel=1e-12)
    metrics = pd.read_csv(tmp_path / "report" / "tables" / "generic_toyexp_metrics.csv")
    assert {"loss median", "steps_taken median"} <= set(metrics.columns)
    assert (tmp_path / "report" / "figures" / "toyexp_arrays.png").is_file()
