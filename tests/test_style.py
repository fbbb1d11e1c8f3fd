"""Habits of the field, checked: ruff clean, ``__all__`` in every module, numpydoc docstrings on every exported name."""

from __future__ import annotations

import ast
import dataclasses
import importlib
import importlib.util
import inspect
import itertools
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from helpers import REPO

#: Modules whose ``__all__`` is the public API (the lazy re-exports point into them).
PUBLIC_MODULES = sorted(
    ".".join(p.relative_to(REPO).with_suffix("").parts).removesuffix(".__init__")
    for p in (REPO / "activemount").rglob("*.py")
    if not any(part.startswith("_") and part != "__init__.py" for part in p.relative_to(REPO).parts)
)

#: Modules whose docstrings the lead is rewriting (issue 12): the numpydoc test skips them until the
#: rewrite lands, then the lead empties this list (every other module is checked now).
LEAD_OWNED = []


def test_ruff_is_clean():
    # ruff is in the test extra; run it from this interpreter's environment (CI does not put .venv/bin on PATH)
    if importlib.util.find_spec("ruff") is None:
        pytest.fail("ruff is not installed: install the test extra, pip install '.[test]'")
    out = subprocess.run([sys.executable, "-m", "ruff", "check", "--no-cache", str(REPO)], capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stdout[-3000:]


def _exported(module_name):
    """Functions and classes of ``module_name.__all__`` checked there: those defined in the module, and
    re-exports from a private module (``plotting._common``), which no parametrized case covers."""
    mod = importlib.import_module(module_name)
    for name in getattr(mod, "__all__", []):
        obj = getattr(mod, name)
        if not (inspect.isfunction(obj) or inspect.isclass(obj)):
            continue
        home = obj.__module__
        if home == module_name or (home.startswith("activemount.") and home not in PUBLIC_MODULES):
            yield name, obj


def _documented_fields(cls):
    """Names of the fields of dataclass ``cls`` followed by an attribute docstring in its source."""
    body = ast.parse(textwrap.dedent(inspect.getsource(cls))).body[0].body
    return {a.target.id for a, b in itertools.pairwise(body)
            if isinstance(a, ast.AnnAssign) and isinstance(a.target, ast.Name)
            and isinstance(b, ast.Expr) and isinstance(b.value, ast.Constant) and isinstance(b.value.value, str)}


def _section_names(doc):
    """Names that numpydoc entries of ``doc`` describe (``name : type`` and ``a, b : type`` lines)."""
    names = set()
    for m in re.finditer(r"^([A-Za-z_]\w*(?:, *[A-Za-z_]\w*)*) +:", doc, re.MULTILINE):
        names.update(n.strip() for n in m[1].split(","))
    return names


def _missing_in_class(cls, doc):
    """A dataclass documents each constructor field (attribute docstring, or an ``Attributes`` or
    ``Parameters`` entry of the class docstring); another class with constructor parameters has a
    ``Parameters`` section."""
    if dataclasses.is_dataclass(cls):
        documented = _documented_fields(cls) | _section_names(doc)
        return [f"field {f.name}" for f in dataclasses.fields(cls) if f.init and f.name not in documented]
    init = cls.__dict__.get("__init__")
    if init is None or not inspect.isfunction(init):
        return []
    params = [p for p in inspect.signature(init).parameters.values()
              if p.name != "self" and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]
    both = doc + "\n" + (inspect.getdoc(init) or "")
    return ["Parameters"] if params and "Parameters\n----------" not in both else []


def _missing_sections(obj):
    doc = inspect.getdoc(obj) or ""
    if not doc.strip():
        return ["docstring"]
    if inspect.isclass(obj):
        return _missing_in_class(obj, doc)
    missing = []
    if inspect.isfunction(obj):
        params = [p for p in inspect.signature(obj).parameters.values()
                  if p.name not in ("self", "cls") and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]
        # a one-line docstring is enough for a function without parameters; otherwise numpydoc sections
        if params and "Parameters\n----------" not in doc:
            missing.append("Parameters")
        if inspect.signature(obj).return_annotation is inspect.Signature.empty and \
                "Returns\n-------" not in doc and "Yields\n------" not in doc and _returns_value(obj):
            missing.append("Returns")
    return missing


def _returns_value(fn):
    try:
        src = inspect.getsource(fn)
    except (OSError, TypeError):
        return False
    body = src.split('"""', 2)[-1] if src.count('"""') >= 2 else src
    return any(line.strip().startswith("return ") and line.strip() not in ("return None", "return self")
               for line in body.splitlines())


# Deliberately incomplete names: the checks below must flag each of them.
def _bad_no_parameters(x_m):
    """Displacement."""
    return 2 * x_m


def _bad_no_returns(x_m):
    """Displacement.

    Parameters
    ----------
    x_m : float
        Displacement, m.
    """
    return 2 * x_m


def _bad_undocumented():
    return 1.0


@dataclasses.dataclass(frozen=True)
class _BadFields:
    """A parameter set.

    Attributes
    ----------
    k : float
        Stiffness, N/m.
    """

    k: float
    c: float
    m: float = 1.0
    """Mass, kg."""


class _BadInit:
    """No parameters documented."""

    def __init__(self, k):
        self.k = k


def _good(x_m, scale=2.0):
    """Scaled displacement.

    Parameters
    ----------
    x_m : float
        Displacement, m.
    scale : float
        Factor.

    Returns
    -------
    float
        ``scale * x_m``, m.
    """
    return scale * x_m


def test_docstring_check_can_fail():
    assert _missing_sections(_bad_no_parameters) == ["Parameters", "Returns"]
    assert _missing_sections(_bad_no_returns) == ["Returns"]
    assert _missing_sections(_bad_undocumented) == ["docstring"]
    assert _missing_sections(_BadFields) == ["field c"]
    assert _missing_sections(_BadInit) == ["Parameters"]
    assert _missing_sections(_good) == []


@pytest.mark.parametrize("module_name", PUBLIC_MODULES)
def test_every_exported_name_has_a_numpydoc_docstring(module_name):
    if module_name in LEAD_OWNED:
        pytest.skip("docstrings being rewritten by the lead (LEAD_OWNED)")
    bad = {name: miss for name, obj in _exported(module_name) if (miss := _missing_sections(obj))}
    assert not bad, f"{module_name}: exported names lacking numpydoc sections: {bad}"


#: Folders and files that must cite only what the repository holds (docs/references.md, docs/theory.md).
CITING = ["activemount", "tests", "notebooks", "systems", "designs", "data", "docs", "benchmarks", "README.md"]
#: Citations of documents that are not in the repository (issue 12): the development notes the package
#: was first written from.  Random-number seeds ("seed = 0", "fixed random seed") do not match.
ABSENT_SOURCES = [re.compile(r"\bthe seed\b|\bseed's\b|\bseed (figs?|table|section|values|sign)\b|\bseed §",
                             re.IGNORECASE),
                  re.compile(r"\bSPEC\b|\bspecification's example|project's specification")]


def test_nothing_cites_documents_outside_the_repository():
    paths = [p for top in CITING for p in ([REPO / top] if (REPO / top).is_file() else (REPO / top).rglob("*"))
             if p.is_file() and p.suffix in (".py", ".ipynb", ".toml", ".md", ".csv", ".txt")
             and "__pycache__" not in p.parts and p != Path(__file__)]
    assert len(paths) > 100
    hits = []
    for p in paths:
        with p.open(encoding="utf-8") as fh:
            for i, line in enumerate(fh, 1):
                if i > 20 and p.suffix == ".csv":
                    break  # data rows, not comments
                if any(rx.search(line) for rx in ABSENT_SOURCES):
                    hits.append(f"{p.relative_to(REPO)}:{i}: {line.strip()[:100]}")
    assert not hits, "cite docs/references.md keys or docs/theory.md anchors instead:\n" + "\n".join(hits)


def test_every_module_declares_all():
    missing = [m for m in PUBLIC_MODULES if not m.startswith("activemount.cli")
               and not hasattr(importlib.import_module(m), "__all__")]
    assert not missing, f"modules without __all__: {missing}"
