"""Result loading for `motorde stats`: ``<results>/<experiment>/runs.csv`` (+ per-run npz).

Partial results are expected: an unreadable runs.csv falls back to ``runs/*.json``, rows
without a seed are dropped, duplicate (algorithm, variant, seed) rows keep the last, and every
such repair is named in ``warnings``.
"""
from __future__ import annotations

import io
import os
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np
import pandas as pd

from motorde.core.errors import UserError
from motorde.core.loading import (bytes_io, file_problem, is_dir, is_regular_file, load_json_file, load_yaml_file,
                                  open_regular)
from motorde.core.machine import FINGERPRINT_COLUMNS
from motorde.core.names import safe_name
from motorde.runner.config import flatten

REQUIRED_COLUMNS = ("experiment", "algorithm", "variant", "seed", "mean_abs_error")
SHIPPED_CONFIGS = Path(__file__).resolve().parents[2] / "configs"  # the repository's configs/
NOT_SETTINGS = ("experiment", "seeds", "jobs", "backend", "scheduler", "out", "description", "sweep", "sweep_point")
# Settings that change the random stream and nothing else: runs under any of their values are the
# same experiment. optimiser.index_sampler: both samplers draw the same distribution of DE indices
# (issue 26; the results before it used argsort, the stream-robustness comparison of
# docs/reproduction.md needs them as the paper's experiments).
STREAM_ONLY = ("optimiser.index_sampler",)


def _stream_choices(key: str) -> tuple:
    from motorde.optimisers.de_variants import INDEX_SAMPLERS

    return {"optimiser.index_sampler": tuple(INDEX_SAMPLERS)}[key]


def stream_variants(cfg: dict) -> list[dict]:
    """``cfg`` under every combination of the values of its ``STREAM_ONLY`` keys (``cfg`` first)."""
    out = [cfg]
    for key in STREAM_ONLY:
        section, leaf = key.split(".")
        if not isinstance(cfg.get(section), dict) or leaf not in cfg[section]:
            continue
        out = [{**c, section: {**c[section], leaf: v}} for c in out
               for v in [c[section][leaf]] + [x for x in _stream_choices(key) if x != c[section][leaf]]]
    return out


@lru_cache(maxsize=None)
def _shipped(folder: str) -> dict:
    """{experiment: resolved config} of the top-level ``configs/*.yaml`` (calibration configs left out)."""
    from motorde.runner.config import load_yaml, resolve_config
    from motorde.runner.kind import config_kind

    out = {}
    for path in sorted(Path(folder).glob("*.yaml")):
        try:
            raw = load_yaml(path)
            if config_kind(raw) == "experiment" and isinstance(raw, dict) and not raw.get("sweep"):
                cfg = resolve_config(raw)
                out.setdefault(cfg["experiment"], (path.name, cfg))
        except UserError:
            continue
    return out


def shipped_config(name: str) -> tuple[str, dict] | None:
    """(file name, resolved config) of the shipped config of experiment ``name``, if any."""
    return _shipped(str(SHIPPED_CONFIGS)).get(name)


def settings_diff(cfg: dict, reference: dict) -> list[str]:
    """Dotted keys of ``cfg`` whose values differ from ``reference`` (execution keys and
    ``STREAM_ONLY`` ignored). A key ``cfg`` lacks is not a difference: its runs predate that
    option, which ran at its default."""
    a = {k: v for k, v in flatten(cfg).items() if k.split(".")[0] not in NOT_SETTINGS and k not in STREAM_ONLY}
    b = {k: v for k, v in flatten(reference).items() if k.split(".")[0] not in NOT_SETTINGS}
    return sorted(k for k in a if a[k] != b.get(k))


def _infer_family(df: pd.DataFrame) -> str:
    """The family a runs.csv came from, by its columns (when no resolved config was kept)."""
    cols = set(df.columns)
    if "mean_abs_error" in cols:
        return "dc_motor"
    if {"problem", "igd"} <= cols:
        return "benchmarks"
    if cols & {"phi1", "phi1_min"}:
        return "cvt"
    return "dc_motor"


