"""The package layout: no import cycles, layers that read one way, public APIs between packages.

Check it with::

    python -m pytest tests/test_layout.py

Every module under ``jaxrotor/`` is parsed with :mod:`ast` (nothing is imported) and every
import of a jaxrotor module counts: at module level, inside a function (a function-level
import is a cycle in disguise) or under ``if TYPE_CHECKING``. The rules:

* no cycle at all in the module import graph;
* the components (a subpackage or a top-level module of ``jaxrotor``) import only from
  components in lower layers (:data:`LAYERS`), never from one beside or above them, and
  nothing imports from the top-level ``jaxrotor/__init__.py``;
* an import from another component names that component's top (``from ..aero import X``,
  never ``from ..aero._bem import X``), and a name of its public API: its ``__all__`` for a
  package, a name without a leading underscore for a module; ``jaxrotor._validate`` and
  ``jaxrotor._settings`` are private to ``jaxrotor`` and shared by all its subpackages;
* no module imports an underscore name from another module (helpers shared within a
  package have plain names in its private modules);
* each package's ``__all__`` is exactly the jaxrotor names its ``__init__`` imports.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "jaxrotor"

#: The components from the bottom up; a component imports only from earlier layers.
LAYERS = (
    ("errors",),
    ("_validate", "_settings", "units"),
    ("numerics",),
    ("turbine",),
    ("aero", "structure", "wind", "control"),
    ("system",),
    ("sweeps", "analysis"),
    ("io", "plots"),
    ("cli",),
)
RANK = {c: i for i, layer in enumerate(LAYERS) for c in layer}
#: Private top-level modules shared by every component.
SHARED_PRIVATE = ("_validate", "_settings")
#: Every subpackage and public module, an attribute of ``jaxrotor`` after ``import jaxrotor``.
SUBPACKAGES = ("turbine", "aero", "structure", "wind", "control", "system", "numerics", "io", "cli", "sweeps",
               "plots", "errors", "units", "analysis")


def _modules() -> dict[str, tuple[Path, bool]]:
    """Dotted module name -> (path, is a package ``__init__``)."""
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        if parts[-1] == "__init__":
            out[".".join(parts[:-1])] = (path, True)
        else:
            out[".".join(parts)] = (path, False)
    return out


MODULES = _modules()


class Import:
    """One imported name: ``from <source> import <name>`` (``name`` None for ``import x.y``),
    resolved to the module it loads (``source.name`` when that is a module, else ``source``)."""

    def __init__(self, importer: str, line: int, source: str, name: str | None):
        self.importer, self.line, self.source, self.name = importer, line, source, name
        sub = f"{source}.{name}"
        self.module = sub if name is not None and sub in MODULES else source

    def __str__(self) -> str:
        what = f"from {self.source} import {self.name}" if self.name else f"import {self.source}"
        return f"{MODULES[self.importer][0].relative_to(PACKAGE.parent)}:{self.line}: {what}"


def _imports(name: str) -> list[Import]:
    path, is_package = MODULES[name]
    package = name if is_package else name.rpartition(".")[0]
    out = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            out += [Import(name, node.lineno, a.name, None) for a in node.names
                    if a.name.split(".")[0] == "jaxrotor"]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                source = ".".join(base + ([node.module] if node.module else []))
            else:
                source = node.module or ""
            if source.split(".")[0] == "jaxrotor":
                out += [Import(name, node.lineno, source, a.name) for a in node.names]
    return out


IMPORTS = [imp for name in MODULES for imp in _imports(name)]


def _component(module: str) -> str | None:
    """``jaxrotor.aero._bem`` -> ``aero``; None for ``jaxrotor`` itself."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else None


def _all(module: str) -> list[str] | None:
    """The module's ``__all__`` (a literal list or tuple of strings), or None."""
    for node in ast.parse(MODULES[module][0].read_text()).body:
        if isinstance(node, ast.Assign) and any(isinstance(t, ast.Name) and t.id == "__all__" for t in node.targets):
            return list(ast.literal_eval(node.value))
    return None


def test_imports_resolve():
    """Every jaxrotor import names a module that exists (the checker sees the whole graph)."""
    bad = [str(imp) for imp in IMPORTS if imp.module not in MODULES]
    assert not bad, "imports of modules that do not exist:\n" + "\n".join(bad)


