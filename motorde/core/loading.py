"""Bounded reads: the one loader of every YAML, JSON and table file motorde reads.

Configs, ``base:`` files, reading overlays, study files, ``--set`` values, resolved configs, run
json files, runs.csv and run npz files all go through here, so each read has the same limits:

* **regular files only**, checked with ``stat`` *before* the file is opened (a FIFO, socket or
  device is refused, so nothing can block on it) and again on the opened descriptor (opened
  with O_NONBLOCK, in case the path was swapped for a FIFO between the two);
* **a size limit** per kind of file (``LIMITS``), checked on the stat and on the bytes read;
* for YAML: nesting depth ``MAX_YAML_DEPTH``, ``MAX_YAML_NODES`` values once aliases are
  expanded (counted on the node graph, never expanded: an alias bomb is refused at once), no
  alias inside the list or mapping it names, no key given twice, YAML 1.2 exponent floats
  (``5e-3`` is a number) at any depth;
* for JSON: nesting depth ``MAX_JSON_DEPTH``.

Every refusal is a :class:`~motorde.core.errors.UserError` of one line naming the file.
"""
from __future__ import annotations

import errno
import io
import json
import os
import re
import stat
from pathlib import Path
from typing import Any, BinaryIO

import yaml

from motorde.core.errors import UserError

# Shipped configs are a few KB, a few levels deep and a few hundred nodes; the limits are far above
# that and far below what makes the YAML parser or the checks slow (docs/reliability.md).
MAX_CONFIG_BYTES = 256 * 1024     # a config, base, overlay, study file or resolved_config.yaml
MAX_YAML_DEPTH = 64               # nesting of mappings / lists
MAX_YAML_NODES = 200_000          # nodes after alias expansion (an "alias bomb" has billions)
MAX_SET_BYTES = 64 * 1024         # one --set value
MAX_RUN_JSON_BYTES = 1 << 20      # one run's result row (a few KB)
MAX_JSON_DEPTH = 64
MAX_TABLE_BYTES = 1 << 30         # runs.csv and the reading study's tables (200,000 runs of ~2 KB fit)
MAX_NPZ_BYTES = 4 << 30           # one run's arrays (MAX_RUN_BYTES of memory, compressed)

LIMITS = {"config": MAX_CONFIG_BYTES, "run file": MAX_RUN_JSON_BYTES, "table": MAX_TABLE_BYTES,
          "arrays": MAX_NPZ_BYTES}

# YAML 1.1 reads 5e-3 and 1.0e9 as strings (its floats need a dot and a signed exponent); YAML 1.2
# and every user read them as numbers.
_FLOAT_12 = re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$")

_OPEN_ERRORS = {errno.ENOENT: "file not found", errno.ELOOP: "a symbolic link loop",
                errno.EACCES: "permission denied (not readable)", errno.EPERM: "permission denied",
                errno.ENAMETOOLONG: "file name too long", errno.ENOTDIR: "a part of the path is not a folder"}


def os_problem(exc: OSError) -> str:
    """An OSError of a read as the few words a message needs."""
    return _OPEN_ERRORS.get(exc.errno, f"cannot be read ({exc.strerror or type(exc).__name__})")


def _kind(mode: int) -> str:
    return ("a FIFO (named pipe)" if stat.S_ISFIFO(mode) else "a socket" if stat.S_ISSOCK(mode)
            else "a device" if stat.S_ISCHR(mode) or stat.S_ISBLK(mode) else "not a regular file")


def file_problem(path: str | Path) -> str | None:
    """None if ``path`` is a regular file (symbolic links followed), else why not, without opening it."""
    try:
        st = os.stat(path)
    except OSError as exc:
        return os_problem(exc)
    except ValueError:  # a NUL in the path
        return "not a valid file name"
    if stat.S_ISDIR(st.st_mode):
        return "is a directory"
    if not stat.S_ISREG(st.st_mode):
        return f"is {_kind(st.st_mode)}, expected a regular file"
    return None


def is_regular_file(path: str | Path) -> bool:
    """``Path.is_file`` that never raises (an over-long name, a NUL, a loop) and never opens."""
    return file_problem(path) is None


def exists(path: str | Path) -> bool:
    """``Path.exists`` that never raises (ENAMETOOLONG, ELOOP, EACCES: not there for us)."""
    try:
        os.stat(path)
    except (OSError, ValueError):
        return False
    return True


def is_dir(path: str | Path) -> bool:
    """``Path.is_dir`` that never raises."""
    try:
        return stat.S_ISDIR(os.stat(path).st_mode)
    except (OSError, ValueError):
        return False


