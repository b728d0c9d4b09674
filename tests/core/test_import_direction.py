"""Imports point one way: core < plants = controllers < problems < optimisers < the families'
registry < runner < analysis < the families < study < cli, and ``motorde.kernels`` imports nothing
else of the project.

Every module of ``motorde/`` and ``cli/`` (installed as ``motorde_cli``) is parsed with ``ast``;
every ``import`` counts, the deferred ones inside functions included, because a deferred import
still makes the importer depend on the imported module. So does a string that names a project
module (``importlib.import_module("motorde...")``, ``resources.files("motorde...")``, a registry
of module names): a dependency spelt as text is still a dependency. The test fails on an
import against the order and on any cycle between modules.
"""
from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = {"motorde": ROOT / "motorde", "motorde_cli": ROOT / "cli"}

# rank of each layer, by the package under ``motorde``; a module may import modules of its own rank
# or below. The families sit on top of the machinery they use (runner, analysis), as plugins do:
# the runner, the report and the CLI reach a family through the registry ``motorde.families``
# (its ``__init__``), which ranks low and names each built-in family's module as text.
LAYERS = {"core": 0, "plants": 1, "controllers": 1, "problems": 2, "optimisers": 3, "families": 4, "runner": 5,
          "analysis": 6, "family": 7, "study": 8, "api": 9, "cli": 9}
FAMILIES = "motorde.families"
KERNELS = "motorde.kernels"

# The package entry point: ``motorde.run_experiment`` re-exports the runner's, and ``motorde.run`` etc.
# the API's (motorde/api.py, rank "api"), both deferred imports,
# so ``import motorde`` stays light). The root package holds nothing else but ``__version__``,
# which every layer may read, so it ranks as core apart from this one edge.
ALLOWED = {("motorde", "motorde.runner.runner"), ("motorde", "motorde.api")}
# The registry's built-in families: ``motorde.families`` names their modules (loaded on first use),
# the way a plugin's entry point names its module; nothing below the families imports them.
ALLOWED |= {(FAMILIES, f"{FAMILIES}.{name}.family") for name in ("dc_motor", "cvt", "benchmarks", "online")}

# Known violations still to be removed, each with its reason. The test fails while an edge listed
# here no longer exists, so the list cannot outlive the fault it excuses.
PENDING: set[tuple[str, str]] = {
    # the report still assembles the CVT sections and the reading study's itself (family report hooks next)
    ("motorde.analysis.report", "motorde.families.cvt.report"),
    ("motorde.analysis.report", "motorde.study.sections"),
}


# Modules whose string constants are a catalogue of names, never imported: kernels/twins.py lists
# each kernel's numpy reference by its dotted path (a table for readers and its test), and imports
# nothing of the project.
NAMES_ONLY = {"motorde.kernels.twins"}


def modules() -> dict[str, Path]:
    """{dotted module name: file} of every project module (a package is its ``__init__``)."""
    out = {}
    for pkg, base in PACKAGES.items():
        for path in sorted(base.rglob("*.py")):
            parts = [pkg, *path.relative_to(base).with_suffix("").parts]
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join(parts)] = path
    return out


def imports(name: str, path: Path, known: dict[str, Path]) -> set[str]:
    """Project modules that ``name`` imports anywhere in its file (top level or inside functions)."""
    is_pkg = path.name == "__init__.py"
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif (isinstance(node, ast.Constant) and isinstance(node.value, str) and node.value in known
              and name not in NAMES_ONLY):
            targets = [node.value]  # a module named as text: import_module, resources.files, registries
        elif isinstance(node, ast.ImportFrom):
            if node.level:  # relative: resolve against this module's package
                base = name.split(".") if is_pkg else name.split(".")[:-1]
                base = base[: len(base) - (node.level - 1)]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            # ``from pkg import sub`` imports the submodule when there is one, else a name of pkg
            targets = [f"{mod}.{a.name}" if f"{mod}.{a.name}" in known else mod for a in node.names]
        else:
            continue
        for t in targets:
            while t and t not in known:  # ``import a.b.c`` of a non-module attribute: its module
                t = t.rpartition(".")[0]
            if t and t != name:
                found.add(t)
    return found


