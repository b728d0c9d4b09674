"""The tests' one helpers module, imported as ``tests.helpers``: small configs and the CLI run by
subprocess, constructed on-line windows, the fault-injection harness, the fuzzers' generators,
and a small plant for the generic on-line family."""
from __future__ import annotations

import copy
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import yaml
from hypothesis import strategies as st
from numba import njit

from motorde.problems import online_window as ow

MOTORDE = str(Path(sys.executable).with_name("motorde"))
# Columns that describe how/when a run was made, never what it computed.
NON_RESULT_COLUMNS = ["wall_seconds", "git_commit", "motorde_version"]


def small_raw(name: str = "tiny", seeds: int = 2, t_final: float = 0.15, G_max: int = 10,
              oracle: bool = True, **sections) -> dict:
    """A DC-motor config that runs in a fraction of a second per run (numpy engine when available)."""
    from motorde.families.dc_motor import loop as dc_motor

    opt = {"G_max": G_max}
    if "engine" in dc_motor.SCHEMA["optimiser"]:
        opt["engine"] = "numpy"
    raw = {"experiment": name, "seeds": seeds, "plant": {"t_final": t_final}, "optimiser": opt,
           "algorithms": [{"name": "mde", "variants": [{"name": "current-to-rand/1", "F": 0.5, "K": 0.4}]}]}
    if oracle:
        raw["algorithms"].append({"name": "oracle"})
    return with_sections(raw, **sections)


def with_sections(raw: dict, **sections) -> dict:
    """A copy of ``raw`` with each mapping in ``sections`` merged into its section and any other
    value replacing the key."""
    raw = copy.deepcopy(raw)
    for section, values in sections.items():
        if isinstance(values, dict):
            raw.setdefault(section, {}).update(values)
        else:
            raw[section] = values
    return raw


def write_config(path: Path, raw: dict) -> Path:
    path.write_text(yaml.safe_dump(raw, sort_keys=False))
    return path