class ArrayCache:
    """The per-run arrays the report drew, kept in ``report/figure_data.npz`` so the report can be
    redrawn where the per-run npz files are not (they are git-ignored: a fresh clone).

    Keys are ``<experiment>/<run_id>/<array>``; a run id holds its run_key's first 12 hex digits,
    so a cached array is only used for the very run it came from. Only the arrays a figure read
    are kept (``record``), and the file is written byte-for-byte reproducibly (fixed zip times).
    """

    def __init__(self, sources=()):
        self.stored: dict[str, dict[str, np.ndarray]] = {}  # run prefix -> {array: value}, first source wins
        for src in sources:
            try:
                with open_regular(src, "arrays") as fh, np.load(fh) as z:
                    found = {}
                    for n in z.files:
                        prefix, _, key = n.rpartition("/")
                        found.setdefault(prefix, {})[key] = z[n]
            except Exception:  # noqa: BLE001 - a damaged cache (cut, bit-flipped, not an npz) is no cache
                continue
            for prefix, arrays in found.items():
                mine = self.stored.setdefault(prefix, {})
                for key, value in arrays.items():
                    mine.setdefault(key, value)  # a later source's copy would be dropped: do not inflate it
        self.used: dict[str, np.ndarray] = {}

    def get(self, prefix: str) -> dict | None:
        """{array: value} cached for ``<experiment>/<run_id>`` or None."""
        return dict(self.stored[prefix]) if prefix in self.stored else None

    def record(self, prefix: str, key: str, value) -> None:
        self.used[f"{prefix}/{key}"] = np.asarray(value)

    def write(self, path: Path) -> Path | None:
        import io
        import zipfile

        if not self.used:
            return None
        buf = io.BytesIO()
        with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as zf:
            for name in sorted(self.used):
                arr = io.BytesIO()
                np.lib.format.write_array(arr, np.ascontiguousarray(self.used[name]), allow_pickle=False)
                info = zipfile.ZipInfo(name + ".npy", date_time=(1980, 1, 1, 0, 0, 0))
                info.compress_type = zipfile.ZIP_DEFLATED
                zf.writestr(info, arr.getvalue())
        Path(path).write_bytes(buf.getvalue())
        return Path(path)


class _Recording(dict):
    """A run's arrays that note each one read into the cache."""

    def __init__(self, data: dict, cache: ArrayCache, prefix: str):
        super().__init__(data)
        self._cache, self._prefix = cache, prefix

    def __getitem__(self, key):
        value = super().__getitem__(key)
        self._cache.record(self._prefix, key, value)
        return value


def run_id_of(row) -> str:
    """``<algorithm>__<variant, / as ->__s<seed>__<run_key[:12]>``: the stem of a run's files
    (store.RunSpec.run_id), rebuilt from its row."""
    slug = str(row["variant"]).replace("/", "-")
    key = str(row.get("run_key", "") or "")
    return f"{row['algorithm']}__{slug}__s{int(row['seed']):03d}__{key[:12]}"


