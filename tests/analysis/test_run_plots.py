"""`motorde plot` draws every per-run figure of one run, and the median |e(t)| band across runs."""
import shutil

import pytest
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


def _one_error(res) -> str:
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert res.exception is None or isinstance(res.exception, SystemExit), repr(res.exception)
    assert res.exit_code == 2 and len(lines) == 1 and lines[0].startswith("error:"), res.output
    return lines[0]


@pytest.mark.parametrize("damage", ["truncated", "bit-flipped", "key-less"])
def test_a_damaged_npz_is_one_error_line(tmp_path, damage):
    import numpy as np

    run_experiment({**CFG, "seeds": 1}, out=str(tmp_path / "r"))
    (npz,) = (tmp_path / "r" / "tiny" / "runs").glob("*.npz")
    data = npz.read_bytes()
    if damage == "truncated":
        npz.write_bytes(data[: len(data) // 2])
    elif damage == "bit-flipped":
        flipped = bytearray(data)
        flipped[len(flipped) // 2] ^= 0xFF
        npz.write_bytes(bytes(flipped))
    else:
        np.savez(npz, something=np.zeros(3))
    res = CliRunner().invoke(app, ["plot", str(tmp_path / "r"), "--experiment", "tiny", "--variant", "rand/1/bin",
                                   "--seed", "0", "--out", str(tmp_path / "p")])
    assert "per-run arrays" in _one_error(res)  # it used to crash (BadZipFile, zlib.error, KeyError)
    assert not list((tmp_path / "p").glob("*")) if (tmp_path / "p").exists() else True


@pytest.mark.parametrize("algorithm", ["../../x", "ABSOLUTE"])
def test_paths_built_from_the_data_stay_inside_their_folder(tmp_path, algorithm):
    """An algorithm name in runs.csv is part of the run id, and of the figure and npz file names:
    ../../x used to write figures two folders up, an absolute name anywhere."""
    import pandas as pd

    from motorde.analysis.figures import save

    run_experiment({**CFG, "seeds": 1}, out=str(tmp_path / "r"))
    algorithm = str(tmp_path / "abs" / "x") if algorithm == "ABSOLUTE" else algorithm
    csv = tmp_path / "r" / "tiny" / "runs.csv"
    df = pd.read_csv(csv)
    df["algorithm"] = algorithm
    df.to_csv(csv, index=False)
    (npz,) = (tmp_path / "r" / "tiny" / "runs").glob("*.npz")
    rid = npz.stem.replace("mde__", f"{algorithm}__", 1)
    planted = tmp_path / "r" / "tiny" / "runs" / f"{rid}.npz"  # where the row's run id points
    planted.parent.mkdir(parents=True, exist_ok=True)
    shutil.copy(npz, planted)
    before = {p for p in tmp_path.rglob("*") if p.is_file()}
    out = tmp_path / "r" / "plots"
    res = CliRunner().invoke(app, ["plot", str(tmp_path / "r"), "--run", rid, "--out", str(out)])
    assert res.exception is None or isinstance(res.exception, SystemExit), repr(res.exception)
    new = {p for p in tmp_path.rglob("*") if p.is_file()} - before
    assert all(p.resolve().parent == out.resolve() for p in new), sorted(new)
    # a figure's name from the data is made a plain name inside its folder
    import matplotlib.pyplot as plt

    fig, _ = plt.subplots()
    for p in save(fig, out, f"{algorithm}__y"):
        assert p.resolve().parent == out.resolve() and "/" not in p.name
