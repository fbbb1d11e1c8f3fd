"""Every snippet and every command of the README runs as written.

The Python blocks run in order in one namespace (the tour builds on earlier blocks), the TOML blocks
are read as the system-file parts they show, and every command line runs through the command line
in-process, in a scratch folder holding copies of ``systems/``, ``designs/`` and ``data/`` (the
README's relative paths), in the README's order (a later command reads an earlier one's output).

The first two commands create a virtual environment and install the package into it; doing that here
would install the package under test into itself, so the test checks what they rely on instead: the
``activemount`` entry point is ``activemount.cli:main`` (the study they end with runs through it
here, with the other commands), the ``test`` extra exists, and ``python -m pytest`` collects the suite.
"""

from __future__ import annotations

import re
import shlex
import shutil
import subprocess
import sys
import tomllib

import pytest

from helpers import REPO, run_cli

README = (REPO / "README.md").read_text()


def _fenced(lang):
    return re.findall(rf"^```{lang}\n(.*?)^```", README, re.S | re.M)


def _commands():
    """Lines of the indented (4-space) code blocks outside fences, in order."""
    out, fence = [], False
    for line in README.splitlines():
        if line.startswith("```"):
            fence = not fence
        elif not fence and re.match(r"^    \S", line):
            out.append(line.strip())
    return out


@pytest.fixture
def scratch(tmp_path, monkeypatch):
    for kind in ("systems", "designs", "data"):
        shutil.copytree(REPO / kind, tmp_path / kind, ignore=shutil.ignore_patterns("__pycache__"))
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    return tmp_path


def test_the_readme_has_snippets_and_commands():
    assert len(_fenced("python")) >= 7 and len(_fenced("toml")) >= 2 and len(_commands()) >= 15


@pytest.mark.slow
@pytest.mark.timeout(900)
def test_python_snippets_run_as_written(scratch):
    import matplotlib.pyplot as plt

    namespace = {"__name__": "__readme__"}
    for k, block in enumerate(_fenced("python")):
        try:
            exec(compile(block, f"README.md python block {k + 1}", "exec"), namespace)
        finally:
            plt.close("all")
    # what the study and the system-file snippets promise
    assert (scratch / "my-study" / "report.html").is_file() and (scratch / "my_system.toml").is_file()


def test_toml_snippets_are_the_system_file_parts_they_show():
    import activemount as am
    from activemount.io.requirements import requirements_from_dict

    system_block, requirements_block = _fenced("toml")[:2]
    part = am.system_from_dict(tomllib.loads(system_block), source="README system block")
    shipped = am.load_system(REPO / "systems" / "powertrain_1active_3passive.toml")
    assert part.mounts[0].elements == shipped.mounts[0].elements
    assert part.mounts[0].position.tolist() == shipped.mounts[0].position.tolist()
    req = requirements_from_dict(tomllib.loads(requirements_block), "README requirements block")
    assert req.static.torque_nm == 150.0 and [c.describe() for c in req.constraints] == [
        "5 <= frequency of mode z <= 7 Hz"]


@pytest.mark.slow
@pytest.mark.timeout(1500)
def test_commands_run_as_written(scratch, capsys):
    lines = _commands()
    install_run, install_test = lines[0], lines[1]
    ran = 0
    for line in lines:
        for part in (p.strip() for p in line.split("&&")):
            argv = shlex.split(part, comments=True)
            if not argv:
                continue
            exe = argv[0].rsplit("/", 1)[-1]
            if exe == "activemount":
                rc, _out, err = run_cli(capsys, *argv[1:])
                assert rc == 0, f"{part}: exit {rc}: {err}"
                ran += 1
            elif line in (install_run, install_test):
                continue  # venv creation and pip install: see the module docstring
            else:
                pytest.fail(f"README command the test does not know how to run: {part}")
    assert ran >= 15
    assert (scratch / "activemount-study" / "report.html").is_file()  # the first command's study
    assert (scratch / "optimised-study" / "results.json").is_file()


@pytest.mark.slow
def test_what_the_install_commands_rely_on():
    pyproject = tomllib.loads((REPO / "pyproject.toml").read_text())
    assert pyproject["project"]["scripts"]["activemount"] == "activemount.cli:main"
    assert "test" in pyproject["project"]["optional-dependencies"]
    assert ".venv/bin/activemount study" in _commands()[0] and ".venv/bin/python -m pytest" in _commands()[1]
    out = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q", "-p", "no:cacheprovider",
                          str(REPO / "tests")], capture_output=True, text=True, timeout=600, cwd=REPO)
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    assert re.search(r"\d+ tests collected", out.stdout)
