"""`motorde plot` draws every per-run figure of one run, and the median |e(t)| band across runs."""
from typer.testing import CliRunner

from motorde.runner.runner import run_experiment
from motorde_cli.main import app

CFG = {"experiment": "tiny", "seeds": 2, "plant": {"t_final": 0.3}, "optimiser": {"G_max": 2, "NP": 8, "engine": "numpy"},
       "algorithms": [{"name": "mde", "variants": [{"name": "rand/1/bin", "F": 0.5}]}]}
PER_RUN = ("velocity", "control", "error", "parameters", "windows", "front_t0.2")


def test_per_run_figures_and_error_band(tmp_path):
    run_experiment(CFG, out=str(tmp_path / "r"))
    out = tmp_path / "plots"
    res = CliRunner().invoke(app, ["plot", str(tmp_path / "r"), "--experiment", "tiny", "--variant", "rand/1/bin",
                                   "--seed", "1", "--t", "0.2", "--out", str(out)])
    assert res.exit_code == 0, res.output
    for name in PER_RUN:
        (png,) = out.glob(f"mde__rand-1-bin__s001__*_{name}.png")
        assert png.stat().st_size > 5000 and png.with_suffix(".pdf").exists()
    band = CliRunner().invoke(app, ["plot", str(tmp_path / "r"), "--experiment", "tiny", "--out", str(out)])
    assert band.exit_code == 0, band.output
    assert (out / "tiny_error_band.png").exists()


def test_bad_selection_exit_2(tmp_path):
    run_experiment({**CFG, "seeds": 1}, out=str(tmp_path / "r"))
    for args, text in ((["--run", "nope"], "no such run"), (["--experiment", "tiny", "--variant", "best/1/bin",
                                                              "--seed", "0"], "--variant: 'best/1/bin'"),
                       (["--experiment", "tiny", "--variant", "rand/1/bin", "--seed", "0", "--t", "99"], "--t: 99")):
        res = CliRunner().invoke(app, ["plot", str(tmp_path / "r"), *args, "--out", str(tmp_path / "p")])
        assert res.exit_code == 2 and text in res.stderr, res.output
    assert not (tmp_path / "p").exists()
