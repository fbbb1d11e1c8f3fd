"""Packaging: every package folder is listed in pyproject.toml, and the shipped files are package data."""

from __future__ import annotations

import tomllib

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
