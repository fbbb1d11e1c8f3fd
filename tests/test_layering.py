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

A package's table of lazy re-exports (:func:`activemount._lazy.lazy_exports`)
is an import of each module it names, checked like an import statement; only
the root package, the application's entry point, re-exports every layer.

Inside a layer, :data:`WITHIN_LAYER` orders the modules where the order tells
a reader where to look.  And the package has no import cycle: every import
statement counts (module level, inside a function, under ``TYPE_CHECKING``),
with the lazy tables.  A deprecation shim looks a moved name up at its new home,
which builds on the old module: a loop through one shim is allowed, for as long
as the shim lives; a loop through two shims, or through none, is not.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from collections import deque
from pathlib import Path

import pytest

from activemount.deprecation import MOVED_MODULES, MOVED_NAMES

PKG = Path(__file__).resolve().parents[1] / "activemount"

#: Module-name prefix -> layer; the longest matching prefix decides.
LAYERS = {
    "activemount._lazy": 0,
    "activemount._version": 0,
    "activemount._threads": 0,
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


def layer_of(module, layers=None):
    layers = LAYERS if layers is None else layers
    best = max((p for p in layers if module == p or module.startswith(p + ".")), key=len)
    return layers[best]


#: Bottom-up ranks inside a layer, where the order tells a reader where to look: a module imports modules of
#: its own rank or below.  An entry is a module or a subpackage (with its modules, unless ranked themselves);
#: the layer's package, listed last, stands for its ``__init__`` only.  Modules not listed are not ranked
#: (the cycle check still holds them); entries of modules that do not exist are skipped.
WITHIN_LAYER = {
    "activemount.io": [
        # the shared helpers of every format, and the output paths and folder
        ("activemount.io._common", "activemount.io.files", "activemount.io.outputs"),
        # formats of single objects
        ("activemount.io.stiffness", "activemount.io.shipped", "activemount.io.profile",
         "activemount.io.requirements", "activemount.io.elements"),
        # system files (their elements and requirements)
        ("activemount.io.system",),
        # files that name a system file
        ("activemount.io.specs", "activemount.io.control", "activemount.io.design"),
        # the model argument of both exports, then the exports
        ("activemount.io.exports",),
        ("activemount.io.fmu", "activemount.io.matlab", "activemount.io.c_source"),
        ("activemount.io",),
    ],
    "activemount.active": [
        # the limits of a device and the engine that excites it
        ("activemount.active.limits", "activemount.active.engine", "activemount.active.sensors"),
        # a sinusoidal input, its optimum and the single-DOF mount built on both
        ("activemount.active.sinusoidal",),
        ("activemount.active.optimum", "activemount.active.sdof"),
        # the device behind a design; what the feedforward algorithms share
        ("activemount.active.device", "activemount.active.feedforward.common", "activemount.active.transients"),
        ("activemount.active.feedforward.fxlms",),
        ("activemount.active.feedforward.harmonic",),
        ("activemount.active.feedforward.orders",),
        ("activemount.active.feedforward",),
        # feedback designs, feedforward and the bound side by side
        ("activemount.active.comparison", "activemount.active.robustness"),
        ("activemount.active",),
    ],
    "activemount.synthesis": [
        ("activemount.synthesis._statespace", "activemount.synthesis.weights", "activemount.synthesis.preconditions",
         "activemount.synthesis.riccati", "activemount.synthesis.loop"),
        ("activemount.synthesis.plant", "activemount.synthesis.lmi"),
        # the margins of a loop (continuous, or sampled on a grid)
        ("activemount.synthesis.margins",),
        # the discrete implementation: delay model, reduction, discretisation, the sampled loop
        ("activemount.synthesis.implementation",),
        # the closed-loop figures, then the result that reports them
        ("activemount.synthesis.evaluation",),
        ("activemount.synthesis.result",),
        ("activemount.synthesis.synthesize",),
        ("activemount.synthesis.linear_quadratic",),
        ("activemount.synthesis",),
    ],
    "activemount.mounts": [
        ("activemount.mounts._preset_lookup", "activemount.mounts.elements", "activemount.mounts.excitation",
         "activemount.mounts.stiffness_data"),
        ("activemount.mounts.hydraulic", "activemount.mounts.rational"),
        ("activemount.mounts.active", "activemount.mounts.nonlinear", "activemount.mounts.ltv",
         "activemount.mounts.load_sensing", "activemount.mounts.quasilinear"),
        # the one table of named mounts collects the element modules' presets
        ("activemount.mounts.presets", "activemount.mounts.transient"),
        ("activemount.mounts",),
    ],
    "activemount.mounts.quasilinear": [
        ("activemount.mounts.quasilinear.model",),
        ("activemount.mounts.quasilinear.report",),
        ("activemount.mounts.quasilinear.fit",),
        ("activemount.mounts.quasilinear",),
    ],
    "activemount.system": [
        ("activemount.system.geometry", "activemount.system.assembly", "activemount.system.metrics"),
        ("activemount.system.support",),
        ("activemount.system.modes", "activemount.system.frf", "activemount.system.parametric"),
        # MountingSystem's methods (system.modes(), system.frf()) call the analyses; they never import it
        ("activemount.system.model",),
        ("activemount.system",),
    ],
}

def _module_name(path, root=PKG):
    rel = path.relative_to(root.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _is_module(name, root=PKG):
    cand = root.parent.joinpath(*name.split("."))
    return cand.with_suffix(".py").is_file() or (cand / "__init__.py").is_file()


def _existing(target, root=PKG):
    """The longest prefix of ``target`` that is a module of the package (names imported from it drop off)."""
    parts = target.split(".")
    while parts:
        if _is_module(".".join(parts), root):
            return ".".join(parts)
        parts.pop()
    return target


def _package_of(path, root=PKG):
    module = _module_name(path, root)
    return module if path.name == "__init__.py" else module.rsplit(".", 1)[0]


def _resolve(package, level, module):
    if not level:
        return module or ""
    base = package.split(".")
    base = base[: len(base) - (level - 1)]
    return ".".join(base + ([module] if module else []))


def _imports(path, root=PKG):
    """(imported module, line, inside a function?) for every import of the package in a file.

    ``from pkg import name`` imports the submodule ``pkg.name`` when there is one, else ``pkg``; imports under
    ``if TYPE_CHECKING:`` count like any other.
    """
    tree = ast.parse(path.read_text(), filename=str(path))
    package = _package_of(path, root)
    found = []

    def visit(node, in_function):
        for child in ast.iter_child_nodes(node):
            nested = in_function or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda))
            if isinstance(child, ast.ImportFrom):
                target = _resolve(package, child.level, child.module)
                if target.split(".")[0] == root.name:
                    for a in child.names:
                        sub = f"{target}.{a.name}"
                        found.append((sub if _is_module(sub, root) else _existing(target, root), child.lineno,
                                      in_function))
            elif isinstance(child, ast.Import):
                for a in child.names:
                    if a.name.split(".")[0] == root.name:
                        found.append((_existing(a.name, root), child.lineno, in_function))
            visit(child, nested)

    visit(tree, False)
    return found


