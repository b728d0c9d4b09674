"""`motorde validate` never crashes or hangs, and reports every file on its command line (issue 13,
defect 2): overflowing numbers, a YAML nested 20,000 deep, an alias bomb, a FIFO, a 3 MB file."""
from __future__ import annotations

import os

import yaml

from tests.helpers import run_cli, small_raw, write_config


def _bomb() -> str:
    """A valid config whose ``seeds`` is a list of 10 levels of 9 aliases each: ~3.5e9 leaves once
    expanded (its repr alone would take hours)."""
    levels = ["  - &l0 [x, x, x, x, x, x, x, x, x]"]
    levels += [f"  - &l{i} [" + ", ".join([f"*l{i - 1}"] * 9) + "]" for i in range(1, 10)]
    body = yaml.safe_dump(small_raw("bomb"), sort_keys=False)
    return body.replace("seeds: 2\n", "seeds:\n" + "\n".join(levels) + "\n")


CASES = {
    "dw-1e308.yaml": ("raw", small_raw("v", window={"dw": 1.0e308}), "window.dw"),
    "dt-big-int.yaml": ("raw", small_raw("v", plant={"dt": 100000000000}), "plant"),
    "dt-huge-int.yaml": ("text", "experiment: v\nalgorithms: [oracle]\nplant: {dt: " + "9" * 400 + "}\n",
                         "plant.dt: <integer of about 40"),
    "deep.yaml": ("text", "experiment: v\nalgorithms: [oracle]\ndescription: " + "[" * 20000 + "]" * 20000 + "\n",
                  "nested more than 64 levels deep"),
    "bomb.yaml": ("text", None, "once its aliases (*name) are expanded"),
    "big.yaml": ("text", "experiment: v\nalgorithms: [oracle]\ndescription: '" + "x" * 3_000_000 + "'\n",
                 "allowed: at most 262144 bytes"),
}


def test_every_file_reported_and_nothing_hangs(tmp_path):
    paths = []
    expected = []
    for name, (kind, content, piece) in CASES.items():
        p = tmp_path / name
        if kind == "raw":
            write_config(p, content)
        else:
            p.write_text(_bomb() if content is None else content)
        paths.append(p)
        expected.append(piece)
    fifo = tmp_path / "fifo.yaml"
    os.mkfifo(fifo)  # nobody ever writes to it: reading it would block forever
    paths.append(fifo)
    expected.append("is a FIFO (named pipe)")
    good = write_config(tmp_path / "good.yaml", small_raw("good"))
    proc = run_cli("validate", *paths, good, timeout=120)  # a hang fails here (TimeoutExpired)
    text = proc.stdout + proc.stderr
    assert proc.returncode == 2 and "Traceback" not in text, text
    errors = [ln for ln in proc.stderr.splitlines() if ln.strip()]  # one per bad file, in order
    assert len(errors) == len(paths), text
    for path, piece, line in zip(paths, expected, errors):
        assert line.startswith(f"error: {path}:") and piece in line, (piece, line)
    assert proc.stdout.split() == f"{good}: ok (dc_motor, 3 runs)".split()  # ok lines are the output"


def test_alias_bomb_is_refused_in_process():
    """The loader counts the expanded nodes without expanding (and _short never builds a full repr)."""
    import pytest

    from motorde.core.errors import UserError
    from motorde.runner.config import parse_config_text

    with pytest.raises(UserError, match=r"more than 200000 values"):
        parse_config_text(_bomb(), "bomb")
