"""The import graph of ``sizer`` runs one way: no module imports a higher layer, and no two
top-level packages or modules import each other (directly or round a longer circle).

Every ``import`` and ``from ... import`` of every module counts, the function-local ones too
(they are where start-up time hides an arrow). The layers, low to high:

0. helpers: units, errors, _schema, _ranges, _toml, _counts, _interrupt, _progress, _distributed,
   quantities (the registry of limited quantities: declarations, no model import) (and the
   package root, whose ``__init__`` imports the error types only);
1. the model (``model/``): the physics over plain data; it imports no input module;
2. the inputs: architecture, constraints, design (files validated into the model's data);
3. the analyses: analysis, transient, uncertainty, sizing;
4. the studies;
5. the reports;
6. the command line (``cli/``, ``__main__``).

A small made-up package in a temporary folder shows that the check does find an upward import
and a circle, so it cannot pass by finding nothing.
"""

from __future__ import annotations

import ast
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

SIZER = Path(__file__).resolve().parents[1] / "sizer"

#: layer of each top-level module or package of sizer (the package root is "")
LAYERS = {
    "": 0, "units": 0, "errors": 0, "_schema": 0, "_counts": 0, "_interrupt": 0, "_progress": 0,
    "_distributed": 0, "_ranges": 0, "_toml": 0, "quantities": 0,
    "model": 1,
    "architecture": 2, "constraints": 2, "design": 2, "inputs": 2,
    "analysis": 3, "transient": 3, "uncertainty": 3, "sizing": 3,
    "studies": 4,
    "reports": 5,
    "cli": 6, "__main__": 6,
}


def _modules(root: Path) -> dict:
    """{dotted module name: (path, is a package's __init__)} of the package at ``root``."""
    out = {}
    for path in sorted(root.rglob("*.py")):
        parts = (root.name,) + path.relative_to(root).with_suffix("").parts
        is_init = parts[-1] == "__init__"
        out[".".join(parts[:-1] if is_init else parts)] = (path, is_init)
    return out


def _imports(name: str, path: Path, is_init: bool, modules: dict) -> list:
    """[(line, imported module)] of one module, within the same top-level package: an
    ``from X import y`` counts as importing X.y when that is a module, else X."""
    package = name.split(".") if is_init else name.split(".")[:-1]
    root = name.split(".")[0]
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[:len(package) - (node.level - 1)]
                source = ".".join(base + ([node.module] if node.module else []))
            else:
                source = node.module or ""
            targets = [f"{source}.{a.name}" if f"{source}.{a.name}" in modules else source for a in node.names]
        else:
            continue
        for target in targets:
            if target == root or target.startswith(root + "."):
                # the longest prefix that is a module of the package
                parts = target.split(".")
                while ".".join(parts) not in modules and len(parts) > 1:
                    parts.pop()
                found.append((node.lineno, ".".join(parts)))
    return found