def open_regular(path: str | Path, what: str = "config", limit: int | None = None) -> BinaryIO:
    """``path`` opened for reading (binary), refusing what is not a regular file of at most
    ``limit`` bytes (default ``LIMITS[what]``) before it is opened. UserError, one line."""
    p = Path(path)
    limit = LIMITS.get(what, MAX_CONFIG_BYTES) if limit is None else limit
    try:
        st = os.stat(p)
    except OSError as exc:
        raise UserError(f"{what} {p}: {os_problem(exc)}") from None
    except ValueError:
        raise UserError(f"{what} {p!r}: not a valid file name") from None
    if stat.S_ISDIR(st.st_mode):
        raise UserError(f"{what} {p}: is a directory, expected a {'YAML' if what == 'config' else 'regular'} file")
    if not stat.S_ISREG(st.st_mode):
        raise UserError(f"{what} {p}: is {_kind(st.st_mode)}, expected a regular "
                        f"{'YAML ' if what == 'config' else ''}file")
    if st.st_size > limit:
        raise UserError(f"{what} {p}: {st.st_size} bytes; allowed: at most {limit} bytes ({_size(limit)})")
    try:
        # O_NONBLOCK: if the file was swapped for a FIFO since the stat, open must not wait for a writer
        fd = os.open(p, os.O_RDONLY | os.O_NONBLOCK)
    except OSError as exc:
        raise UserError(f"{what} {p}: {os_problem(exc)}") from None
    fh = os.fdopen(fd, "rb")
    if not stat.S_ISREG(os.fstat(fh.fileno()).st_mode):
        fh.close()
        raise UserError(f"{what} {p}: not a regular file")
    return fh


def _size(n: int) -> str:
    for unit, shift in (("GiB", 30), ("MiB", 20), ("KiB", 10)):
        if n >= 1 << shift:
            return f"{n / (1 << shift):g} {unit}"
    return f"{n} bytes"


def read_bytes(path: str | Path, what: str = "config", limit: int | None = None) -> bytes:
    """The bytes of a regular file of at most ``limit`` bytes (see :func:`open_regular`)."""
    limit = LIMITS.get(what, MAX_CONFIG_BYTES) if limit is None else limit
    try:
        with open_regular(path, what, limit) as fh:
            data = fh.read(limit + 1)
    except OSError as exc:
        raise UserError(f"{what} {path}: {os_problem(exc)}") from None
    if len(data) > limit:
        raise UserError(f"{what} {path}: more than {limit} bytes; allowed: at most {limit}")
    return data


def read_text(path: str | Path, what: str = "config", limit: int | None = None) -> str:
    """:func:`read_bytes` decoded as UTF-8 (UserError if it is not)."""
    try:
        return read_bytes(path, what, limit).decode("utf-8")
    except UnicodeDecodeError:
        raise UserError(f"{what} {path}: not a text file (not UTF-8)") from None


# --- YAML --------------------------------------------------------------------------------------

class LimitError(Exception):
    """A limit of the YAML loader was hit; the message says which (turned into a UserError)."""


class BoundedLoader(yaml.SafeLoader):
    """SafeLoader with a depth limit, an expanded-size limit, duplicate keys refused and YAML 1.2
    exponent floats."""

    _depth = 0

    def fetch_flow_collection_start(self, TokenClass):
        # the scanner reads ahead of the composer; a flow nesting ([[[...) is stopped here, before
        # its bookkeeping (one possible key per level, checked at every token) grows quadratic
        if self.flow_level >= MAX_YAML_DEPTH:
            raise LimitError(f"nested more than {MAX_YAML_DEPTH} levels deep (line {self.line + 1})")
        super().fetch_flow_collection_start(TokenClass)

    def compose_node(self, parent, index):
        self._depth += 1
        try:
            if self._depth > MAX_YAML_DEPTH:
                mark = self.peek_event().start_mark
                raise LimitError(f"nested more than {MAX_YAML_DEPTH} levels deep (line {mark.line + 1})")
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def compose_document(self):
        node = super().compose_document()
        _check_expanded_size(node)
        return node

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen: dict = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key = self.construct_object(key_node, deep=True)
                try:
                    first = seen.setdefault(key, key_node)
                except TypeError:  # an unhashable key: SafeLoader reports it
                    continue
                if first is not key_node:
                    raise LimitError(f"key {key!r} given twice (lines {first.start_mark.line + 1} and "
                                     f"{key_node.start_mark.line + 1})")
        return super().construct_mapping(node, deep=deep)


BoundedLoader.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT_12, list("-+0123456789."))


