"""`activemount examples DIR`: an editable copy of every shipped file, in the repository's layout, that
works from DIR, refuses to overwrite without --force and never touches (or deletes) anything else; how the
installed package's copies are told apart and named."""

from __future__ import annotations

import json
import os
import re
import tomllib
from pathlib import Path

import pytest

import activemount as am
from activemount.io import shipped

from helpers import REPO, assert_one_line_error, installed_package, run_cli


def _package_data():
    """kind -> the repository files that pyproject.toml ships as package data of activemount._shipped.<kind>."""
    cfg = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]
    out = {}
    for pkg, folder in cfg["package-dir"].items():
        if pkg.startswith("activemount._shipped."):
            out[pkg.rsplit(".", 1)[1]] = sorted(p for pattern in cfg["package-data"][pkg]
                                                for p in (REPO / folder).glob(pattern) if p.is_file())
    return out


SHIPPED = _package_data()


def _tree(folder):
    """relative path -> bytes of every file under ``folder``."""
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def test_the_copy_holds_every_shipped_file_byte_for_byte(tmp_path, capsys):
    assert set(SHIPPED) == {"systems", "designs", "data", "notebooks"} and all(SHIPPED.values())
    dest = tmp_path / "new" / "examples"  # created, parents included
    rc, out, err = run_cli(capsys, "examples", str(dest))
    assert rc == 0 and err == "", err
    expected = {f"{kind}/{p.name}": p.read_bytes() for kind, files in SHIPPED.items() for p in files}
    assert _tree(dest) == expected  # every shipped file, identical, and nothing else (no data/scripts, no temp)
    listed = [ln.strip() for ln in out.splitlines() if ln.startswith("  ")]
    assert sorted(listed) == sorted(str(dest / name) for name in expected), out
    assert f"wrote {len(expected)} example files" in out


def test_python_api_returns_the_written_paths(tmp_path):
    written = am.copy_examples(tmp_path / "ex")
    assert written == am.io.copy_examples(tmp_path / "ex", force=True)
    assert sorted(written) == sorted(p for p in (tmp_path / "ex").rglob("*") if p.is_file())
    assert [p.relative_to(tmp_path / "ex").parts[0] for p in written] == \
        [k for k in shipped.SHIPPED_KINDS for _ in SHIPPED[k]]


def test_existing_files_are_refused_without_force_and_nothing_is_written(tmp_path, capsys):
    dest = tmp_path / "ex"
    am.copy_examples(dest)
    edited = dest / "systems" / "powertrain_1active_3passive.toml"
    edited.write_text(edited.read_text().replace("mass = 139.5", "mass = 150.0"))
    (dest / "designs" / "powertrain_h2.toml").unlink()  # a missing one is not written either
    before = _tree(dest)
    rc, out, err = run_cli(capsys, "examples", str(dest))
    assert_one_line_error(rc, out, err, match=r"'.*pendulum_3mount\.toml' already exists .*--force")
    assert out == "" and _tree(dest) == before


def test_force_overwrites_the_example_files_only(tmp_path, capsys):
    dest = tmp_path / "ex"
    am.copy_examples(dest)
    edited = dest / "systems" / "powertrain_1active_3passive.toml"
    edited.write_text("edited\n")
    mine = {dest / "systems" / "mine.toml": b"name = 'mine'\n", dest / "notes.txt": b"my notes\n",
            dest / "data" / "scripts" / "x.py": b"print(1)\n", dest / "notebooks" / "mine.ipynb": b"{}\n"}
    for p, data in mine.items():
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_bytes(data)
    outside = tmp_path / "target.toml"  # an example path that is a symbolic link: the link is replaced,
    outside.write_bytes(b"not mine to overwrite\n")  # the file it points to is left alone
    link = dest / "designs" / "sdof_hinf.toml"
    link.unlink()
    link.symlink_to(outside)
    rc, out, err = run_cli(capsys, "examples", str(dest), "--force")
    assert rc == 0, err
    assert edited.read_bytes() == (REPO / "systems" / "powertrain_1active_3passive.toml").read_bytes()
    assert not link.is_symlink() and link.read_bytes() == (REPO / "designs" / "sdof_hinf.toml").read_bytes()
    assert outside.read_bytes() == b"not mine to overwrite\n"
    assert all(p.read_bytes() == data for p, data in mine.items()), "files that are not examples are untouched"
    assert len([ln for ln in out.splitlines() if ln.startswith("  ")]) == sum(map(len, SHIPPED.values()))
    assert not [p for p in dest.rglob("*") if p.name.endswith(".tmp")]


@pytest.mark.parametrize("force", [False, True], ids=["plain", "force"])
def test_what_cannot_be_an_examples_folder_is_one_line_and_writes_nothing(tmp_path, capsys, force):
    a_file = tmp_path / "file"
    a_file.write_text("x")
    rc, out, err = run_cli(capsys, "examples", str(a_file), *(["--force"] if force else []))
    assert_one_line_error(rc, out, err, match=r"examples folder '.*file': exists and is not a folder")
    assert a_file.read_text() == "x"
    dest = tmp_path / "ex"
    (dest / "systems" / "transverse_4mount.toml").mkdir(parents=True)  # a folder where an example goes
    rc, out, err = run_cli(capsys, "examples", str(dest), *(["--force"] if force else []))
    assert_one_line_error(rc, out, err, match=r"transverse_4mount\.toml': exists and is not a regular file")
    assert sorted(p.relative_to(dest).as_posix() for p in dest.rglob("*")) == \
        ["systems", "systems/transverse_4mount.toml"]
    rc, out, err = run_cli(capsys, "examples", "")
    assert_one_line_error(rc, out, err, match=r"examples folder '': a folder name is required")