@dataclass
class Experiment:
    name: str
    dir: Path
    runs: pd.DataFrame
    config: dict = field(default_factory=dict)
    source: str = "runs.csv"
    config_source: str = ""      # resolved_config.yaml, or the shipped config whose config_hash matches
    cache: "ArrayCache | None" = None  # the report's figure cache, set by build_report
    _selected: tuple | None = field(default=None, repr=False, compare=False)  # (runs, {(alg, var): rows})

    @property
    def is_sweep_point(self) -> bool:
        return bool(self.config.get("sweep_point")) or "__" in self.name

    def paper_match(self) -> tuple[bool, str]:
        """Whether these runs used the shipped paper config of their experiment; else why not.

        Compared on the resolved settings (execution keys such as seeds left out), or, when no
        resolved config was kept, on the runs' config_hash."""
        if self.is_sweep_point:
            return False, "a sweep point"
        shipped = shipped_config(self.name)
        if shipped is None:
            return False, f"no shipped config configs/{self.name}.yaml"
        fname, ref = shipped
        if self.config_source.startswith("configs/"):
            return True, ""
        if self.config_source == "resolved_config.yaml":
            diff = settings_diff(self.config, ref)
            if diff:
                more = f" and {len(diff) - 6} more" if len(diff) > 6 else ""
                return False, f"settings differ from configs/{fname}: {', '.join(diff[:6])}{more}"
            return True, ""
        return False, "no resolved_config.yaml and the config_hash differs from the shipped config's"

    @property
    def family(self) -> str:
        return str(self.config.get("family", "dc_motor"))

    def u_bounds(self) -> tuple[float, float]:
        ct = self.config.get("controller", {}) or {}
        return float(ct.get("u_min", np.nan)), float(ct.get("u_max", np.nan))

    def select(self, algorithm: str, variant: str | None = None) -> pd.DataFrame:
        """The rows of one algorithm (and variant). Shared between calls: read it, do not modify it.

        One report asks for the same groups several hundred times (tables, tests, claims,
        figures; ~1 ms each); they are kept per ``runs`` frame, so replacing ``runs`` (as the
        reading study's seed cut does) starts afresh and nothing outlives this object."""
        if self._selected is None or self._selected[0] is not self.runs:
            self._selected = (self.runs, {})
        memo = self._selected[1]
        key = (algorithm, variant)
        if key not in memo:
            df = self.runs[self.runs["algorithm"] == algorithm]
            memo[key] = df[df["variant"] == variant] if variant is not None else df
        return memo[key]

    def configured(self) -> list[tuple[str, str]]:
        """(algorithm, variant) pairs of the resolved config, else those present in runs."""
        pairs = []
        for alg in self.config.get("algorithms", []) or []:
            for var in alg.get("variants", []) or [{"name": alg.get("name")}]:
                pairs.append((str(alg.get("name")), str(var.get("name"))))
        for a, v in self.runs[["algorithm", "variant"]].drop_duplicates().itertuples(index=False):
            if (a, v) not in pairs:
                pairs.append((a, v))
        return pairs

    def expected_seeds(self, algorithm: str) -> list[int]:
        if algorithm in ("oracle", "nominal") and not any((self.config.get("plant", {}) or {}).get("noise_std", [0]) or [0]):
            return [0]
        n = self.config.get("seeds")
        present = set(int(s) for s in self.runs["seed"].dropna())
        upto = max([int(n)] if isinstance(n, int) else [0]) if n is not None else 0
        return sorted(set(range(upto)) | present) if upto else sorted(present)

    def npz_path(self, row) -> Path | None:
        """The run's ``runs/<run_id>.npz`` when it is a regular file here. A run id built from data
        that is not a plain file name (an algorithm named ``../x``) names no file of this folder."""
        rid = run_id_of(row)
        if not safe_name(rid):
            return None
        stem, _, key = rid.rpartition("__")
        runs = self.dir / "runs"
        if key and is_regular_file(runs / f"{rid}.npz"):
            return runs / f"{rid}.npz"
        hits = sorted(h for h in runs.glob(_glob_escape(stem + "__") + "*.npz") if is_regular_file(h))
        return hits[0] if hits else None

    def run_id(self, row) -> str:
        return run_id_of(row)

    def load_arrays(self, row) -> dict | None:
        """The run's per-run arrays: its npz, else the report's figure cache (``cache``). A file
        that cannot be read back whole (cut, bit-flipped, not an npz) counts as absent."""
        p = self.npz_path(row)
        data = None
        if p is not None:
            try:
                with open_regular(p, "arrays") as fh, np.load(fh) as z:
                    data = {k: z[k] for k in z.files}
            except Exception:  # noqa: BLE001 - zipfile, zlib and numpy errors alike: not readable
                data = None
        prefix = f"{self.name}/{self.run_id(row)}"
        if data is None and self.cache is not None:
            data = self.cache.get(prefix)
        if data is None or self.cache is None:
            return data
        return _Recording(data, self.cache, prefix)


def _glob_escape(text: str) -> str:
    import glob

    return glob.escape(text)


