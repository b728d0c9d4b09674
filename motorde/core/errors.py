"""User-facing errors. The CLI prints their message as one line and exits 2, no traceback."""
from __future__ import annotations

from typing import Any


class UserError(Exception):
    """Any error caused by what the user asked for, not by a bug."""


class ConfigError(UserError):
    """A config field with a wrong value: names the field path, the value and what is allowed."""

    def __init__(self, path: str, value: Any, allowed: str):
        self.path, self.value, self.allowed = path, value, allowed
        super().__init__(f"{path}: {_short(value)} is not valid; allowed: {allowed}")


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."
