"""Fill the results section of docs/readings.md from the reading study's outputs.

``python scripts/readings_doc.py [--readings results/readings] [--fit-report results/paper_fit/report]
[--doc docs/readings.md]`` (run by ``make readings`` after the study): the text between the
document's results markers is replaced by ``motorde.study.scoring.results_markdown`` of the
outputs, so every number the section quotes is the files' (tests/analysis/
test_readings_report_sections.py checks that the committed document is what this writes).
"""
from __future__ import annotations

import argparse
from pathlib import Path

from motorde.study.scoring import fill_doc, results_markdown

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--readings", type=Path, default=ROOT / "results" / "readings")
    ap.add_argument("--fit-report", type=Path, default=ROOT / "results" / "paper_fit" / "report")
    ap.add_argument("--doc", type=Path, default=ROOT / "docs" / "readings.md")
    args = ap.parse_args()
    changed = fill_doc(args.doc, results_markdown(args.readings, args.fit_report))
    print(f"{args.doc}: {'updated' if changed else 'unchanged'}")


if __name__ == "__main__":
    main()
