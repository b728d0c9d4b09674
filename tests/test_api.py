"""motorde.api, re-exported from motorde: real signatures, frames compare() accepts, and the
session of docs/api.md executed block by block."""
from __future__ import annotations

import inspect
import pydoc
import re
from pathlib import Path

import motorde
from motorde.core import plugins

DOC = Path(__file__).resolve().parents[1] / "docs" / "api.md"


def test_help_shows_typed_signatures():
    text = pydoc.render_doc(motorde.run, renderer=pydoc.plaintext)
    assert "run(config: 'str | Path | Mapping', *, out: 'str | Path | None' = None" in text and "plugins:" in text
    for name in motorde.api.__all__:
        obj = getattr(motorde, name)
        assert obj is getattr(motorde.api, name)
        if inspect.isfunction(obj):
            assert obj.__doc__ and all(p.annotation is not inspect.Parameter.empty
                                       for p in inspect.signature(obj).parameters.values()), name


def test_the_documented_session_runs(tmp_path, monkeypatch):
    """Every ```python block of docs/api.md, in order, in one namespace, in a fresh folder."""
    blocks = re.findall(r"```python\n(.*?)```", DOC.read_text(encoding="utf-8"), re.S)
    assert len(blocks) >= 5
    monkeypatch.chdir(tmp_path)
    namespace: dict = {"__name__": "__docs_api__"}
    try:
        for i, code in enumerate(blocks):
            # dont_inherit: the blocks run as a notebook would, without this file's __future__ imports
            exec(compile(code, f"docs/api.md block {i + 1}", "exec", dont_inherit=True), namespace)
    finally:
        from motorde.optimisers import registry

        registry.ONLINE_OPTIMISERS.pop("keep_seeds", None)
        plugins._owners.pop(("optimiser", "keep_seeds"), None)
    frame = namespace["frame"]
    assert {"experiment", "point", "base_seed", "source", "run_key"} <= set(frame.columns)
    # the session's own optimiser counts in its runs' provenance
    assert set(namespace["mine"].frame["plugins"]) == {"__main__=session"}
