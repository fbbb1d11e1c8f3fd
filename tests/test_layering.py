"""The package's layers, checked over its import graph.

Bottom up: errors and validation (with the result helpers, the plotting code and
the generic synthesis core, which depend on nothing else of the package);
mounts; system; the analyses built on them (time domain, sweeps, sinusoidal
optimum, synthesis adapters); io (every file format); the application (command
line, study, report).  A module may import its own layer and the layers below.
Plotting may be imported from anywhere, but only inside functions (lazily).

Deprecated locations (issue 22) are the one allowed way up, and only lazily:

* a name that moved to a higher layer (``activemount.synthesis.run_design``,
  now in io) is resolved from :data:`activemount.deprecation.MOVED_NAMES` by a
  PEP 562 ``__getattr__`` on first use, never by an import statement; importing
  the old location imports nothing of the new home (checked below);
* a deprecated call form that needs a file reader imports it inside the
  function, and only the pairs of :data:`DEPRECATED_UPWARD_IMPORTS` may;
* no module of the package imports a deprecated location.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

from activemount.deprecation import MOVED_MODULES, MOVED_NAMES

PKG = Path(__file__).resolve().parents[1] / "activemount"

#: Module-name prefix -> layer; the longest matching prefix decides.
LAYERS = {
    "activemount._lazy": 0,
    "activemount.deprecation": 0,
    "activemount.errors": 0,
    "activemount.validation": 0,
    "activemount.results": 0,
    "activemount.plotting": 0,
    "activemount.synthesis": 0,
    "activemount.mounts": 1,
    "activemount.system": 2,
    "activemount.sweep": 3,
    "activemount.active": 3,
    "activemount.active_input": 3,
    "activemount.assessment": 3,
    "activemount.comparison": 3,
    "activemount.sdof": 3,
    "activemount.reproductions": 3,
    "activemount.feedforward": 3,
    "activemount.engine": 3,
    "activemount.synthesis.examples": 3,
    # deprecated shims of modules that moved to activemount.active (they import activemount.deprecation only)
    "activemount.synthesis.device": 3,
    "activemount.io": 4,
    # deprecated shims of modules that moved to io (they import activemount.deprecation only)
    "activemount.files": 4,
    "activemount.shipped": 4,
    "activemount.stiffness_data": 4,
    "activemount.cli": 5,
    "activemount.study": 5,
    "activemount.report": 5,
    "activemount.__main__": 5,
    "activemount": 5,  # the package's own __init__: lazy re-exports of everything
}
#: In-function imports of a higher layer, each for a deprecated call form only (module, imported module).
DEPRECATED_UPWARD_IMPORTS = {
    # estimate_quasilinear(path): the file read by the io reader
    ("activemount.mounts.quasilinear.fit", "activemount.io.stiffness"),
    # StiffnessData.write_csv(path): written by the io writer
    ("activemount.mounts.stiffness_data", "activemount.io.stiffness"),
}
NAMES = {0: "base", 1: "mounts", 2: "system", 3: "analyses", 4: "io", 5: "application"}


def layer_of(module):
    best = max((p for p in LAYERS if module == p or module.startswith(p + ".")), key=len)
    return LAYERS[best]


def _module_name(path):
    rel = path.relative_to(PKG.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _imports(path):
    """(imported module, line, inside a function?) for every import of the package in a file."""
    tree = ast.parse(path.read_text(), filename=str(path))
    module = _module_name(path)
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    found = []

    def visit(node, in_function):
        for child in ast.iter_child_nodes(node):
            nested = in_function or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda))
            if isinstance(child, ast.ImportFrom):
                if child.level:
                    base = package.split(".")
                    base = base[: len(base) - (child.level - 1)]
                    target = ".".join(base + ([child.module] if child.module else []))
                else:
                    target = child.module or ""
                names = [f"{target}.{a.name}" for a in child.names]
                # "from .. import plotting" imports the submodule, not the package itself
                for t in ([target] if child.module else []) + names:
                    if t.startswith("activemount"):
                        found.append((t, child.lineno, in_function))
            elif isinstance(child, ast.Import):
                for a in child.names:
                    if a.name.startswith("activemount"):
                        found.append((a.name, child.lineno, in_function))
            visit(child, nested)

    visit(tree, False)
    return found


def _existing(target):
    """The longest prefix of ``target`` that is a module of the package (names imported from it drop off)."""
    parts = target.split(".")
    while parts:
        cand = PKG.parent.joinpath(*parts)
        if cand.with_suffix(".py").is_file() or (cand / "__init__.py").is_file():
            return ".".join(parts)
        parts.pop()
    return target


FILES = sorted(PKG.rglob("*.py"))


@pytest.mark.parametrize("path", FILES, ids=[_module_name(p) for p in FILES])
def test_imports_respect_the_layers(path):
    me = _module_name(path)
    mine = layer_of(me)
    bad = []
    for target, line, lazy in _imports(path):
        target = _existing(target)
        if target == me or (target == "activemount" and me == "activemount"):
            continue
        if target in MOVED_MODULES:
            bad.append(f"line {line}: imports the deprecated location {target}")
            continue
        if (me, target) in DEPRECATED_UPWARD_IMPORTS:
            if not lazy:
                bad.append(f"line {line}: imports {target} at module level (allowed inside a function only)")
            continue
        theirs = layer_of(target)
        if target.startswith("activemount.plotting") and not me.startswith("activemount.plotting"):
            if not lazy:
                bad.append(f"line {line}: imports {target} at module level (plotting is imported lazily)")
            continue
        if theirs > mine:
            bad.append(f"line {line}: {NAMES[mine]} module imports {target} ({NAMES[theirs]} layer)")
    assert not bad, f"{me}: " + "; ".join(bad)


@pytest.mark.parametrize("package", ["activemount", "activemount.mounts", "activemount.system",
                                     "activemount.io", "activemount.cli"])
def test_importing_a_layer_pulls_in_no_heavy_library(package):
    code = (f"import sys, {package}; heavy = [m for m in ('matplotlib', 'cvxpy', 'dask', 'distributed', "
            "'control', 'slycot') if m in sys.modules]; print(','.join(heavy))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "", f"import {package} imports {out.stdout.strip()}"


@pytest.mark.parametrize("names", [
    "from activemount.mounts import MOUNT_D, ACTIVE_MOUNT_D, VoigtElement; MOUNT_D.dynamic_stiffness([1.0, 10.0])",
    "from activemount.system import MountingSystem, Mount, Powertrain; import activemount.system.modes",
], ids=["mount-physics", "system-physics"])
def test_physics_modules_import_no_plotting_or_solvers(names):
    code = (f"import sys; {names}; heavy = [m for m in ('matplotlib', 'cvxpy', 'dask', 'distributed') "
            "if m in sys.modules]; print(','.join(heavy))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "", f"{names!r} imports {out.stdout.strip()}"


def test_layer_table_knows_every_module():
    # every module falls under a specific prefix, not only the package-level catch-all
    loose = [m for m in map(_module_name, FILES) if m != "activemount"
             and max((p for p in LAYERS if m == p or m.startswith(p + ".")), key=len) == "activemount"]
    assert not loose, f"modules without a layer in LAYERS: {loose}"


def test_tests_share_helpers_not_each_other():
    # shared test code lives in tests/helpers.py; a test module never imports conftest or another test module
    bad = []
    for path in sorted(Path(__file__).parent.glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and not node.level:
                if node.module == "conftest" or node.module.startswith("test_"):
                    bad.append(f"{path.name}:{node.lineno} imports {node.module}")
            elif isinstance(node, ast.Import):
                bad += [f"{path.name}:{node.lineno} imports {a.name}" for a in node.names
                        if a.name == "conftest" or a.name.startswith("test_")]
    assert not bad, "; ".join(bad)


def test_deprecated_upward_imports_are_used_and_inside_functions():
    # every allowed pair is still needed (no stale permission) and is an in-function import
    found = {(_module_name(p), _existing(t), lazy) for p in FILES for t, _, lazy in _imports(p)}
    for me, target in sorted(DEPRECATED_UPWARD_IMPORTS):
        uses = {lazy for m, t, lazy in found if (m, t) == (me, target)}
        assert uses == {True}, f"{me} -> {target}: {'unused' if not uses else 'imported at module level'}"
        assert layer_of(target) > layer_of(me), f"{me} -> {target} is not upward; drop it from the table"


def _upward_moves():
    """(old location, new home) of every moved name whose new home is in a higher layer."""
    pairs = {(old.rsplit(".", 1)[0], _existing(new.rsplit(".", 1)[0])) for old, new in MOVED_NAMES.items()}
    pairs |= {(old, new) for old, news in MOVED_MODULES.items() for new in news}
    return sorted((old, new) for old, new in pairs if layer_of(new) > layer_of(old))


def test_the_upward_moves_are_seen():
    # the check below has something to check: the io layer's moves go up from base, mounts, system and analyses
    up = _upward_moves()
    assert ("activemount.synthesis", "activemount.io") in up
    assert ("activemount.system.loader", "activemount.io.system") in up
    assert ("activemount.mounts.excitation", "activemount.reproductions") in up
    assert {layer_of(old) for old, _ in up} == {0, 1, 2, 3}


def test_importing_an_old_location_imports_nothing_of_the_new_home():
    # PEP 562 shims: a higher new home is imported at the first look-up of a moved name, not before, and
    # importing an old location does not warn (only using a moved name does)
    up = _upward_moves()
    olds, homes = sorted({o for o, _ in up}), sorted({h for _, h in up})
    code = (f"import sys, importlib; [importlib.import_module(m) for m in {olds!r}]; "
            f"print(','.join(m for m in {homes!r} if m in sys.modules))")
    out = subprocess.run([sys.executable, "-W", "error::DeprecationWarning", "-c", code], capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "", f"importing {olds} imports {out.stdout.strip()}"
