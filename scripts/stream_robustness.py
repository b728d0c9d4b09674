"""Claims and Tables 2-8 of two results folders side by side (issue 26; ``make stream-robustness``).

    python scripts/stream_robustness.py OLD NEW [--out FILE] [--into docs/reproduction.md] [--n-boot N]

OLD: results made with ``optimiser.index_sampler: argsort`` (the stream before issue 26), NEW: the
default sampler; both are read, never written. The Markdown goes to stdout, to ``--out`` and, with
``--into``, between the stream-robustness markers of that file
(:mod:`motorde.analysis.stream_robustness`).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from motorde.analysis.stream_robustness import compare, write_into
from motorde.core.errors import UserError


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("old", type=Path, help="results folder of the old stream (index_sampler: argsort)")
    ap.add_argument("new", type=Path, help="results folder of the new stream (the default sampler)")
    ap.add_argument("--out", type=Path, help="also write the Markdown to this file")
    ap.add_argument("--into", type=Path, help="replace the stream-robustness section of this Markdown file")
    ap.add_argument("--n-boot", type=int, default=2000, help="bootstrap resamples of the A12 CIs (as motorde stats)")
    ap.add_argument("--old-label", default="optimiser.index_sampler: argsort")
    ap.add_argument("--new-label", default="optimiser.index_sampler: sequential")
    a = ap.parse_args(argv)
    try:
        text = compare(a.old, a.new, a.n_boot, a.old_label, a.new_label)
        if a.out:
            a.out.parent.mkdir(parents=True, exist_ok=True)
            a.out.write_text(text)
        if a.into:
            write_into(a.into, text)
    except UserError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
