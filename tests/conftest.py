"""Shared test set-up for the whole suite (tests/<layer>/test_*.py, pymoo style)."""
import importlib
import os
import sys
from pathlib import Path

import pytest

# Keep BLAS single-threaded in tests: the populations are tiny and the machine has 2 cores.
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
# Before any test module imports numpy: importing motorde pins OpenBLAS's kernels (core/machine.py),
# as it does in every `motorde` process, so in-process tests compute what the CLI computes.
import motorde  # noqa: E402,F401

# The shared helpers (reliability_helpers.py) live beside this file and are imported by tests in
# every layer folder; pytest only puts each test file's own folder on sys.path.
TESTS_DIR = Path(__file__).resolve().parent
if str(TESTS_DIR) not in sys.path:
    sys.path.insert(0, str(TESTS_DIR))

# Test-only reference libraries. Locally a missing one skips the module that needs it; in CI a
# silent skip would hide lost coverage, so there it is an error before any test runs.
REQUIRED_IN_CI = ("pymoo", "dask.distributed")


# --- running on several cores (pytest-xdist; `make test` passes -n, pyproject sets --dist loadgroup) ---
#
# Each test module is one xdist group, so it runs whole, in file order, on one worker: many
# modules build an expensive module-scoped fixture (a batch of runs, a report, a reading study)
# that a split module would build once per worker, and a few read state that earlier tests of
# the module left (the fuzzers' COUNTS, test_resume's CYCLES). A module marked ``spread`` has
# no such fixture or state; its tests are scheduled one by one, so that its long tests can run
# on both workers at once. The modules whose tests start two processes of their own (loky
# workers, two `motorde run`) share the group "spawns_workers": they run one after another on
# one worker, so at most three processes compute at once on two cores (their timing margins,
# e.g. a signal that must land mid-batch, were set for one such test at a time).
#
# Workers take groups in collection order, so the longest modules are moved to the front
# (longest first): otherwise one of them, started last, would keep one worker busy while the
# other has finished. Seconds of one serial `CI=true pytest` run on the loaded 2-core machine,
# rounded; only the order matters, and a module missing here keeps its place after these.
LONGEST_FIRST = (
    "tests/optimisers/test_pymoo_crosscheck.py",        # 73 s (spread); ~15 s since pymoo's side is stored
    "tests/reliability/test_resume.py",                 # 49 s (its group: spawns_workers)
    "tests/families/dc_motor/test_exp4_whole_run.py",         # 31 s CPU (spread; measured later, -n 2)
    "tests/cli/test_fuzz_validate.py",                  # 30 s
    "tests/study/test_readings_study.py",         # 30 s
    "tests/kernels/test_kernels_match_reference.py",  # 21 s (spread)
    "tests/analysis/test_stats_report.py",              # 21 s
    "tests/families/cvt/test_cvt_report.py",                # 17 s
    "tests/reliability/test_fresh_clone_report.py",     # 15 s
    "tests/study/test_readings_blocks.py",        # 14 s
    "tests/study/test_readings_dask.py",          # 13 s
    "tests/analysis/test_html_report_browser.py",       # 12 s
    "tests/analysis/test_report_from_figure_cache.py",  # 12 s
    "tests/cli/test_readings_cli.py",                   # 10 s
    "tests/reliability/test_output_faults.py",          # 9 s (spread)
    "tests/study/test_readings_factor_scope.py",  # 9 s (spread)
    "tests/cli/test_config_validation.py",              # 9 s (spread)
    "tests/runner/test_dask_backend.py",           # 8 s
    "tests/cli/test_fuzz_dry_run.py",                   # 8 s (spread)
    "tests/plants/test_cvt_plant.py",                   # 8 s
    "tests/reliability/test_sigkill_while_writing.py",  # 8 s
    "tests/reliability/test_concurrency.py",            # 7 s
    "tests/runner/test_jobs_determinism_cvt.py",   # 7 s
    "tests/runner/test_jobs_determinism.py",       # 6 s
    "tests/families/dc_motor/test_exp4_engines.py",           # 6 s
)


def pytest_configure(config):
    config.addinivalue_line("markers", "spread: the module's tests share no module-scoped fixture or state, "
                                       "so xdist may run them on different workers (tests/conftest.py)")
    # pytest-xdist registers it too; here as well so that `-p no:xdist` does not warn about it
    config.addinivalue_line("markers", "xdist_group(name): run in one xdist worker with the group's other tests")


def _module_path(item) -> str:
    return item.nodeid.split("::", 1)[0]


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config, items):
    rank = {path: i for i, path in enumerate(LONGEST_FIRST)}
    for item in items:
        if item.get_closest_marker("xdist_group") is None and item.get_closest_marker("spread") is None:
            item.add_marker(pytest.mark.xdist_group(_module_path(item)))
    # a stable sort: the modules not listed, and the tests inside every module, keep their order
    items.sort(key=lambda item: rank.get(_module_path(item), len(rank)))


def pytest_sessionstart(session):
    if not os.environ.get("CI"):
        return
    missing = []
    for name in REQUIRED_IN_CI:
        try:
            importlib.import_module(name)
        except ImportError:
            missing.append(name)
    if missing:
        raise RuntimeError(f"CI: test dependencies missing: {', '.join(missing)} "
                           "(install the project with its [test] extra)")


# --- the CLI's click command, built once ---
#
# typer's CliRunner.invoke turns the Typer app into a click command on every call, which
# re-evaluates every command's annotations (~9 ms, more than a `motorde validate` of a small
# config takes); the fuzzers alone invoke the app ~1,200 times. A process that runs `motorde`
# builds it once, so the tests do the same: one command per app object, reused. (If typer moves
# that private name, nothing is patched and the tests only run slower.)
def _command_built_once():
    import functools

    import typer.testing

    build = getattr(typer.testing, "_get_command", None)
    if build is not None:
        typer.testing._get_command = functools.cache(build)  # keyed by the app object itself


_command_built_once()
