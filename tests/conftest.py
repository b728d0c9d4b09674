"""Shared test set-up for the whole suite (tests/<layer>/test_*.py, pymoo style)."""
import importlib
import os
import sys
from pathlib import Path

# Keep BLAS single-threaded in tests: the populations are tiny and the machine has 2 cores.
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

# The shared helpers (reliability_helpers.py) live beside this file and are imported by tests in
# every layer folder; pytest only puts each test file's own folder on sys.path.
TESTS_DIR = Path(__file__).resolve().parent
if str(TESTS_DIR) not in sys.path:
    sys.path.insert(0, str(TESTS_DIR))

# Test-only reference libraries. Locally a missing one skips the module that needs it; in CI a
# silent skip would hide lost coverage, so there it is an error before any test runs.
REQUIRED_IN_CI = ("pymoo", "dask.distributed")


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
