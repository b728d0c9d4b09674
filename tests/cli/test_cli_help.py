"""CLI conventions: --version, -h on every command, shell completion, value hints instead of Python types."""
import re

from typer.testing import CliRunner

from motorde import __version__
from motorde_cli.main import app

COMMANDS = ["run", "validate", "options", "stats", "calibrate", "compare", "list", "show", "plot"]


def test_version():
    res = CliRunner().invoke(app, ["--version"])
    assert res.exit_code == 0 and res.stdout.strip() == f"motorde {__version__}"


def test_short_help_and_completion():
    res = CliRunner().invoke(app, ["-h"])
    assert res.exit_code == 0
    assert "--install-completion" in res.stdout and "--show-completion" in res.stdout
    for cmd in COMMANDS:
        assert re.search(rf"^\s+{cmd}\s", res.stdout, re.M), cmd


def test_every_command_shows_value_hints_not_types():
    for cmd in COMMANDS:
        res = CliRunner().invoke(app, [cmd, "-h"], terminal_width=100)
        assert res.exit_code == 0, (cmd, res.output)
        # typer's defaults were "<list[str]>", "<path>", "--force <bool>"
        assert not re.search(r"<(str|int|float|bool|path|list\[\w+\])>", res.stdout), (cmd, res.stdout)
    run = CliRunner().invoke(app, ["run", "-h"], terminal_width=100).stdout
    assert re.search(r"--out PATH", run) and re.search(r"--variant NAME", run) and re.search(r"--force\s{2,}", run)


def test_out_is_a_path_option_everywhere():
    import typer.main

    cli = typer.main.get_command(app)
    for name, cmd in cli.commands.items():
        for p in cmd.params:
            if "--out" in getattr(p, "opts", []):
                assert p.type_descriptor.is_path and p.metavar == "PATH", name


# every numeric flag, and a value out of its range (compare --n-boot 1e9 used to raise MemoryError)
OUT_OF_RANGE = {("run", "--seeds"): "0", ("run", "--jobs"): "5000", ("stats", "--n-boot"): "1000000000",
                ("compare", "--n-boot"): "1000000000", ("compare", "--alpha"): "1.5", ("plot", "--seed"): "-3",
                ("plot", "--t"): "nan", ("readings", "--jobs"): "0"}


def _numeric_options():
    import typer.main

    cli = typer.main.get_command(app)
    for name, cmd in cli.commands.items():
        for p in cmd.params:
            if p.param_type_name == "option" and p.bare_type() in ("int", "float"):  # its type's name
                yield name, p


def test_every_numeric_flag_states_its_range():
    found = set()
    for name, p in _numeric_options():
        flag = max(p.opts, key=len)
        found.add((name, flag))
        assert re.search(r"[\[(]-?[\d.]+, (-?[\d.]+|inf)[\])]|>= ?\d", p.help or ""), (name, flag, p.help)
    assert found == set(OUT_OF_RANGE), found ^ set(OUT_OF_RANGE)


def test_a_value_out_of_range_is_one_line_naming_the_flag(tmp_path):
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    targets = {"run": [str(root / "configs" / "exp1.yaml"), "--out", str(tmp_path / "r")],
               "stats": [str(root / "results"), "--out", str(tmp_path / "s")], "compare": [str(root / "results")],
               "plot": [str(root / "results"), "--run", "x"], "readings": [str(root / "configs" / "readings" / "study.yaml")]}
    for (cmd, flag), value in OUT_OF_RANGE.items():
        res = CliRunner().invoke(app, [cmd, *targets[cmd], flag, value])
        lines = [ln for ln in res.output.splitlines() if ln.strip()]
        assert res.exit_code == 2 and len(lines) == 1 and lines[0].startswith("error:"), (cmd, flag, res.output)
        assert flag.lstrip("-") in lines[0] and "allowed" in lines[0], (cmd, flag, lines[0])
    assert not (tmp_path / "r").exists() and not (tmp_path / "s").exists()


def test_command_summaries_are_whole_at_any_width():
    """click cut each summary at ~45 characters with '...' even at 200 columns; the list now holds the
    first paragraph of every command's docstring, wrapped."""
    import inspect

    from typer.main import get_command

    group = get_command(app)
    for width in (80, 200):
        res = CliRunner().invoke(app, ["-h"], terminal_width=width)
        text = " ".join(res.stdout.split())
        assert "..." not in res.stdout.split("Commands:")[1]
        for name, cmd in group.commands.items():
            summary = " ".join(inspect.cleandoc(cmd.help or "").split("\n\n")[0].split())
            assert summary and summary in text, (width, name)
