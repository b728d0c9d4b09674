"""`motorde show RUN_ID`: one run's record, ambiguous and missing ids, and did-you-mean suggestions."""
from pathlib import Path

import pandas as pd
from typer.testing import CliRunner

from motorde_cli.main import app
from tests.helpers import cli_json

RESULTS = Path(__file__).resolve().parents[2] / "results"


def test_show():
    row = pd.read_csv(RESULTS / "exp2" / "runs.csv").iloc[4]
    run_id = f"mde__{row['variant'].replace('/', '-')}__s{row['seed']:03d}__{row['run_key'][:12]}"
    rec = cli_json("show", run_id, str(RESULTS))
    assert rec["experiment"] == "exp2" and rec["seed"] == row["seed"]
    assert rec["summary"]["mean_abs_error"] == row["mean_abs_error"]
    assert rec["provenance"]["run_key"] == row["run_key"]
    # a prefix shared by exp1-exp3 is ambiguous; EXPERIMENT/prefix picks one
    amb = CliRunner().invoke(app, ["show", run_id[:-13], str(RESULTS)])
    assert amb.exit_code == 2 and "runs match" in amb.stderr and "exp1/" in amb.stderr
    assert cli_json("show", "exp2/" + run_id[:-13], str(RESULTS))["run_id"] == run_id
    missing = CliRunner().invoke(app, ["show", "nope", str(RESULTS)])
    assert missing.exit_code == 2 and "no such run" in missing.stderr


def test_did_you_mean_and_show_suggests_only_close_ids():
    res = CliRunner().invoke(app, ["list", "config"])
    assert res.exit_code == 2 and "did you mean 'configs'" in res.stderr
    row = pd.read_csv(RESULTS / "exp2" / "runs.csv").iloc[4]
    typo = f"exp2/mde__{row['variant'].replace('/', '-')[:-1]}__s{row['seed']:03d}"  # the variant's last letter dropped
    near = CliRunner().invoke(app, ["show", typo, str(RESULTS)])
    assert near.exit_code == 2 and "did you mean exp2/mde__" in near.stderr
    far = CliRunner().invoke(app, ["show", "zzz", str(RESULTS)])
    assert far.exit_code == 2 and "did you mean" not in far.stderr and "goal_attainment" not in far.stderr
