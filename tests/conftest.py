"""Shared test set-up for the whole suite (tests/<layer>/test_*.py, pymoo style)."""
import importlib
import json
import os
from pathlib import Path

import pytest

# Keep BLAS single-threaded in tests: the populations are tiny and the machine has 2 cores.
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
# Before any test module imports numpy: importing motorde pins OpenBLAS's kernels (core/machine.py),
# as it does in every `motorde` process, so in-process tests compute what the CLI computes.
import motorde  # noqa: E402,F401

# Test-only reference libraries. Locally a missing one skips the module that needs it; in CI a
# silent skip would hide lost coverage, so there it is an error before any test runs.
REQUIRED_IN_CI = ("pymoo", "dask.distributed", "sympy")


# --- running on several cores (pytest-xdist; `make test` passes -n, pyproject sets --dist loadgroup) ---
#
# Each test module is one xdist group, so it runs whole, in file order, on one worker: many
# modules build an expensive module-scoped fixture (a batch of runs, a report, a reading study)
# that a split module would build once per worker. A module marked ``spread`` has no such
# fixture; its tests are scheduled one by one, so that its long tests can run
# on both workers at once. The modules whose tests start two processes of their own (loky
# workers, two `motorde run`) share the group "spawns_workers": they run one after another on
# one worker, so at most three processes compute at once on two cores (their timing margins,
# e.g. a signal that must land mid-batch, were set for one such test at a time).
#
# Workers take groups in the order of the collection (pyproject passes --no-loadscope-reorder, which
# would otherwise order them by their number of tests), and a worker takes its next group when at most
# two tests of its current one are left. So the groups are sorted longest first, by the stored
# durations of their tests (tests/durations.json: seconds per test id, setup + call + teardown, of
# one `make test`); that is the longest-processing-time-first schedule, within 4/3 of the best for
# any number of workers. A test missing from the file counts DEFAULT_SECONDS. After adding or
# changing long tests, store the durations again: `make test-durations`.
TESTS_DIR = Path(__file__).resolve().parent
DURATIONS_FILE = TESTS_DIR / "durations.json"
DEFAULT_SECONDS = 0.5


def _stored_durations() -> dict[str, float]:
    try:
        return {str(k): float(v) for k, v in json.loads(DURATIONS_FILE.read_text()).items()}
    except (OSError, ValueError, AttributeError):
        return {}


def pytest_addoption(parser):
    parser.addoption("--store-durations", action="store_true", default=False,
                     help=f"write each test's duration of this session to {DURATIONS_FILE.name} (the xdist schedule)")


def pytest_configure(config):
    config.addinivalue_line("markers", "spread: the module's tests share no module-scoped fixture or state, "
                                       "so xdist may run them on different workers (tests/conftest.py)")
    # pytest-xdist registers it too; here as well so that `-p no:xdist` does not warn about it
    config.addinivalue_line("markers", "xdist_group(name): run in one xdist worker with the group's other tests")


def _module_path(item) -> str:
    return item.nodeid.split("::", 1)[0]


def _group(item) -> str:
    """The xdist work unit of ``item``: its xdist_group's name, or the test itself."""
    mark = item.get_closest_marker("xdist_group")
    return (mark.args[0] if mark.args else mark.kwargs.get("name", "default")) if mark else item.nodeid


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config, items):
    for item in items:
        if item.get_closest_marker("xdist_group") is None and item.get_closest_marker("spread") is None:
            item.add_marker(pytest.mark.xdist_group(_module_path(item)))
    stored = _stored_durations()
    total: dict[str, float] = {}
    for item in items:
        total[_group(item)] = total.get(_group(item), 0.0) + stored.get(item.nodeid, DEFAULT_SECONDS)
    # a stable sort: the tests inside every group keep their order
    items.sort(key=lambda item: -total[_group(item)])


_SEEN: dict[str, float] = {}


def pytest_runtest_logreport(report):
    # on the xdist controller this sees every worker's reports: setup, call and teardown
    _SEEN[report.nodeid] = _SEEN.get(report.nodeid, 0.0) + report.duration


def pytest_sessionfinish(session, exitstatus):
    config = session.config
    if not config.getoption("store_durations") or hasattr(config, "workerinput") or not _SEEN:
        return
    durations = {**_stored_durations(), **{k: round(v, 3) for k, v in _SEEN.items()}}
    DURATIONS_FILE.write_text(json.dumps(dict(sorted(durations.items())), indent=0) + "\n")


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