def _read_runs(exp_dir: Path, warnings: list[str]) -> tuple[pd.DataFrame | None, str]:
    from motorde.runner.store import COMMON_COLUMNS
    from motorde.runner.runs_table import REQUIRED_CSV_COLUMNS, parse_runs_csv

    csv = exp_dir / "runs.csv"
    partial = None
    if os.path.lexists(csv):
        # Beside per-run files the csv is the store's own and must carry its run keys (a header
        # without them was edited, and the json files are read instead); a table alone, made
        # elsewhere, needs only the identity columns the statistics group by.
        store = is_dir(exp_dir / "runs") and any((exp_dir / "runs").glob("*.json"))
        try:
            data = bytes_io(csv, "table").getvalue()
        except UserError as exc:
            partial, problem = None, f"unreadable ({str(exc).split(': ', 1)[-1]})"
        else:
            partial, problem = parse_runs_csv(data, required=REQUIRED_CSV_COLUMNS if store else COMMON_COLUMNS)
            if problem is None:  # parsed as before, so report numbers stay as they were
                return pd.read_csv(io.BytesIO(data)), "runs.csv"
        warnings.append(f"{exp_dir.name}: runs.csv {problem}; reading runs/*.json instead")
    rows = []
    for p in sorted((exp_dir / "runs").glob("*.json")) if is_dir(exp_dir / "runs") else []:
        try:
            row = load_json_file(p)
        except UserError as exc:
            warnings.append(f"{exp_dir.name}: {p.name} unreadable ({str(exc).split(': ', 1)[-1]}), skipped")
            continue
        if not isinstance(row, dict):  # valid JSON, but no result row ([1, 2], null, 1e999)
            warnings.append(f"{exp_dir.name}: {p.name} holds {type(row).__name__}, not a result row; skipped")
            continue
        rows.append(row)
    if rows:
        warnings.append(f"{exp_dir.name}: no usable runs.csv; {len(rows)} run(s) read from runs/*.json")
        return pd.DataFrame(rows), "runs/*.json"
    if partial is not None and len(partial):
        warnings.append(f"{exp_dir.name}: no runs/*.json; only the {len(partial)} whole row(s) of runs.csv used")
        return partial, "runs.csv (whole rows)"
    return None, ""


def _coerce(df: pd.DataFrame) -> pd.DataFrame:
    df = df.copy()
    df["seed"] = pd.to_numeric(df["seed"], errors="coerce")
    df = df[df["seed"].notna()].copy()
    df["seed"] = df["seed"].astype(int)
    for col in ("mean_abs_error", "max_abs_error", "std_abs_error", "n_error_samples", "mean_nds", "u_min",
                "u_max", "u_violations", "infeasible_choices"):
        if col in df:
            df[col] = pd.to_numeric(df[col].replace({"inf": np.inf, "-inf": -np.inf}), errors="coerce")
    if "diverged" in df:
        df["diverged"] = df["diverged"].map(lambda v: str(v).strip().lower() in ("true", "1", "1.0"))
    else:
        df["diverged"] = False
    df["algorithm"] = df["algorithm"].astype(str)
    df["variant"] = df["variant"].astype(str)
    return df


def config_shape_problem(cfg) -> str | None:
    """What makes a resolved config unusable for the analysis (None if nothing): every key it
    gives that the family's schema knows must have the schema's shape (a section a mapping, a
    number a number, ...), and ``algorithms`` a list of named mappings. Keys the schema does not
    know are allowed (a config of another motorde version), and so are missing ones (defaults)."""
    from motorde.core.schema import Field, _type_ok
    from motorde.runner.config import FAMILY_MODULES, common_schema
    from motorde.families import get_family

    if not isinstance(cfg, dict):
        return f"a {type(cfg).__name__}, not a mapping"
    family = cfg.get("family", "dc_motor")
    if not isinstance(family, str):
        return f"family {family!r} is not one of {', '.join(FAMILY_MODULES)}"
    if family not in FAMILY_MODULES:
        _load_named_plugins(cfg)
    # a family whose plugin is not here: its runs are read with the sections every config has
    own = get_family(family).SCHEMA if family in FAMILY_MODULES else {}
    schema = {**common_schema(tuple(FAMILY_MODULES)), **own}

    def walk(given: dict, spec: dict, path: str) -> str | None:
        for key, value in given.items():
            sub = spec.get(key) if isinstance(key, str) else None
            where = f"{path}{key}"
            if sub is None or key == "algorithms":
                continue
            if not isinstance(sub, Field):
                if value is not None and not isinstance(value, dict):
                    return f"{where} is not a mapping"
                problem = walk(value or {}, sub, where + ".")
                if problem:
                    return problem
            elif value is None:
                if not sub.nullable and sub.default is not None:
                    return f"{where} is null"
            elif not _type_ok(sub.kind, value):
                return f"{where} is not {sub.kind.__name__}"
            elif sub.kind is list and sub.item is not None and not all(
                    v is None or _type_ok(sub.item.kind, v) for v in value):
                return f"{where} holds an item that is not {sub.item.kind.__name__}"
        return None

    problem = walk(cfg, schema, "")
    if problem:
        return problem
    algs = cfg.get("algorithms", [])
    if not isinstance(algs, list):
        return "algorithms is not a list"
    for i, a in enumerate(algs):
        if not isinstance(a, dict) or not isinstance(a.get("name"), str):
            return f"algorithms[{i}] is not a mapping with a name"
        if not isinstance(a.get("params", {}) or {}, dict):
            return f"algorithms[{i}].params is not a mapping"
        variants = a.get("variants", []) or []
        if not isinstance(variants, list) or not all(isinstance(v, dict) and isinstance(v.get("name"), str)
                                                     for v in variants):
            return f"algorithms[{i}].variants is not a list of named mappings"
    if not isinstance(cfg.get("sweep_point", {}) or {}, dict):
        return "sweep_point is not a mapping"
    return None