def _lazy_table(path, root=PKG):
    """(module, line, names) of every entry of the table a package passes to ``lazy_exports``.

    The ``deprecated`` names are not in it: they are :data:`MOVED_NAMES` entries (shim edges).
    """
    package = _package_of(path, root)
    found = []
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if (isinstance(node, ast.Call) and getattr(node.func, "id", None) == "lazy_exports" and len(node.args) > 1
                and isinstance(node.args[1], ast.Dict)):
            for key, value in zip(node.args[1].keys, node.args[1].values, strict=True):
                if isinstance(key, ast.Constant) and isinstance(key.value, str):
                    level = len(key.value) - len(key.value.lstrip("."))
                    names = {n.value for n in getattr(value, "elts", []) if isinstance(n, ast.Constant)}
                    found.append((_existing(_resolve(package, level, key.value[level:]), root), key.lineno, names))
    return found


def _home(name, lazy, root=PKG):
    """The module a dotted name resolves in: a package's lazy re-export is followed to its submodule."""
    module, attr = name.rsplit(".", 1)
    module = _existing(module, root)
    return next((sub for sub, names in lazy.get(module, {}).items() if attr in names), module)


def import_graph(root=PKG, moved_names=None, moved_modules=None, shim_imports=None):
    """The package's import graph: ``{(importer, imported): (how, line)}``, from the files under ``root``.

    Parameters
    ----------
    root : Path
        The package folder.
    moved_names, moved_modules : dict, optional
        :data:`~activemount.deprecation.MOVED_NAMES` and ``MOVED_MODULES`` (default: none): each entry is an
        edge ``"shim"`` from the old location to the module the name is defined in now.
    shim_imports : set, optional
        (importer, imported) pairs of in-function imports of a deprecated call form (default: none),
        marked ``"shim"`` too.

    Returns
    -------
    dict
        ``how`` is ``"import"``, ``"function import"``, ``"lazy table"`` or ``"shim"``.
    """
    graph, lazy = {}, {}
    for path in sorted(root.rglob("*.py")):
        me = _module_name(path, root)
        for target, line, names in _lazy_table(path, root):
            graph.setdefault((me, target), ("lazy table", line))
            lazy.setdefault(me, {})[target] = names
        for target, line, in_function in _imports(path, root):
            if target != me:
                how = "shim" if (me, target) in (shim_imports or ()) else "function import" if in_function else "import"
                graph.setdefault((me, target), (how, line))
    for old, new in (moved_names or {}).items():
        old_module = _existing(old.rsplit(".", 1)[0], root)
        graph[(old_module, _home(new, lazy, root))] = ("shim", 0)
    for old, news in (moved_modules or {}).items():
        for new in news:
            graph[(old, new)] = ("shim", 0)
    return graph


