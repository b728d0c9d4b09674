"""`motorde validate` on a reading overlay: it must compose with every shipped config of its
family; an overlay whose reading block lacks its family is one error line, not a traceback."""
from pathlib import Path

from typer.testing import CliRunner

from motorde_cli.main import app

ROOT = Path(__file__).resolve().parents[2]
runner = CliRunner()


def test_shipped_overlay_composes_with_its_family():
    res = runner.invoke(app, ["validate", str(ROOT / "configs" / "readings" / "survival-j1.yaml")])
    assert res.exit_code == 0, res.output
    assert "composes with 4 dc_motor config(s)" in res.output  # exp1-exp4


def test_overlay_without_family_is_one_line(tmp_path):
    folder = tmp_path / "readings"
    folder.mkdir()
    bad = folder / "nofam.yaml"
    bad.write_text("reading:\n  name: x\n  about: no family\noptimiser:\n  survival: j1\n")
    res = runner.invoke(app, ["validate", str(bad)])
    assert res.exit_code == 2 and isinstance(res.exception, SystemExit), res.output  # not a KeyError
    assert "Traceback" not in res.output
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and "reading" in lines[0] and "family" in lines[0], res.output


def test_overlay_without_about_is_one_line(tmp_path):
    # every overlay documents itself: the message names name, family and about, and all three are required
    bad = tmp_path / "noabout.yaml"
    bad.write_text("reading:\n  name: x\n  family: dc_motor\noptimiser:\n  survival: j1\n")
    res = runner.invoke(app, ["validate", str(bad)])
    assert res.exit_code == 2 and isinstance(res.exception, SystemExit), res.output
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and "about" in lines[0], res.output


def test_a_broken_config_beside_the_overlays_folder_does_not_fail_the_overlay(tmp_path):
    """The overlay is checked against the configs of its family in its folder's parent; a broken
    YAML file there is not the overlay's fault (it used to make a valid overlay fail)."""
    import shutil

    shutil.copy(ROOT / "configs" / "exp1.yaml", tmp_path / "exp1.yaml")
    (tmp_path / "broken.yaml").write_text("experiment: [unclosed\n")
    folder = tmp_path / "readings"
    folder.mkdir()
    shutil.copy(ROOT / "configs" / "readings" / "survival-j1.yaml", folder / "survival-j1.yaml")
    res = runner.invoke(app, ["validate", str(folder / "survival-j1.yaml")])
    assert res.exit_code == 0, res.output
    assert "composes with 1 dc_motor config(s)" in res.output


def test_an_overlay_of_an_unknown_family_does_not_validate(tmp_path):
    bad = tmp_path / "readings" / "nofam.yaml"
    bad.parent.mkdir()
    bad.write_text("reading:\n  name: x\n  family: dc_motr\n  about: a typo\noptimiser:\n  survival: j1\n")
    res = runner.invoke(app, ["validate", str(bad)])  # it used to say "ok (... composes with 0 configs)"
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert res.exit_code == 2 and len(lines) == 1 and "reading.family: 'dc_motr'" in lines[0], res.output
