"""Packaging: every package folder is listed in pyproject.toml, and the shipped files are package data."""

from __future__ import annotations

import tomllib

import pytest

from helpers import REPO


def _config():
    return tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]


def test_every_package_folder_is_listed():
    listed = set(_config()["packages"])
    found = {".".join(p.parent.relative_to(REPO).parts) for p in (REPO / "activemount").rglob("__init__.py")}
    assert found - listed == set(), f"packages missing from pyproject.toml: {sorted(found - listed)}"
    assert {p for p in listed if not p.startswith("activemount._shipped")} == found


def test_shipped_folders_are_package_data():
    from activemount.io.shipped import SHIPPED_KINDS, SHIPPED_PATTERNS

    cfg = _config()
    assert set(SHIPPED_KINDS) == set(SHIPPED_PATTERNS) == {"systems", "designs", "data", "notebooks"}
    for kind, pattern in SHIPPED_PATTERNS.items():
        pkg = f"activemount._shipped.{kind}"
        assert cfg["package-dir"][pkg] == kind and cfg["package-data"][pkg] == [pattern]
        assert pkg in cfg["packages"], f"{pkg} is not listed in [tool.setuptools] packages"
        assert any((REPO / kind).glob(pattern)), f"no {pattern} under {kind}/"
    shipped = {p for p in cfg["packages"] if p.startswith("activemount._shipped.")}
    assert shipped == {f"activemount._shipped.{k}" for k in SHIPPED_KINDS}, "every _shipped package is a kind"


@pytest.mark.slow
def test_no_exported_name_is_rebound_by_importing_a_submodule():
    # Importing a submodule sets the package attribute of that name to the module: an exported function
    # named like a submodule (``synthesis.lqg`` once) would then depend on what was imported before.
    # In a fresh interpreter: every exported name's object first, then after importing every submodule.
    import subprocess
    import sys

    code = r'''
import importlib, pkgutil, types
import activemount
packages, i = ["activemount"], 0
while i < len(packages):
    mod = importlib.import_module(packages[i]); i += 1
    packages += [f"{mod.__name__}.{m.name}" for m in pkgutil.iter_modules(mod.__path__) if m.ispkg]
before = {}
for p in packages:
    mod = importlib.import_module(p)
    for n in mod.__all__:
        before[p, n] = getattr(mod, n)
for p in packages:
    mod = importlib.import_module(p)
    for m in pkgutil.iter_modules(mod.__path__):
        if m.name != "__main__":  # runs the command line
            importlib.import_module(f"{p}.{m.name}")
bad = [f"{p}.{n}" for (p, n), obj in before.items() if getattr(importlib.import_module(p), n) is not obj]
print(";".join(bad))
'''
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.strip() == "", f"rebound by a submodule import: {out.stdout.strip()}"


def test_the_version_is_written_once():
    # pyproject.toml reads the version from activemount/_version.py; the package re-exports it
    import activemount
    from activemount._version import __version__

    project = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    assert "version" not in project and "version" in project["dynamic"]
    assert _config()["dynamic"]["version"] == {"attr": "activemount._version.__version__"}
    assert activemount.__version__ == __version__
