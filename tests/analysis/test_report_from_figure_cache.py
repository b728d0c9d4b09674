"""Without the per-run npz files (git-ignored, so absent on a fresh clone) `motorde stats` redraws
the same report from figure_data.npz: every file byte for byte, figures included."""
import shutil
from pathlib import Path

import yaml

from motorde.analysis import report
from motorde.analysis.results import Experiment
from motorde.runner.runner import run_experiment

ROOT = Path(__file__).resolve().parents[2]


def _files(d: Path) -> dict[str, bytes]:
    return {p.relative_to(d).as_posix(): p.read_bytes() for p in sorted(d.rglob("*")) if p.is_file()}


def test_same_report_without_the_npz_files(tmp_path, monkeypatch):
    # the small exp1/exp4 stand for the paper's, so that Figs 2-4 are drawn (see test_stats_report.py)
    monkeypatch.setattr(Experiment, "paper_match", lambda self: (True, ""))
    results = tmp_path / "results"
    for exp, variants in (("exp1", ["current-to-rand/1", "rand/2/dir", "oracle"]), ("exp4", ["nsga2"])):
        cfg = yaml.safe_load((ROOT / "configs" / f"{exp}.yaml").read_text())
        cfg["plant"]["t_final"] = 0.3
        cfg.setdefault("metrics", {})["t_start"] = 0.1
        run_experiment(cfg, out=str(results), seeds=2, variants=variants)
    first = report.build_report(results, n_boot=100)
    assert {p.stem for p in first.figures} >= {"fig2_pareto_exp1", "fig3_velocity", "fig4_control",
                                               "parameters_best_run"}
    assert (first.out_dir / "figure_data.npz").exists()
    for runs in results.glob("*/runs"):
        shutil.rmtree(runs)                        # what a clone of the repository holds
    again = report.build_report(results, tmp_path / "again", n_boot=100)
    assert not [w for w in again.warnings if "no data" in w], again.warnings
    a, b = _files(first.out_dir), _files(again.out_dir)
    assert sorted(a) == sorted(b)
    assert [k for k in a if a[k] != b[k]] == []
