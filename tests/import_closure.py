"""The modules of `meansend` a stage script imports, directly or not, found statically (ast).

Every `import meansend.x` and `from meansend.x import y` counts, at module top or inside a
function (the stages import their libraries inside `main`), and so does every relative
import inside the package. Importing `meansend.a.b` runs `meansend/__init__.py` and
`meansend/a/__init__.py` too, so those count as imported, with what they import.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = "meansend"


def module_file(name: str, root: Path = ROOT) -> Path | None:
    """The file of dotted module `name` (a module or a package's __init__), or None."""
    base = root.joinpath(*name.split("."))
    for candidate in (base.with_suffix(".py"), base / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None


def _module_name(path: Path, root: Path) -> str:
    parts = list(path.relative_to(root).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _imported_names(path: Path, root: Path) -> set[str]:
    """The dotted names `path` imports that may be modules of the package (and their parents)."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    here = _module_name(path, root) if path.is_relative_to(root / PACKAGE) else ""
    is_package = path.name == "__init__.py"
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parts = here.split(".")
                keep = len(parts) - node.level + (1 if is_package else 0)
                base = ".".join(parts[:keep] + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            names.add(base)
            # `from meansend.x import y`: y is a submodule or a name defined in meansend.x
            names.update(f"{base}.{alias.name}" for alias in node.names)
    return {n for n in names if n == PACKAGE or n.startswith(PACKAGE + ".")}


def import_closure(script: Path, root: Path = ROOT) -> set[Path]:
    """Every file of the package that running `script` imports, relative to `root`."""
    seen: set[Path] = set()
    todo = [script]
    while todo:
        path = todo.pop()
        for name in _imported_names(path, root):
            parts = name.split(".")
            for i in range(1, len(parts) + 1):  # the parents' __init__ files run first
                found = module_file(".".join(parts[:i]), root)
                if found is not None and found not in seen:
                    seen.add(found)
                    todo.append(found)
    return {p.relative_to(root) for p in seen}