def run_cli(*args: str, cwd: Path | None = None, timeout: float = 120,
            env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    """``motorde *args`` in a subprocess; ``env``: variables added to (or replacing) this process's."""
    env = {**os.environ, "COLUMNS": "200", **(env or {})}
    return subprocess.run([MOTORDE, *map(str, args)], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout, env=env)


def read_runs(path: Path) -> pd.DataFrame:
    return pd.read_csv(path)


def result_columns(df: pd.DataFrame) -> pd.DataFrame:
    return df.drop(columns=[c for c in NON_RESULT_COLUMNS if c in df.columns]).reset_index(drop=True)


def cli_json(*args: str):
    """What ``motorde ARGS --format json`` prints, run in process (exit 0 asserted)."""
    import json

    from typer.testing import CliRunner

    from motorde_cli.main import app

    res = CliRunner().invoke(app, [*args, "--format", "json"])
    assert res.exit_code == 0, res.output
    return json.loads(res.stdout)


def compare_runs(experiment: str, seeds, values) -> pd.DataFrame:
    """A runs frame of one mde variant for ``analysis.compare``: one row per seed, its mean |e|."""
    import numpy as np

    return pd.DataFrame({"experiment": experiment, "point": "", "algorithm": "mde", "variant": "rand/1/bin",
                         "seed": seeds, "mean_abs_error": values, "base_seed": np.nan})


# --- constructed on-line windows (tests/families/dc_motor/test_online_*.py) ---------------------------

class TableProblem:
    """A window problem whose answers are known by hand, for ``online.solve_window``.

    Six variables in the unit box (the DC window's D = 6). J = jfun(X) (N, 2). One constraint
    g = 1 - x[1] <= 0: a candidate is feasible only with x[1] = 1, which a uniform draw in
    [0, 1) never gives, so the random members of an induced population are always infeasible
    and only the constructed members can enter the memory or the front.
    """

    n_var, n_obj = 6, 2

    def __init__(self, jfun):
        import numpy as np

        self.jfun = jfun
        self.lower, self.upper = np.zeros(6), np.ones(6)
        self.constraint_groups = np.array([0])
        self.constraint_scale = np.array([1.0])
        self.calls = []

    def evaluate(self, X):
        import numpy as np
        from motorde.core.problem import Evaluation

        self.calls.append(X.copy())
        return Evaluation(np.asarray(self.jfun(X), float), (1.0 - X[:, 1])[:, None])


def member_rows(x0_values):
    """Feasible decision vectors (n, 6) of TableProblem: x0 as given, x1 = 1, the rest 0."""
    import numpy as np

    X = np.zeros((len(x0_values), 6))
    X[:, 0] = x0_values
    X[:, 1] = 1.0
    return X


def memory_of(problem: TableProblem, X, J=None):
    """A memory Population of the rows X with objectives J (default: the problem's own)."""
    import numpy as np
    from motorde.core.problem import Population

    J = np.asarray(problem.jfun(X) if J is None else J, float)
    n = X.shape[0]
    return Population(X.copy(), J, np.zeros((n, 1)) - 0.0, np.zeros(n), np.ones(n, bool))


def online_settings(**over):
    """The OnlineSettings of Exp 1's defaults (NP 25, memory on, L_p from the archive), overridden."""
    from motorde.families.dc_motor.online import OnlineSettings

    base = dict(NP=25, memory=True, reevaluate=True, seed_fraction=0.5, decision_rule="lp",
                decision_set="archive", weights=(0.8, 0.2), eta=2.0, violation_measure="magnitude")
    base.update(over)
    return OnlineSettings(**base)


class RecordingOptimiser:
    """An optimiser that runs no generation: it records the initial population it was given and
    returns ``replace`` (a Population) or that population unchanged, with the archive as it is."""

    def __init__(self, replace=None):
        self.replace = replace
        self.initial = None

    def __call__(self, problem, pop, archive, rng):
        self.initial = pop
        return (pop if self.replace is None else self.replace), archive



def tiny_study(folder: Path, factors: list[str] | None = None, seeds: int = 2, followup: int = 2,
               variants: tuple[str, ...] = ("current-to-rand/1", "rand/2/dir"), followup_seeds: int | None = None,
               cvt_factors: list[str] | None = None, **extra) -> Path:
    """A reading study over tiny copies of configs/exp1-4 (2 variants, t_final 0.15 s, G_max 3,
    the default numba engine, as a real study runs) with the named factors of
    configs/readings/study.yaml; outputs under ``folder``.
    ``cvt_factors``: also the CVT goal-attainment runs (Table II and the single-objective optima)
    and these factors."""
    root = Path(__file__).resolve().parents[1]
    folder.mkdir(parents=True, exist_ok=True)
    for e in ("exp1", "exp2", "exp3", "exp4"):
        raw = yaml.safe_load((root / "configs" / f"{e}.yaml").read_text())
        for a in raw["algorithms"]:
            if a["name"] == "mde":
                a["variants"] = [v for v in a["variants"] if v["name"] in variants]
        write_config(folder / f"{e}.yaml", raw)
    study = yaml.safe_load((root / "configs" / "readings" / "study.yaml").read_text())
    names = (factors or ["survival", "filter_kind"]) + list(cvt_factors or [])
    exps = {e: f"{e}.yaml" for e in ("exp1", "exp2", "exp3", "exp4")}
    if cvt_factors:
        raw = yaml.safe_load((root / "configs" / "cvt_goal_attainment.yaml").read_text())
        raw["algorithms"][0]["protocols"] = ["table_II", "single_objective"]  # the CVT report needs both
        raw["plant"]["t_final"], raw["goal_attainment"]["maxiter"] = 2.0, 15   # small, not the paper's
        write_config(folder / "cvt.yaml", raw)
        exps["cvt"] = "cvt.yaml"

    def per_exp(n: int):
        return {e: (1 if e == "cvt" else n) for e in exps}

    study.update({"experiments": exps,
                  # the numba engine: what these studies check (design rows, overrides, resume,
                  # scores) does not depend on the engine, and it runs them in a quarter less time
                  "set": {"plant.t_final": 0.15, "optimiser.G_max": 3},
                  "seeds": per_exp(seeds), "out": str(folder / "readings"),
                  "fit": {"reading": "paper_fit.yaml", "out": str(folder / "paper_fit"), "seeds": seeds + 1},
                  "factors": [f for f in study["factors"] if f["name"] in names],
                  "followup": {"factors": followup, "others": "best", "seeds": per_exp(followup_seeds or seeds)},
                  **extra})
    return write_config(folder / "study.yaml", study)


# --- fault-injection harness (tests/reliability/test_*faults*.py, tests/cli/test_*) -------------

def one_error_line(proc: subprocess.CompletedProcess, code: int = 2) -> str:
    """Assert the promised outcome of a refused command: exit ``code``, no traceback, exactly one
    non-empty output line starting with ``error:``; return that line."""
    text = proc.stdout + proc.stderr
    assert "Traceback" not in text, text
    assert proc.returncode == code, (proc.returncode, text)
    lines = [ln for ln in text.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error:"), text
    return lines[0]


def mount(target: Path, *args: str):
    """``mount args... target`` or pytest.skip with the reason (mounting needs root and a kernel
    that allows it here)."""
    import pytest

    target.mkdir(parents=True, exist_ok=True)
    if os.geteuid() != 0:
        pytest.skip("mounting a filesystem needs root")
    proc = subprocess.run(["mount", *args, str(target)], capture_output=True, text=True)
    if proc.returncode != 0:
        pytest.skip(f"cannot mount here: {proc.stderr.strip() or proc.returncode}")


def umount(target: Path) -> None:
    subprocess.run(["umount", "-l", str(target)], capture_output=True)


def run_cli_without_root_powers(*args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    """`motorde args...` with file permissions enforced: as root, without the capabilities that
    bypass them (CAP_DAC_OVERRIDE, CAP_DAC_READ_SEARCH; chmod 000 does not stop root otherwise);
    as any other user, as is. Skips when root cannot drop them here."""
    import shutil

    import pytest

    prefix: list[str] = []
    if os.geteuid() == 0:
        setpriv = shutil.which("setpriv")
        if not setpriv:
            pytest.skip("root without setpriv: permissions cannot be enforced")
        prefix = [setpriv, "--bounding-set=-dac_override,-dac_read_search", "--"]
        if subprocess.run([*prefix, "true"], capture_output=True).returncode != 0:
            pytest.skip("setpriv cannot drop capabilities here")
    env = {**os.environ, "COLUMNS": "200"}
    return subprocess.run([*prefix, MOTORDE, *map(str, args)], capture_output=True, text=True, timeout=timeout,
                          env=env)


# --- fuzzing: generated configs and mutated YAML (tests/cli/test_fuzz_*.py) ----------------------

FUZZ_YAML = Path(__file__).resolve().parents[1] / "configs" / "exp1.yaml"  # what mutated_yaml edits

PATHS = [("seeds",), ("base_seed",), ("jobs",), ("backend",), ("scheduler",), ("family",), ("experiment",),
         ("plant",), ("plant", "dt"), ("plant", "t_final"), ("plant", "x0"), ("plant", "noise_std"),
         ("plant", "load_window"), ("plant", "clip_u"), ("window", "dw"), ("window", "quadrature"),
         ("controller", "u_min"), ("controller", "u_max"), ("controller", "timing"), ("bounds", "p_min"),
         ("bounds", "p_max"), ("optimiser", "NP"), ("optimiser", "CR"), ("optimiser", "G_max"),
         ("optimiser", "ranking"), ("decision", "weights"), ("filter", "alpha"), ("memory",),
         ("metrics", "diverge_abs_error"), ("algorithms",), ("algorithms", 0), ("algorithms", 0, "name"),
         ("algorithms", 0, "variants"), ("algorithms", 0, "variants", 0), ("algorithms", 0, "variants", 0, "F"),
         ("algorithms", 0, "variants", 0, "K"), ("algorithms", 0, "variants", 0, "name"), ("algorithms", 1),
         ("sweep",), ("sweep", "optimiser.CR"), ("sweep", "u_max"), ("sweep", "F"), ("sweep", "window.dw"),
         ("sweep", "nonsense.key"), ("optimiser", "CRR"), ("bogus",)]

scalars = st.one_of(
    st.none(), st.booleans(), st.integers(-10**6, 10**6), st.integers(), st.floats(allow_nan=True),
    st.floats(-3, 3), st.sampled_from([0, 1, -1, 0.0, 0.005, 0.05, 1e-300, 1e300, 2, 5, 25, 0.5, 1.0]),
    st.text(max_size=12), st.sampled_from(["mde", "oracle", "rand/1/bin", "rand/2/dir", "lp", "dask", "..", "",
                                           "current-to-rand/1", "nsga2", "dc_motor"]))
# keys: arbitrary short text, plus a few that once broke the one-line error (a newline, rich markup)
keys = st.one_of(st.text(max_size=6), st.sampled_from(["\n", "a\nb", "[/]", "[bold]x", "\x1b[31m", "\t"]))
values = st.recursive(scalars, lambda inner: st.one_of(st.lists(inner, max_size=7),
                                                       st.dictionaries(keys, inner, max_size=3)),
                      max_leaves=12)


def _put(raw, path, value, delete):
    node = raw
    for step in path[:-1]:
        try:
            node = node[step]
        except (KeyError, IndexError, TypeError):
            return
    last = path[-1]
    try:
        if delete:
            del node[last]
        else:
            node[last] = value
    except (KeyError, IndexError, TypeError):
        pass


@st.composite
def mutated_configs(draw):
    """The small DC config with one to four keys set to generated values or deleted."""
    raw = small_raw("fuzz", sweep={})
    for _ in range(draw(st.integers(1, 4))):
        _put(raw, draw(st.sampled_from(PATHS)), draw(values), draw(st.booleans()) and draw(st.booleans()))
    return raw


def dump_yaml(raw) -> str:
    """A generated config as YAML text (its repr as a YAML string when yaml cannot represent it)."""
    try:
        return yaml.safe_dump(raw, sort_keys=False)
    except (yaml.YAMLError, ValueError):  # e.g. a key yaml cannot represent
        return yaml.safe_dump(str(raw))


@st.composite
def mutated_yaml(draw):
    """configs/exp1.yaml's text with one to five character or line edits."""
    lines = FUZZ_YAML.read_text().splitlines(keepends=True)
    for _ in range(draw(st.integers(1, 5))):
        op = draw(st.sampled_from(["insert", "delete", "replace", "dup_line", "drop_line", "swap_lines", "indent"]))
        text = "".join(lines)
        i = draw(st.integers(0, max(len(text) - 1, 0)))
        junk = draw(st.text(alphabet=":-[]{}'\"\n #&*!%|>,?@`\t\\0123456789.eE+\x00\x07\x1b\x85", min_size=1, max_size=6))
        if op == "insert":
            text = text[:i] + junk + text[i:]
        elif op == "delete":
            text = text[:i] + text[i + draw(st.integers(1, 20)):]
        elif op == "replace":
            text = text[:i] + junk + text[i + len(junk):]
        lines = text.splitlines(keepends=True) or [""]
        j = draw(st.integers(0, len(lines) - 1))
        if op == "dup_line":
            lines.insert(j, lines[j])
        elif op == "drop_line":
            del lines[j]
            lines = lines or [""]
        elif op == "swap_lines":
            k = draw(st.integers(0, len(lines) - 1))
            lines[j], lines[k] = lines[k], lines[j]
        elif op == "indent":
            lines[j] = "  " + lines[j]
    return "".join(lines)


# --- the worked examples (tests/examples/): an installed plugin package, a Dask cluster of processes ---

def install_package(source: Path, where: Path) -> Path:
    """``pip install`` the package folder ``source`` into ``where``/site, as a user's ``pip install``
    would (its entry points included), with no network and without touching this venv: no index,
    no dependencies, and the venv's own setuptools as the build backend. The folder is copied
    first, since a build writes into it. Returns the site folder, for ``PYTHONPATH``.

    A venv whose setuptools cannot build a wheel (before 70.1, without the wheel package) skips the
    test locally and fails it in CI, where the [test] extra installs one that can."""
    import importlib.metadata
    import shutil

    import pytest

    try:
        version = tuple(int(p) for p in importlib.metadata.version("setuptools").split(".")[:2])
    except importlib.metadata.PackageNotFoundError:
        version = (0, 0)
    try:
        importlib.metadata.version("wheel")
        has_wheel = True
    except importlib.metadata.PackageNotFoundError:
        has_wheel = False
    if version < (70, 1) and not has_wheel:
        why = f"setuptools {'.'.join(map(str, version))} cannot build a wheel here (the [test] extra installs one that can)"
        (pytest.fail if os.environ.get("CI") else pytest.skip)(why)
    copy_ = where / "src"
    shutil.copytree(source, copy_, ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__"))
    site = where / "site"
    proc = subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--no-build-isolation",
                           "--no-index", "--disable-pip-version-check", "--target", str(site), str(copy_)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return site


def with_path(*folders: Path) -> dict[str, str]:
    """The environment variable PYTHONPATH with ``folders`` first, then this process's (the tests run
    motorde from a checkout that way)."""
    return {"PYTHONPATH": os.pathsep.join([*map(str, folders), *filter(None, [os.environ.get("PYTHONPATH")])])}


def process_cluster(n_workers: int = 2, path: tuple[Path, ...] = ()):
    """A Dask LocalCluster of ``n_workers`` worker processes (one thread each), with the folders
    ``path`` first on their module path: they import motorde, and the plugins a run names, by
    themselves. (A spawned process starts from its parent's ``sys.path``, not from PYTHONPATH, so
    ``path`` goes on this process's ``sys.path`` while the workers start, and off again.)"""
    import contextlib

    from distributed import LocalCluster

    @contextlib.contextmanager
    def cluster():
        added = [str(p) for p in path if str(p) not in sys.path]
        sys.path[:0] = added
        try:
            c = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True, protocol="tcp://",
                             host="127.0.0.1", dashboard_address=None)
        finally:
            for p in added:
                sys.path.remove(p)
        with c:
            yield c

    return cluster()


# --- a plant for the generic on-line family (tests/problems/test_online_window.py, tests/cli) ----

# a damped oscillator driven by u: x0' = x1, x1' = -p0 x0 - p1 x1 + p2 u (linear in p, so the
# Jacobians are short enough to write and to get wrong on purpose)


def rhs(t, x, u, p):
    return np.stack([x[:, 1], -p[:, 0] * x[:, 0] - p[:, 1] * x[:, 1] + p[:, 2] * u], axis=1)


def jac_x(t, x, u, p):
    J = np.zeros((x.shape[0], 2, 2))
    J[:, 0, 1] = 1.0
    J[:, 1, 0], J[:, 1, 1] = -p[:, 0], -p[:, 1]
    return J


def jac_p(t, x, u, p):
    J = np.zeros((x.shape[0], 2, 3))
    J[:, 1, 0], J[:, 1, 1], J[:, 1, 2] = -x[:, 0], -x[:, 1], u
    return J


@njit(cache=False)
def rhs_jit(t, x, u, p, out):
    out[0] = x[1]
    out[1] = -p[0] * x[0] - p[1] * x[1] + p[2] * u


@njit(cache=False)
def jac_x_jit(t, x, u, p, out):
    out[0, 0], out[0, 1] = 0.0, 1.0
    out[1, 0], out[1, 1] = -p[0], -p[1]


@njit(cache=False)
def jac_p_jit(t, x, u, p, out):
    out[0, 0], out[0, 1], out[0, 2] = 0.0, 0.0, 0.0
    out[1, 0], out[1, 1], out[1, 2] = -x[0], -x[1], u


def law(t, x, r, P, gains):
    return (P[:, 0] * x[0] + gains["k"] * (r - x[0]) - x[1]) / P[:, 2]


@njit(cache=False)
def law_jit(t, x, r, p, g):
    return (p[0] * x[0] + g[0] * (r - x[0]) - x[1]) / p[2]


def p_true(t):
    return np.tile([4.0, 0.5, 2.0], (t.shape[0], 1))


def oscillator(**over) -> ow.Plant:
    fields = dict(n_x=2, n_p=3, rhs=rhs, jac_x=jac_x, jac_p=jac_p, p_true=p_true, p_nominal=(4.0, 0.5, 2.0),
                  x0=(0.2, 0.0), jit=(rhs_jit, jac_x_jit, jac_p_jit))
    return ow.Plant(**{**fields, **over})