def _relative_references(path):
    """Relative file names a copied file names: TOML string values that are .toml/.csv files, and the
    notebooks' ``"../kind/name"`` and ``Path("..") / "kind" / "name"``."""
    if path.suffix == ".ipynb":
        code = "".join("".join(c["source"]) for c in json.loads(path.read_text())["cells"] if c["cell_type"] == "code")
        refs = re.findall(r"\"(\.\./(?:systems|designs|data)/[^\"{]+)\"", code)
        refs += [f"../{k}/{n}" for k, n in re.findall(r'Path\("\.\."\) / "(\w+)" / "([^"]+)"', code)]
        return refs

    def strings(v):
        if isinstance(v, str):
            yield v
        elif isinstance(v, dict):
            for x in v.values():
                yield from strings(x)
        elif isinstance(v, list):
            for x in v:
                yield from strings(x)

    if path.suffix != ".toml":
        return []  # data files name no other file
    return [s for s in strings(tomllib.loads(path.read_text())) if re.search(r"\.(toml|csv)$", s)]


def test_the_copies_work_from_the_examples_folder(tmp_path):
    dest = tmp_path / "ex"
    am.copy_examples(dest)
    found = 0
    for p in sorted(dest.rglob("*")):
        if p.is_file():
            for ref in _relative_references(p):
                target = (p.parent / ref).resolve()
                assert target.is_file() and target.is_relative_to(dest.resolve()), f"{p}: {ref} -> {target}"
                found += 1
    assert found >= 20, found  # the designs' systems, the notebooks' systems, designs and data
    for p in (dest / "designs").glob("powertrain_*.toml"):
        assert am.load_design(p).system_path.is_relative_to(dest.resolve()), p
    for p in (dest / "systems").glob("*.toml"):
        assert am.load_system(p).mount_names


# ----------------------------------------------------------------- the installed package's copies
@pytest.fixture
def installed(tmp_path, monkeypatch):
    """activemount.io.shipped as in a wheel, the working directory an empty folder."""
    pkg = installed_package(tmp_path, monkeypatch)
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    return pkg


def test_installed_copies_are_named_without_the_machines_paths(installed):
    path = shipped.resolve_system(None)
    assert path == installed / "_shipped" / "systems" / "powertrain_1active_3passive.toml"
    assert shipped.resolve_system("transverse_4mount") == installed / "_shipped" / "systems" / "transverse_4mount.toml"
    assert shipped.is_installed_copy(path)
    assert shipped.display_path(path) == "<installed activemount>/systems/powertrain_1active_3passive.toml"
    assert shipped.display_path(path, given=None) == shipped.display_path(path, given="powertrain_1active_3passive")
    assert shipped.source_note(path) == ("this is the installed package's copy of systems/powertrain_1active_3passive"
                                         ".toml; run `activemount examples DIR` for an editable copy")
    mine = Path("mine.toml").absolute()
    assert not shipped.is_installed_copy(mine) and shipped.display_path(mine) == "mine.toml"
    elsewhere = installed.parents[1] / "elsewhere.toml"  # outside the working directory: as the user gave it
    assert shipped.display_path(elsewhere, given="../elsewhere.toml") == "../elsewhere.toml"


def test_an_examples_folder_is_read_only_when_named(installed):
    # Read only what the user named: a bare name is the installed copy, and the note says the working
    # directory's file of that name was not read and how to study it.
    written = am.copy_examples("ex")
    assert not any(shipped.is_installed_copy(p) for p in written)
    os.chdir("ex")  # monkeypatch.chdir in the fixture restores the working directory
    for given in (None, "transverse_4mount", "transverse_4mount.toml"):
        assert shipped.is_installed_copy(shipped.resolve_system(given)), given
    note = shipped.source_note(shipped.resolve_system(None))
    assert note.endswith("; systems/powertrain_1active_3passive.toml in the working directory was not read: name it "
                         "to study it")
    named = shipped.resolve_system("systems/transverse_4mount.toml")
    assert named == Path("systems/transverse_4mount.toml") and shipped.source_note(named, given=str(named)) is None
    Path("systems/pendulum_3mount.toml").unlink()  # no local file of that name: the plain note
    assert "was not read" not in shipped.source_note(shipped.resolve_system("pendulum_3mount"))


def test_an_installed_copy_under_the_working_directory_is_still_named_as_installed(installed, monkeypatch):
    # A virtual environment inside the project folder: the site-packages path would say nothing of what it is.
    monkeypatch.chdir(installed.parents[1])
    path = shipped.resolve_system(None)
    assert path.resolve().is_relative_to(Path.cwd().resolve())
    assert shipped.display_path(path) == "<installed activemount>/systems/powertrain_1active_3passive.toml"
