"""Issue 15, class 5: names.  A system's name is text for people; python-control sees a derived valid name.

Rules: a system name is 1 to 200 printable characters on one line (any punctuation, dots included); a mount
name is an identifier of at most 64 characters (it becomes part of signal names); a file stem with dots
(``powertrain.v2.toml``) gives the name ``powertrain.v2`` and the python-control name ``powertrain_v2``.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import activemount as am
from activemount.errors import ParameterError
from activemount.validation import check_text, control_name

from helpers import GOOD, REPO, bad_input, run_cli

NO_NAME = GOOD.replace('name = "t"\n', "")


@pytest.mark.parametrize("argv", [["modes"], ["modes", "--undamped", "--json"], ["frf", "--output", "x", "a_Fr"],
                                  ["frf", "--output", "x", "--method", "direct", "--json"]],
                         ids=["modes", "modes-json", "frf", "frf-direct"])
@pytest.mark.parametrize("stem", ["powertrain.v2", "a.b.c", "4-mount (final)", "café"])
def test_file_stems_with_dots_and_punctuation_work_in_every_command(tmp_path, monkeypatch, capsys, stem, argv):
    monkeypatch.chdir(tmp_path)
    (tmp_path / f"{stem}.toml").write_text(NO_NAME)
    rc, out, err = run_cli(capsys, argv[0], f"{stem}.toml", *argv[1:])
    assert rc == 0 and err == "", err
    if "--json" not in argv:
        assert out.startswith(stem)
    elif argv[0] == "frf":
        assert json.loads(out)["system"] == stem


@pytest.mark.parametrize("name", ["my.system v2", "Powertrain #3 (rev. B)", "x" * 200, "ünïcode ✓"])
def test_system_names_with_dots_build_a_plant(name):
    s = am.MountingSystem(am.load_system(REPO / "systems" / "powertrain_1active_3passive.toml").powertrain,
                          am.load_system(REPO / "systems" / "powertrain_1active_3passive.toml").mounts, name=name)
    assert s.name == name
    P = s.plant()
    assert P.name == s.control_name and "." not in P.name and P.name[0].isalpha()
    frd = s.frf(np.linspace(1, 50, 5), outputs=["engine_Fr"])
    assert "." not in frd.name


@pytest.mark.parametrize("edit, match", [
    ('name = ""', r"key 'name' = '' violates the rule: must not be empty"),
    ('name = "   "', r"key 'name' = ' +' violates the rule: must not be empty"),
    ('name = "a\\nb"', r"key 'name' = 'a\\nb' violates the rule: printable characters on one line"),
    ('name = "a\\tb"', r"key 'name' = 'a\\tb' violates the rule: printable characters on one line"),
    (f'name = "{"x" * 201}"', r"key 'name' violates the rule: at most 200 characters, got 201"),
    ("name = 3", r"key 'name' = 3 violates the rule: must be text"),
    ("description = 4", r"key 'description' must be text"),
], ids=["empty", "blank", "newline", "tab", "too-long", "number", "description-number"])
def test_bad_system_names_in_a_file(tmp_path, monkeypatch, capsys, edit, match):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.toml").write_text(GOOD.replace('name = "t"', edit))
    bad_input(capsys, tmp_path, "modes", "s.toml", match=r"s\.toml: " + match)


@pytest.mark.parametrize("mount_name", ["front left", "front.left", "1front", "", "a-b", "x" * 65, "é"])
def test_bad_mount_names_in_a_file(tmp_path, monkeypatch, capsys, mount_name):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.toml").write_text(GOOD.replace('name = "a"', f'name = "{mount_name}"'))
    bad_input(capsys, tmp_path, "modes", "s.toml",
              match=r"s\.toml: .*letters, digits and underscores, starting with a letter, at most 64 characters")


def test_a_64_character_mount_name_is_accepted(tmp_path):
    (tmp_path / "s.toml").write_text(GOOD.replace('name = "a"', f'name = "{"m" * 64}"'))
    s = am.load_system(tmp_path / "s.toml")
    assert f"{'m' * 64}_Fr" in s.plant().output_labels


def test_design_on_a_dotted_system_file(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    text = (REPO / "systems" / "powertrain_1active_3passive.toml").read_text()
    (tmp_path / "power.train.v2.toml").write_text(text.replace('name = "powertrain_1active_3passive"\n', "", 1))
    design = (REPO / "designs" / "powertrain_lqg.toml").read_text()
    design = design.replace("../systems/powertrain_1active_3passive.toml", "power.train.v2.toml")
    (tmp_path / "my.design.toml").write_text(design)
    rc, _, err = run_cli(capsys, "design", "my.design.toml")
    assert rc == 0 and "Traceback" not in err, err


def test_name_rules():
    assert control_name("powertrain.v2") == "powertrain_v2"
    assert control_name("...") == "system"
    assert control_name("2nd try") == "system_2nd_try"
    assert check_text("name", "  a.b  ") == "a.b"
    for bad in ("", "a\nb", 3, None):
        with pytest.raises(ParameterError):
            check_text("name", bad)