def _load_named_plugins(cfg: dict) -> None:
    """Import the plugins a resolved config names (and the installed ones), so that the report
    knows the family they registered; one that cannot be imported here is passed over (the runs
    are still read, with the common sections)."""
    from motorde.core import plugins

    named = cfg.get("plugins") or []
    if not isinstance(named, list):
        return
    try:
        plugins.load_entry_points()
    except plugins.PluginError:
        pass
    for spec in named:
        if isinstance(spec, str):
            try:
                plugins.load([spec])
            except plugins.PluginError:
                pass


def _resolved_config(exp_dir: Path, warnings: list[str]) -> dict:
    """The folder's resolved_config.yaml when it is a usable config (bounded read, shape checked);
    {} otherwise, with a warning naming what is wrong."""
    rc = exp_dir / "resolved_config.yaml"
    if not os.path.lexists(rc):
        return {}
    try:
        cfg = load_yaml_file(rc, "resolved config") or {}
    except UserError as exc:
        warnings.append(f"{exp_dir.name}: resolved_config.yaml unreadable ({str(exc).split(': ', 1)[-1]}); ignored")
        return {}
    problem = config_shape_problem(cfg)
    if problem:
        warnings.append(f"{exp_dir.name}: resolved_config.yaml not usable ({problem}); ignored")
        return {}
    return cfg


def _hash_of_resolved(cfg: dict) -> str | None:
    """The config_hash the runs of a resolved config carry (None if it cannot be computed)."""
    from motorde.runner.config import config_hash

    try:
        return config_hash({k: v for k, v in cfg.items() if k != "sweep_point"})
    except Exception:  # noqa: BLE001 - a config of another version: no hash to match
        return None


def _one_config(exp_dir: Path, df: pd.DataFrame, cfg: dict, warnings: list[str]) -> tuple[pd.DataFrame, dict]:
    """The rows of one config when runs.csv holds several (it keeps every config's rows, keyed by
    config_hash): those of resolved_config.yaml's config, else of the shipped config (a fresh
    clone), else the first group; the others are named in a warning. -> (rows, cfg for them)."""
    if "config_hash" not in df or len(df) == 0:
        return df, cfg
    hashes = df["config_hash"].map(lambda v: "" if v is None or (isinstance(v, float) and v != v) else str(v))
    groups = list(dict.fromkeys(hashes))
    if len(groups) < 2:
        return df, cfg
    from motorde.runner.config import config_hash

    mine = _hash_of_resolved(cfg) if cfg else None
    shipped = shipped_config(exp_dir.name)
    theirs = config_hash(shipped[1]) if shipped is not None else None
    want = mine if mine in groups else theirs if theirs in groups else groups[0]
    keep = hashes == want
    others = [g or "(none)" for g in groups if g != want]
    warnings.append(f"{exp_dir.name}: runs.csv holds the rows of {len(groups)} configs; the {int(keep.sum())} of "
                    f"config_hash {want or '(none)'} are used, {int((~keep).sum())} of config_hash "
                    f"{', '.join(others[:3])}{' ...' if len(others) > 3 else ''} are kept but left out")
    return df[keep].reset_index(drop=True), (cfg if want == mine else {})