def graph() -> dict[str, set[str]]:
    known = modules()
    return {name: imports(name, path, known) for name, path in known.items()}


def rank(module: str) -> float:
    """Layer rank of a project module; kernels rank below everything (anyone may call them)."""
    if module == "motorde":
        return LAYERS["core"]
    if module == KERNELS or module.startswith(KERNELS + "."):
        return -1
    if module.split(".")[0] == "motorde_cli":
        return LAYERS["cli"]
    if module.startswith(FAMILIES + "."):  # a family's own modules; the registry is "families"
        return LAYERS["family"]
    layer = module.split(".")[1]
    assert layer in LAYERS, f"{module}: package {layer!r} has no layer; add it to LAYERS (and docs/architecture.md)"
    return LAYERS[layer]


def violation(src: str, dst: str) -> str | None:
    if src == KERNELS or src.startswith(KERNELS + "."):
        if not (dst == KERNELS or dst.startswith(KERNELS + ".")):
            return "motorde.kernels may import nothing else of the project"
        return None
    if rank(dst) > rank(src):
        return "imports upwards"
    return None


def _cycles(g: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan, iterative)."""
    index, low, on, stack, out, counter = {}, {}, set(), [], [], [0]
    for root in g:
        if root in index:
            continue
        work = [(root, iter(sorted(g[root])))]
        index[root] = low[root] = counter[0]
        counter[0] += 1
        stack.append(root)
        on.add(root)
        while work:
            v, it = work[-1]
            for w in it:
                if w not in index:
                    index[w] = low[w] = counter[0]
                    counter[0] += 1
                    stack.append(w)
                    on.add(w)
                    work.append((w, iter(sorted(g.get(w, ())))))
                    break
                if w in on:
                    low[v] = min(low[v], index[w])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[v])
                if low[v] == index[v]:
                    comp = []
                    while True:
                        w = stack.pop()
                        on.discard(w)
                        comp.append(w)
                        if w == v:
                            break
                    if len(comp) > 1:
                        out.append(sorted(comp))
    return out


def test_every_package_has_a_layer():
    for name in modules():
        rank(name)


def test_no_import_runs_against_the_layer_order():
    bad = [f"{src} -> {dst}: {why}" for src, dsts in graph().items() for dst in sorted(dsts)
           if (src, dst) not in ALLOWED | PENDING and (why := violation(src, dst))]
    assert not bad, "\n".join(bad)


def test_no_cycle_between_modules():
    g = {src: {d for d in dsts if (src, d) not in ALLOWED | PENDING} for src, dsts in graph().items()}
    cycles = _cycles(g)
    assert not cycles, "import cycles: " + "; ".join(" <-> ".join(c) for c in cycles)


def test_allowed_and_pending_edges_still_exist():
    """An excused edge that is gone must leave the lists (PENDING empties after the merge)."""
    g = graph()
    gone = sorted(f"{s} -> {d}" for s, d in ALLOWED | PENDING if d not in g.get(s, set()))
    assert not gone, "no longer imported, remove from ALLOWED/PENDING: " + ", ".join(gone)


def test_the_parser_sees_deferred_and_relative_imports(tmp_path):
    """The parser itself: an import inside a function, a relative one and a module named as text
    are all edges."""
    pkg = tmp_path / "motorde" / "optimisers"
    pkg.mkdir(parents=True)
    (pkg / "x.py").write_text("from . import y\n\ndef f():\n    from motorde.analysis.tables import fmt\n"
                              "    return resources.files('motorde.analysis.published')\n")
    known = {"motorde.optimisers.x": pkg / "x.py", "motorde.optimisers.y": pkg / "y.py",
             "motorde.analysis.tables": tmp_path / "t.py", "motorde.analysis.published": tmp_path / "p.py"}
    found = imports("motorde.optimisers.x", pkg / "x.py", known)
    assert found == {"motorde.optimisers.y", "motorde.analysis.tables", "motorde.analysis.published"}
    assert violation("motorde.optimisers.x", "motorde.analysis.tables") == "imports upwards"