def _cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module, or a self-import (Tarjan)."""
    index, low, stack, on_stack, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(edges.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1 or v in edges.get(v, ()):
                out.append(sorted(comp))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return out


def test_no_import_cycles():
    edges: dict[str, set[str]] = {}
    for imp in IMPORTS:
        edges.setdefault(imp.importer, set()).add(imp.module)
    cycles = _cycles(edges)
    detail = [" <-> ".join(c) + "\n    " + "\n    ".join(
        str(i) for i in IMPORTS if i.importer in c and i.module in c) for c in cycles]
    assert not cycles, "import cycles:\n" + "\n".join(detail)


def test_every_component_has_a_layer():
    found = {_component(m) for m in MODULES} - {None}
    assert found == set(RANK), f"components without a layer: {sorted(found - set(RANK))}; " \
                               f"layers without a component: {sorted(set(RANK) - found)}"


def test_layers():
    """No component imports from one in its own or a higher layer, nor from ``jaxrotor/__init__``."""
    bad = []
    for imp in IMPORTS:
        src, dst = _component(imp.importer), _component(imp.module)
        if dst is None:
            bad.append(f"{imp}  (the top-level jaxrotor/__init__.py is for users, not for the package)")
        elif src is not None and src != dst and RANK[dst] >= RANK[src]:
            bad.append(f"{imp}  ({src}, layer {RANK[src]}, imports {dst}, layer {RANK[dst]})")
    assert not bad, "layer violations (see LAYERS):\n" + "\n".join(bad)


def test_only_public_names_cross_components():
    bad = []
    for imp in IMPORTS:
        src, dst = _component(imp.importer), _component(imp.module)
        if src is None or src == dst or dst is None:
            continue
        top = f"jaxrotor.{dst}"
        if imp.source == "jaxrotor" and imp.module == top:  # from .. import _validate / errors / units
            if dst.startswith("_") and dst not in SHARED_PRIVATE:
                bad.append(f"{imp}  (a private top-level module)")
            continue
        if imp.source != top:
            bad.append(f"{imp}  (reaches into {imp.source}: import from {top} instead)")
            continue
        if imp.name is None:
            continue
        public = _all(top) if MODULES[top][1] else None
        if public is not None and imp.name not in public:
            bad.append(f"{imp}  ({imp.name!r} is not in {top}.__all__)")
        elif imp.name.startswith("_"):
            bad.append(f"{imp}  (a private name of {top})")
    assert not bad, "imports across components that bypass the public API:\n" + "\n".join(bad)


def test_no_private_names_imported_from_other_modules():
    """Private modules are imported within their package; underscore *names* not at all."""
    bad = [str(imp) for imp in IMPORTS
           if imp.name is not None and imp.name.startswith("_") and imp.module == imp.source]
    assert not bad, "underscore names imported from another module:\n" + "\n".join(bad)


@pytest.mark.parametrize("package", sorted(m for m, (_, is_pkg) in MODULES.items() if is_pkg))
def test_all_is_what_the_package_imports(package):
    """A package's public API is exactly what its ``__init__`` imports from jaxrotor."""
    imported = {imp.name for imp in IMPORTS if imp.importer == package and imp.name is not None}
    imported = {n for n in imported if not n.startswith("_")}
    public = _all(package)
    assert public is not None, f"{package}: no __all__"
    assert len(public) == len(set(public)), f"{package}.__all__ lists a name twice"
    assert set(public) == imported, (f"{package}.__all__ and its imports differ: only in __all__ "
                                     f"{sorted(set(public) - imported)}, only imported {sorted(imported - set(public))}")


def test_import_jaxrotor_reaches_every_subpackage():
    """In a fresh interpreter, ``import jaxrotor`` alone makes every subpackage an attribute."""
    code = ("import jaxrotor as jr; missing = [n for n in %r if not hasattr(jr, n)]; "
            "print(missing); raise SystemExit(bool(missing))") % (SUBPACKAGES,)
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=PACKAGE.parent)
    assert run.returncode == 0, f"not attributes after import jaxrotor: {run.stdout}{run.stderr}"


def test_test_files_have_unique_names():
    """The test folders have no ``__init__.py`` (pytest's rootdir imports): two test files of one
    name in two folders would stop the whole collection."""
    names = sorted(p.name for p in Path(__file__).parent.rglob("test_*.py"))
    doubles = sorted({n for n in names if names.count(n) > 1})
    assert not doubles, f"test files with the same name in two folders: {doubles}"


def test_no_control_characters_in_the_sources():
    r"""A docstring's ``\beta`` written through a non-raw string becomes a backspace: no
    source file holds a control character but newline and tab."""
    root = PACKAGE.parent
    bad = []
    for path in [*PACKAGE.rglob("*.py"), *(root / "tests").rglob("*.py"), *(root / "benchmarks").rglob("*.py"),
                 root / "README.md"]:
        text = path.read_text()
        bad += [f"{path.relative_to(root)}:{text.count(chr(10), 0, i) + 1}: {ascii(c)}"
                for i, c in enumerate(text) if ord(c) < 32 and c not in "\n\t"]
    assert not bad, bad