def _path(graph, start, goal, avoid=()):
    """A shortest chain of modules from ``start`` to ``goal`` (``None`` when there is none), not through ``avoid``."""
    succ = {}
    for a, b in graph:
        if b not in avoid:
            succ.setdefault(a, []).append(b)
    came, todo = {start: None}, deque([start])
    while todo:
        node = todo.popleft()
        if node == goal:
            chain = [node]
            while came[chain[-1]] is not None:
                chain.append(came[chain[-1]])
            return chain[::-1]
        for nxt in sorted(succ.get(node, ())):
            if nxt not in came:
                came[nxt] = node
                todo.append(nxt)
    return None


def import_cycles(graph, allowed=()):
    """Every import cycle of ``graph``, one chain ``a -> b -> a`` per cycle found.

    Without the shim edges the graph must be acyclic.  A shim edge ``old -> new`` closes a loop whenever the
    new home builds on the old module (the reason the name moved up): one shim in a cycle is allowed, for as
    long as the shim lives; a cycle through two shims is not (searched along shortest ways, which finds the
    loops deprecations make).

    Parameters
    ----------
    graph : dict
        From :func:`import_graph`.
    allowed : iterable of (str, str)
        Edges left out.

    Returns
    -------
    list of str
        Sorted, each starting at its smallest module.
    """
    allowed = set(allowed)
    plain = {e: v for e, v in graph.items() if v[0] != "shim" and e not in allowed}
    found = set()
    for a, b in sorted(plain):
        back = _path(plain, b, a)
        if back:
            found.add(tuple([a] + back))
    full = {e: v for e, v in graph.items() if e not in allowed}
    shims = sorted(e for e, v in full.items() if v[0] == "shim")
    reach = {}
    for node in {m for e in full for m in e}:
        reach[node] = set(_reach(full, node))
    for k, (o1, n1) in enumerate(shims):
        for o2, n2 in shims[k + 1:]:
            if len({o1, n1, o2, n2}) < 4 or o2 not in reach[n1] or o1 not in reach[n2]:
                continue
            # a simple cycle through both: the way from one shim to the other, then back by other modules
            there = _path(full, n1, o2, avoid={o1, n2})
            back = there and _path(full, n2, o1, avoid=set(there))
            if back:
                found.add(tuple([o1] + there + back))
    chains = set()
    for cycle in found:  # one rotation per cycle: from its smallest module
        ring = list(cycle[:-1])
        i = ring.index(min(ring))
        ring = ring[i:] + ring[:i]
        chains.add(" -> ".join(ring + ring[:1]))
    return sorted(chains)


