"""Run a command as a CPU of a lower x86-64 level computes (docs/reproduction.md, section 7).

    python scripts/emulate.py [--target x86-64-v3] -- COMMAND [ARGS...]

The environment is ``motorde.analysis.portability.emulation``'s: numpy's CPU dispatch limited
with ``NPY_DISABLE_CPU_FEATURES`` and glibc's function variants of that level chosen with
``GLIBC_TUNABLES``; OpenBLAS stays on the kernels motorde pins on every machine. ``make
test-emulated`` runs the test suite this way. On a machine with no documented level below its own
the command runs unchanged, and a line says so.
"""
from __future__ import annotations

import argparse
import os
import sys

from motorde.analysis.portability import current_level, emulation


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if "--" not in argv:
        print("usage: emulate.py [--target LEVEL] -- COMMAND [ARGS...]", file=sys.stderr)
        return 2
    cut = argv.index("--")
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--target", help="the x86-64 level to compute as (default: the one below this machine's)")
    a = ap.parse_args(argv[:cut])
    command = argv[cut + 1:]
    if not command:
        print("emulate.py: no command after --", file=sys.stderr)
        return 2
    native = current_level()  # already emulating a level: one further down
    try:
        emu = emulation(native, a.target or None)
    except ValueError as exc:
        print(f"emulate.py: {exc}", file=sys.stderr)
        return 2
    if emu is None and a.target:
        print(f"emulate.py: emulation target {a.target!r}: allowed: none (no level below {native} is documented)",
              file=sys.stderr)
        return 2
    env = dict(os.environ)
    if emu is None:
        print(f"emulate.py: no lower CPU level to emulate on {native}; running the command as it is", file=sys.stderr)
    else:
        target, extra = emu
        env.update(extra)
        print(f"emulate.py: {native} computing as {target} ({', '.join(f'{k}={v}' for k, v in extra.items())})",
              file=sys.stderr)
    os.execvpe(command[0], command, env)
    return 127  # not reached


if __name__ == "__main__":
    raise SystemExit(main())
