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
