"""What a YAML file is: one function decides, from the mapping itself (its ``base:`` chain merged).

=================  =====================================================  ====================
kind               recognised by                                          read by
=================  =====================================================  ====================
``"study"``        a top-level ``study:`` and no ``reading:``             ``motorde readings``
``"overlay"``      a top-level ``reading:`` mapping                       ``--reading``
``"calibration"``  a top-level ``calibration:``                           ``motorde calibrate``
``"experiment"``   anything else (its ``family:``, DC motor by default)   ``motorde run``
=================  =====================================================  ====================

The checks run in the rows' order: a study names its overlays under ``study:``, so a top-level
``reading:`` makes a file an overlay whatever else it holds, and an overlay is never run alone.
"""
from __future__ import annotations

from typing import Literal

Kind = Literal["study", "overlay", "calibration", "experiment"]
KINDS: tuple[Kind, ...] = ("study", "overlay", "calibration", "experiment")


def config_kind(raw: object) -> Kind:
    """The kind of a loaded config mapping (anything that is not a mapping is an "experiment",
    whose own checks then say what is wrong with it)."""
    if not isinstance(raw, dict):
        return "experiment"
    if "study" in raw and "reading" not in raw:
        return "study"
    if "reading" in raw:
        return "overlay"
    if "calibration" in raw:
        return "calibration"
    return "experiment"
