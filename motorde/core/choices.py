"""Option lists as named tuples whose field names are their values.

``FILTER_KINDS = choices("FilterKinds", "ema two_tap none")`` is the tuple
``("ema", "two_tap", "none")`` (usable as a schema ``choices`` and with ``.index``), and
``FILTER_KINDS.two_tap == "two_tap"``, so code that branches on an option names it through its
list: a misspelt or removed value fails at import instead of never matching. The position of a
value is its integer code wherever compiled code needs one (see ``motorde.kernels.dc.codes``).
"""
from __future__ import annotations

from collections import namedtuple


def choices(type_name: str, values: str) -> tuple[str, ...]:
    """A named tuple of the space-separated ``values`` (each a Python identifier), in order."""
    shadowed = {"index", "count"} & set(values.split())
    if shadowed:  # a field of that name would hide tuple.index / tuple.count
        raise ValueError(f"option values {sorted(shadowed)} clash with tuple methods")
    cls = namedtuple(type_name, values)
    return cls._make(cls._fields)