def platforms(frame: pd.DataFrame) -> pd.DataFrame:
    """The platform fingerprints (``core.machine``) of a runs frame: one row per fingerprint, with
    its parts and run count, most runs first; rows made before runs carried one are ``unrecorded``."""
    if frame.empty:
        return pd.DataFrame(columns=FINGERPRINT_COLUMNS + ["runs"])
    fp = pd.DataFrame({c: frame[c] if c in frame else np.nan for c in FINGERPRINT_COLUMNS}, index=frame.index)
    fp = fp.astype(object).where(fp.notna(), "unrecorded").astype(str)
    counts = fp.value_counts(sort=False).rename("runs").reset_index()
    return counts.sort_values(["runs", "platform"], ascending=[False, True], ignore_index=True)


def platform_note(frame: pd.DataFrame) -> str | None:
    """A sentence naming the fingerprints when the runs of ``frame`` come from more than one
    (their last bits may differ: docs/reproduction.md, "Same numbers on another machine")."""
    table = platforms(frame)
    if len(table) < 2:
        return None
    parts = [f"{r.platform} ({r.runs} run(s): {r.cpu_isa}, BLAS {r.blas_core}, numpy {r.numpy_version}, "
             f"scipy {r.scipy_version}, numba {r.numba_version})" for r in table.itertuples()]
    return (f"the runs come from {len(table)} platform fingerprints, so their last bits may differ "
            f"(docs/reproduction.md, 'Same numbers on another machine'): " + "; ".join(parts))


def load_results(results_dir: Path, warnings: list[str] | None = None) -> dict[str, Experiment]:
    """Every ``<results_dir>/<experiment>/`` holding runs; UserError when there is none."""
    warnings = [] if warnings is None else warnings
    results_dir = Path(results_dir)
    why = file_problem(results_dir)
    if why is None:
        raise UserError(f"results dir {results_dir}: is not a directory")
    if why != "is a directory":
        raise UserError(f"results dir {results_dir}: {'not found' if why == 'file not found' else why}")
    out: dict[str, Experiment] = {}
    try:
        entries = sorted(p for p in results_dir.iterdir() if is_dir(p))
    except OSError as exc:
        raise UserError(f"results dir {results_dir}: {exc.strerror or type(exc).__name__}") from None
    for exp_dir in entries:
        if not (os.path.lexists(exp_dir / "runs.csv") or is_dir(exp_dir / "runs")):
            continue
        df, source = _read_runs(exp_dir, warnings)
        if df is None:
            warnings.append(f"{exp_dir.name}: no runs found")
            continue
        cfg = _resolved_config(exp_dir, warnings)
        df, cfg = _one_config(exp_dir, df, cfg, warnings)
        cfg_source = "resolved_config.yaml" if cfg else ""
        if not cfg:
            # resolved_config.yaml is git-ignored: on a fresh clone the shipped config stands in,
            # but only when it hashes to the config_hash the runs were made with (under any value
            # of a STREAM_ONLY key: runs of the argsort stream keep the shipped config's settings)
            from motorde.runner.config import config_hash

            shipped = shipped_config(exp_dir.name)
            hashes = set(df["config_hash"].dropna().astype(str)) if "config_hash" in df else set()
            same = [c for c in (stream_variants(shipped[1]) if shipped is not None and len(hashes) == 1 else [])
                    if config_hash(c) in hashes]
            if same:
                # seeds is not in the hash: the runs present say how many there were
                cfg = {k: v for k, v in same[0].items() if k != "seeds"}
                cfg_source = f"configs/{shipped[0]} (same config_hash)"
            else:
                cfg = {"family": _infer_family(df)}
        # Other families (CVT, benchmarks) share only the common columns.
        required = REQUIRED_COLUMNS if str(cfg.get("family", "dc_motor")) == "dc_motor" else REQUIRED_COLUMNS[:4]
        missing = [c for c in required if c not in df.columns]
        if missing:
            warnings.append(f"{exp_dir.name}: {source} lacks column(s) {', '.join(missing)}; skipped")
            continue
        df = _coerce(df)
        dup = df.duplicated(["algorithm", "variant", "seed"], keep="last")
        if dup.any():
            warnings.append(f"{exp_dir.name}: {int(dup.sum())} duplicate (algorithm, variant, seed) row(s); "
                            "the last of each is used")
            df = df[~dup]
        out[exp_dir.name] = Experiment(exp_dir.name, exp_dir, df.reset_index(drop=True), cfg, source, cfg_source)
    if not out:
        raise UserError(f"results dir {results_dir}: no <experiment>/runs.csv found")
    return out
