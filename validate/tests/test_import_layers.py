"""The validation layer's import graph (issue 36): no module imports itself
through others, function-local imports included, and each subpackage
imports only those below it:

    history > compare > campaign > report > metrics > files > the top-level modules

(__main__.py, which wires the subcommands, may import any of them.)

    /usr/bin/python3 validate/tests/test_import_layers.py

prints the graph's figures and any cycle or upward import.
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "sphsw_validate"
# Lowest first; a module of a layer imports only its own layer and those before it.
LAYERS = ("", "files", "metrics", "report", "campaign", "compare", "history")
TOP_LEVEL = {"errors", "constants", "locations", "git", "version", "_build_info"}


def modules() -> dict[str, Path]:
    """'files.fields' -> its file, for every module of the package but the tests."""
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE)
        if rel.parts[0] == "tests":
            continue
        name = ".".join(rel.with_suffix("").parts)
        out[name.removesuffix(".__init__") if name != "__init__" else ""] = path
    return out


def imports(name: str, path: Path, known: dict[str, Path]) -> set[str]:
    """The package's modules that `name` imports, anywhere in its file (a
    function-local import too); `from . import x` counts as x when x is a module."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.ImportFrom):
            if node.level == 0:
                if not (node.module or "").startswith("sphsw_validate"):
                    continue
                base = (node.module or "").removeprefix("sphsw_validate").lstrip(".")
            else:
                parts = package.split(".") if package else []
                parts = parts[:len(parts) - (node.level - 1)] if node.level > 1 else parts
                base = ".".join(p for p in [*parts, node.module or ""] if p)
            for alias in node.names:
                sub = f"{base}.{alias.name}" if base else alias.name
                out.add(sub if sub in known else base)
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name == "validate" or alias.name.startswith("sphsw_validate."):
                    out.add(alias.name.removeprefix("validate").lstrip("."))
    out.discard(name)
    return {m for m in out if m in known}


def graph() -> dict[str, set[str]]:
    known = modules()
    return {name: imports(name, path, known) for name, path in known.items()}


def cycles(g: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(g[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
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

    for v in sorted(g):
        if v not in index:
            visit(v)
    return out


def layer(module: str) -> int | None:
    """The module's place in LAYERS; None for the wiring (__main__, the package)."""
    top = module.split(".")[0]
    if module in ("", "__main__"):
        return None
    return 0 if top in TOP_LEVEL else LAYERS.index(top)


def upward(g: dict[str, set[str]]) -> list[tuple[str, str]]:
    """(importer, imported) where a module imports a layer above its own."""
    return sorted((a, b) for a, bs in g.items() for b in bs
                  if layer(a) is not None and layer(b) is not None and layer(b) > layer(a))


def test_the_graph_was_read():
    g = graph()
    # the package's own wiring and a function-local import are seen
    assert {"campaign.command", "compare.command", "history.command"} <= g["__main__"]
    assert "report.campaign_report" in g["campaign.command"]
    assert len(g) > 50


def test_no_import_cycles():
    assert cycles(graph()) == []


def test_subpackages_import_only_those_below_them():
    assert upward(graph()) == []


def test_every_module_is_in_a_layer():
    assert all(m in ("", "__main__") or m.split(".")[0] in TOP_LEVEL | set(LAYERS)
               for m in graph())


if __name__ == "__main__":
    g = graph()
    print(f"{len(g)} modules, {sum(len(v) for v in g.values())} imports within the package "
          f"(function-local ones included)")
    print(f"cycles: {cycles(g) or 'none'}")
    print(f"imports of a layer above: {upward(g) or 'none'}")
    sys.exit(1 if cycles(g) or upward(g) else 0)
