"""One-line error output shared by every command."""
from __future__ import annotations

from rich.console import Console
from rich.markup import escape


def one_line(message: str) -> str:
    """``message`` as one printable line: control characters (a newline in a YAML key, say)
    become their backslash escapes, so an error always stays on the single line it promises."""
    return "".join(ch if ch.isprintable() else repr(ch)[1:-1] for ch in message)


def print_error(console: Console, message: str) -> None:
    """Print ``error: message`` on one line. The message carries user text (keys, values, file
    names), so it is escaped for rich: a key such as ``[/]`` is shown as typed, not parsed as markup."""
    console.print(f"[bold red]error:[/] {escape(one_line(message))}", highlight=False, soft_wrap=True)


def check_range(flag: str, value, low: float | None, high: float | None, what: str = "an integer",
                low_open: bool = False, high_open: bool = False) -> None:
    """UserError (one line) unless ``value`` lies in the flag's stated range; NaN and infinities
    are outside every range. Ranges are written as in config errors: [low, high] or (low, high)."""
    import math

    from motorde.core.errors import UserError

    if value is None:
        return
    x = float(value)
    bad = not math.isfinite(x) or (low is not None and (x < low or (low_open and x == low))) \
        or (high is not None and (x > high or (high_open and x == high)))
    if bad:
        lo = "-inf" if low is None else f"{low:g}"
        hi = "inf" if high is None else f"{high:g}"
        raise UserError(f"{flag}: {value!r} is not valid; allowed: {what} in {'(' if low_open or low is None else '['}"
                        f"{lo}, {hi}{')' if high_open or high is None else ']'}")