def _reach(graph, start):
    """Every module reachable from ``start`` (itself included)."""
    succ = {}
    for a, b in graph:
        succ.setdefault(a, []).append(b)
    seen, todo = {start}, [start]
    while todo:
        for nxt in succ.get(todo.pop(), ()):
            if nxt not in seen:
                seen.add(nxt)
                todo.append(nxt)
    return seen


def lazy_table_violations(root=PKG, layers=None, allowed=()):
    """Entries of a package's lazy table that name a module of a higher layer, as messages.

    Parameters
    ----------
    root : Path
        The package folder; its own top-level ``__init__`` may re-export every layer.
    layers : dict, optional
        Module prefix -> layer (default :data:`LAYERS`).
    allowed : iterable of (str, str)
        (package, module) entries left out.

    Returns
    -------
    list of str
    """
    layers = LAYERS if layers is None else layers
    bad = []
    for path in sorted(root.rglob("__init__.py")):
        me = _module_name(path, root)
        if me == root.name:
            continue
        for target, line, _ in _lazy_table(path, root):
            if layer_of(target, layers) > layer_of(me, layers) and (me, target) not in allowed:
                bad.append(f"{me} line {line}: lazily re-exports {target} (layer {layer_of(target, layers)} "
                           f"above its own {layer_of(me, layers)})")
    return bad


def rank_violations(graph, order=None):
    """Imports inside a layer that go up :data:`WITHIN_LAYER`, as messages.

    Parameters
    ----------
    graph : dict
        From :func:`import_graph`; shim edges are left out (their new home is higher by design).
    order : dict, optional
        Group -> ranks (default :data:`WITHIN_LAYER`).

    Returns
    -------
    list of str
    """
    order = WITHIN_LAYER if order is None else order
    bad = []
    for group, ranks in order.items():
        def rank(module, group=group, ranks=ranks):
            hits = [(len(p), i) for i, entries in enumerate(ranks) for p in entries
                    if module == p or (p != group and module.startswith(p + "."))]
            return max(hits)[1] if hits else None

        for (a, b), (how, line) in sorted(graph.items()):
            ra, rb = rank(a), rank(b)
            if how != "shim" and ra is not None and rb is not None and rb > ra:
                bad.append(f"{a} (rank {ra} of {group}) imports {b} (rank {rb}), line {line}")
    return bad


FILES = sorted(PKG.rglob("*.py"))


@pytest.mark.parametrize("path", FILES, ids=[_module_name(p) for p in FILES])
def test_imports_respect_the_layers(path):
    me = _module_name(path)
    mine = layer_of(me)
    bad = []
    for target, line, lazy in _imports(path):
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
    found = {(_module_name(p), t, lazy) for p in FILES for t, _, lazy in _imports(p)}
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


# ------------------------------------------------------------------ lazy tables, order inside a layer, cycles
GRAPH = import_graph(PKG, MOVED_NAMES, MOVED_MODULES, DEPRECATED_UPWARD_IMPORTS)


def test_lazy_tables_respect_the_layers():
    # a package re-exports its own layer and the layers below; the root package is the application
    bad = lazy_table_violations()
    assert not bad, "; ".join(bad)


def test_modules_respect_the_order_inside_their_layer():
    bad = rank_violations(GRAPH)
    assert not bad, "; ".join(bad)


