"""The package's modules import each other without cycles (issue 14: ``_fast``/``solver`` and
``chain``/``urdf`` used to import each other, one of them inside a function)."""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "dqfabrik"


def _module(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path) -> set[str]:
    """Every dqfabrik module ``path`` imports, at the top or inside a function."""
    mod = _module(path)
    package = mod if path.name == "__init__.py" else mod.rsplit(".", 1)[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                name = ".".join(base + ([node.module] if node.module else []))
            else:
                name = node.module or ""
            names = [name] + [f"{name}.{a.name}" for a in node.names]
        elif isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        else:
            continue
        out.update(n for n in names if n.startswith("dqfabrik"))
    return out


def test_no_import_cycles():
    """No dqfabrik module reaches itself through the modules it imports (``bench``, which
    runs everything, and the package's ``__init__`` re-exports are left out)."""
    paths = [p for p in PACKAGE.rglob("*.py") if "bench" not in p.parts]
    modules = {_module(p): p for p in paths}
    graph = {
        m: {i for i in _imports(p) if i in modules and i != m and i != "dqfabrik"}
        for m, p in modules.items()
    }

    def reach(start: str) -> set[str]:
        seen, todo = set(), list(graph[start])
        while todo:
            m = todo.pop()
            if m not in seen:
                seen.add(m)
                todo.extend(graph[m])
        return seen

    cycles = [m for m in graph if m in reach(m)]
    assert not cycles, f"import cycles through {cycles}"
