"""``motorde --plugin MODULE``: taken out of the command line before click parses it, so that it
works anywhere on the line and for every command (``FullHelpGroup.parse_args``)."""
from __future__ import annotations

from typing import Callable

from motorde.core import plugins


def split_plugin_args(args: list[str]) -> tuple[list[str], list[str]]:
    """(plugin specs, the other arguments) of ``args``; ``--`` ends the options as usual."""
    specs, rest, i = [], [], 0
    while i < len(args):
        a = args[i]
        if a == "--":
            rest += args[i:]
            break
        if a == "--plugin" and i + 1 < len(args):
            specs.append(args[i + 1])
            i += 2
            continue
        if a.startswith("--plugin="):
            specs.append(a[len("--plugin="):])
        else:
            rest.append(a)
        i += 1
    return specs, rest


def load_cli_plugins(args: list[str], resilient: bool, fail: Callable[[str], None]) -> list[str]:
    """Import the installed plugins and those named by ``--plugin``; the rest of ``args``.

    A plugin that fails calls ``fail`` with its one line (unless ``resilient``: shell
    completion must never print errors)."""
    specs, rest = split_plugin_args(args)
    plugins.reset_requested()  # one invocation's --plugin, also when several run in one process (tests)
    try:
        plugins.request(specs)
    except plugins.PluginError as exc:
        if not resilient:
            fail(str(exc))
    return rest