def test_within_layer_ranks_stay_in_their_layer():
    # a rank table orders one layer: every entry is in the layer of its group
    bad = [f"{group}: {m}" for group, ranks in WITHIN_LAYER.items() for entries in ranks for m in entries
           if layer_of(m) != layer_of(group)]
    assert not bad, f"entries of another layer: {bad}"


def test_the_package_has_no_import_cycle():
    cycles = import_cycles(GRAPH)
    assert not cycles, "import cycles:\n" + "\n".join(cycles)


def test_shim_loops_are_seen():
    # the allowed loops are there, through one shim each: the Table 1(a) reproduction builds on the excitations
    assert GRAPH[("activemount.mounts.excitation", "activemount.reproductions")][0] == "shim"
    assert GRAPH[("activemount.reproductions", "activemount.mounts.excitation")][0] == "import"
    assert GRAPH[("activemount.mounts.excitation", "activemount.io.profile")][0] == "shim"  # via io's table


def _write(root, files):
    for rel, text in files.items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)


def test_the_checks_can_fail(tmp_path):
    # a synthetic package: its base layer lazily re-exports a module of a higher layer, two modules import
    # each other (one inside a function), a third pair only under TYPE_CHECKING, and two shims that close a
    # loop together
    root = tmp_path / "fakepkg"
    _write(root, {
        "__init__.py": "from ._lazy import lazy_exports\n"
                       "__getattr__, __dir__, __all__ = lazy_exports(__name__, {'.base': [], '.high': ['h']})\n",
        "_lazy.py": "def lazy_exports(package, table):\n    return None, None, []\n",
        "base/__init__.py": "from .._lazy import lazy_exports\n"
                            "__getattr__, __dir__, __all__ = lazy_exports(__name__, {'.a': ['f'], '.up': ['u']})\n",
        "base/a.py": "from .b import g\n\ndef f():\n    return g\n",
        "base/b.py": "def g():\n    from . import a\n    return a\n",
        "base/c.py": "from typing import TYPE_CHECKING\n\nif TYPE_CHECKING:\n    from .d import D\n",
        "base/d.py": "from .c import TYPE_CHECKING as D\n",
        "base/old.py": "x = 1\n",
        "base/up.py": "from .old import x as u\n",
        "high.py": "from .mid import m\nh = m\n",
        "mid.py": "from .base.old import x as m\n",
    })
    layers = {"fakepkg": 1, "fakepkg.base": 0, "fakepkg.base.up": 1, "fakepkg.high": 1, "fakepkg.mid": 1}
    bad = lazy_table_violations(root, layers)
    assert len(bad) == 1 and "fakepkg.base line 2: lazily re-exports fakepkg.base.up" in bad[0], bad
    # one shim whose new home builds on the old module: allowed
    one = import_graph(root, moved_names={"fakepkg.base.old.y": "fakepkg.h"})
    assert one[("fakepkg.base.old", "fakepkg.high")] == ("shim", 0)  # followed through the root's table
    cycles = ["fakepkg.base.a -> fakepkg.base.b -> fakepkg.base.a",
              "fakepkg.base.c -> fakepkg.base.d -> fakepkg.base.c"]
    assert import_cycles(one) == cycles
    two = import_graph(root, moved_names={"fakepkg.base.old.y": "fakepkg.h", "fakepkg.mid.z": "fakepkg.base.u"})
    assert import_cycles(two) == sorted(cycles + ["fakepkg.base.old -> fakepkg.high -> fakepkg.mid -> fakepkg.base.up "
                                                  "-> fakepkg.base.old"])
    order = {"fakepkg.base": [("fakepkg.base.b",), ("fakepkg.base.a",), ("fakepkg.base",)]}
    assert rank_violations(one, order) == ["fakepkg.base.b (rank 0 of fakepkg.base) imports fakepkg.base.a "
                                           "(rank 1), line 2"]