def _unit(module: str) -> str:
    """The top-level module or package a module belongs to ("" for the package root)."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


def import_graph(root: Path) -> list:
    """[(importing module, line, imported module)] between different top-level units."""
    modules = _modules(root)
    edges = []
    for name, (path, is_init) in modules.items():
        for line, target in _imports(name, path, is_init, modules):
            if _unit(name) != _unit(target):
                edges.append((name, line, target))
    return edges


def upward_imports(root: Path, layers: dict) -> list:
    """Every import of a higher layer, and every module whose top-level unit has no layer."""
    modules = _modules(root)
    unlisted = sorted({_unit(m) for m in modules} - set(layers))
    problems = [f"{root.name}.{u or '__init__'}: no layer assigned" for u in unlisted]
    for source, line, target in import_graph(root):
        low, high = layers.get(_unit(source)), layers.get(_unit(target))
        if low is not None and high is not None and high > low:
            problems.append(f"{source}:{line} imports {target} (layer {low} -> {high})")
    return problems


def import_circles(root: Path) -> list:
    """The groups of top-level units that import each other round a circle (Tarjan's strongly
    connected components of more than one unit), each sorted."""
    graph = {}
    for source, _, target in import_graph(root):
        graph.setdefault(_unit(source), set()).add(_unit(target))
        graph.setdefault(_unit(target), set())
    index, low, stack, on_stack, circles = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            group = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                group.append(w)
                if w == v:
                    break
            if len(group) > 1:
                circles.append(sorted(group))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return circles


def test_no_module_imports_a_higher_layer():
    assert upward_imports(SIZER, LAYERS) == []


def test_no_import_circle_between_top_level_units():
    assert import_circles(SIZER) == []


def test_reports_import_no_analysis_package():
    """Issue 18: results own what reports read, so the reports import none of the packages that
    compute (analysis, sizing, transient, uncertainty, studies), not even on call."""
    computing = ("analysis", "sizing", "transient", "uncertainty", "studies")
    arrows = [(s, line, t) for s, line, t in import_graph(SIZER)
              if s.startswith("sizer.reports") and t.split(".")[1:2] and t.split(".")[1] in computing]
    assert arrows == []


def test_the_graph_is_read_from_every_module():
    """The parser sees the known arrows, function-local ones included: the CLI's lazy import of
    the sizing (inside sizer size's run) and the reports' of the labels."""
    edges = {(s, t) for s, _, t in import_graph(SIZER)}
    assert ("sizer.cli.size", "sizer.sizing") in edges
    assert ("sizer.transient.event", "sizer.constraints") in edges        # function-local
    assert ("sizer.uncertainty.study", "sizer._distributed") in edges
    assert len(_modules(SIZER)) > 80


def _fake_package(tmp_path: Path, files: dict) -> Path:
    root = tmp_path / "fake"
    for rel, text in files.items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text), encoding="utf-8")
    return root


FAKE_LAYERS = {"": 0, "units": 0, "model": 1, "reports": 2, "cli": 3}


def test_the_check_finds_an_upward_import_and_a_circle(tmp_path):
    root = _fake_package(tmp_path, {
        "__init__.py": "",
        "units.py": "",
        "model/__init__.py": "from ..units import *\n",
        "model/physics.py": """\
            def curve():
                from ..reports.plots import draw      # upward, and inside a function
                return draw
            """,
        "reports/__init__.py": "",
        "reports/plots.py": "from fake.model import physics\n\ndef draw():\n    pass\n",
        "cli/__init__.py": "from .. import reports\nfrom ..model.physics import curve\n",
    })
    assert upward_imports(root, FAKE_LAYERS) == ["fake.model.physics:2 imports fake.reports.plots (layer 1 -> 2)"]
    assert import_circles(root) == [["model", "reports"]]
    # the same package with the arrow turned round passes
    (root / "model" / "physics.py").write_text("def curve():\n    return None\n", encoding="utf-8")
    assert upward_imports(root, FAKE_LAYERS) == [] and import_circles(root) == []


def test_a_unit_without_a_layer_is_reported(tmp_path):
    root = _fake_package(tmp_path, {"__init__.py": "", "units.py": "", "extra.py": "from . import units\n"})
    assert upward_imports(root, FAKE_LAYERS) == ["fake.extra: no layer assigned"]


@pytest.mark.parametrize("argv", [["--help"], ["analyze", "--help"], ["uncertainty", "--help"]])
def test_help_loads_neither_numpy_nor_casadi(argv):
    """``sizer --help`` answers at once: the command modules import the model only when they run."""
    code = ("import sys\nfrom sizer.cli import main\ntry:\n    main(sys.argv[1:])\nexcept SystemExit:\n    pass\n"
            "print(sorted(m for m in ('numpy', 'casadi', 'scipy', 'matplotlib', 'dask') if m in sys.modules))")
    proc = subprocess.run([sys.executable, "-c", code, *argv], capture_output=True, text=True, timeout=60,
                          cwd=SIZER.parent)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip().splitlines()[-1] == "[]"