def _check_expanded_size(root) -> None:
    """Count the nodes ``root`` stands for with every alias expanded, without expanding them
    (each shared node is counted once per use, its size computed once)."""
    sizes: dict[int, int] = {}
    pending = object()
    stack = [(root, False)]
    while stack:
        node, children_done = stack.pop()
        nid = id(node)
        if children_done:
            kids = _children(node)
            sizes[nid] = 1 + sum(sizes[id(k)] for k in kids)
            if sizes[nid] > MAX_YAML_NODES:
                raise LimitError(f"more than {MAX_YAML_NODES} values once its aliases (*name) are expanded")
            continue
        if nid in sizes:
            if sizes[nid] is pending:
                raise LimitError("an alias (*name) refers to the list or mapping that contains it")
            continue
        sizes[nid] = pending  # type: ignore[assignment]
        stack.append((node, True))
        stack.extend((k, False) for k in _children(node) if id(k) not in sizes or sizes[id(k)] is pending)


def _children(node) -> list:
    if isinstance(node, yaml.MappingNode):
        return [n for pair in node.value for n in pair]
    if isinstance(node, yaml.SequenceNode):
        return list(node.value)
    return []


def parse_yaml(text: str, where: str, what: str = "config") -> Any:
    """Parse YAML text under the loader limits; UserError ``<what> <where>: ...`` on any problem."""
    loader = None
    try:
        loader = BoundedLoader(text)  # PyYAML's reader checks the characters here already
        return loader.get_single_data()
    except LimitError as exc:
        raise UserError(f"{what} {where}: {exc}") from None
    except yaml.reader.ReaderError as exc:  # PyYAML's reader refuses control characters up front
        line = text.count("\n", 0, exc.position) + 1
        column = exc.position - (text.rfind("\n", 0, exc.position) + 1) + 1
        raise UserError(f"{what} {where}: not valid YAML (character #x{exc.character:04X} at line {line}, "
                        f"column {column}; allowed: printable characters, tab and line breaks)") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        at = f" (line {mark.line + 1}, column {mark.column + 1})" if mark else ""
        raise UserError(f"{what} {where}: not valid YAML{at}") from None
    except RecursionError:  # a safety net: the depth limit should catch this first
        raise UserError(f"{what} {where}: nested too deeply") from None
    finally:
        if loader is not None:
            loader.dispose()


def load_yaml_file(path: str | Path, what: str = "config", limit: int | None = None) -> Any:
    """A YAML file's value, read and parsed under the limits (UserError, one line)."""
    return parse_yaml(read_text(path, what, limit), str(path), what)


# --- JSON --------------------------------------------------------------------------------------

def _json_depth_ok(data: bytes | str) -> bool:
    """Whether brackets nest at most MAX_JSON_DEPTH deep (counted outside strings, before parsing:
    the json module recurses once per level)."""
    text = data.decode("utf-8", "replace") if isinstance(data, bytes) else data
    if text.count("[") + text.count("{") <= MAX_JSON_DEPTH:
        return True
    depth, in_str, esc = 0, False, False
    for ch in text:
        if in_str:
            if esc:
                esc = False
            elif ch == "\\":
                esc = True
            elif ch == '"':
                in_str = False
        elif ch == '"':
            in_str = True
        elif ch in "[{":
            depth += 1
            if depth > MAX_JSON_DEPTH:
                return False
        elif ch in "]}":
            depth -= 1
    return True


def parse_json(data: bytes | str, where: str, what: str = "run file") -> Any:
    """A JSON document's value under the depth limit; UserError naming ``where`` otherwise."""
    if not _json_depth_ok(data):
        raise UserError(f"{what} {where}: nested more than {MAX_JSON_DEPTH} levels deep")
    try:
        return json.loads(data)
    except UnicodeDecodeError:
        raise UserError(f"{what} {where}: not a text file (not UTF-8)") from None
    except ValueError as exc:  # JSONDecodeError
        raise UserError(f"{what} {where}: not valid JSON ({str(exc).split(':')[0]})") from None
    except RecursionError:
        raise UserError(f"{what} {where}: nested too deeply") from None


def load_json_file(path: str | Path, what: str = "run file", limit: int | None = None) -> Any:
    """A JSON file's value, read and parsed under the limits (UserError, one line)."""
    return parse_json(read_bytes(path, what, limit), str(path), what)


def load_json_object(path: str | Path, what: str = "run file") -> dict:
    """A JSON file that must hold an object (a run's result row); UserError otherwise."""
    value = load_json_file(path, what)
    if not isinstance(value, dict):
        raise UserError(f"{what} {path}: holds {type(value).__name__}, not an object of result columns")
    return value


def bytes_io(path: str | Path, what: str = "table", limit: int | None = None) -> io.BytesIO:
    """A file's bytes in memory, read under the limits (for pandas and numpy readers)."""
    return io.BytesIO(read_bytes(path, what, limit))
