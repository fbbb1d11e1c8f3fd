"""Issue 15, class 1: no data file can run code.

Design files name plant factories only from the registry; element tables name element models only from
theirs; no reader evaluates, unpickles or imports anything a file says.  The source scan below keeps it so:
every use of a code-loading primitive in the package is listed here with the reason it is safe.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import activemount
from activemount.io.design import PLANT_FACTORY_ENTRY_POINTS, plant_factories, register_plant_factory

from helpers import GOOD, REPO, bad_input, run_cli

PKG = Path(activemount.__file__).resolve().parent

#: The only places that may load code, and why each is safe: (module, primitive) -> reason.
ALLOWED = {
    ("activemount/_lazy.py", "importlib.import_module"): "the package's own submodules named in its export tables",
    ("activemount/deprecation.py", "importlib.import_module"): "the package's own modules named in the constant "
                                                               "tables MOVED_NAMES and MOVED_MODULES",
    ("activemount/cli/__init__.py", "importlib.import_module"): "the command modules listed in COMMAND_MODULES",
    ("activemount/io/design.py", "importlib.import_module"): "--plant-factory NAME=module:function typed by the user",
    ("activemount/io/design.py", "entry_points"): "installed packages' activemount.plant_factories entry points",
    ("activemount/plotting/_common.py", "__import__"): "the standard library's sys module, named by a constant",
}
PRIMITIVES = {"eval", "exec", "compile", "__import__", "import_module", "loads", "load", "entry_points",
              "run_path", "run_module", "system", "popen", "Popen", "call", "check_output", "check_call"}
MODULES = {"pickle", "marshal", "shelve", "dill", "cloudpickle", "runpy", "subprocess", "os", "importlib",
           "importlib.metadata"}


def _uses(path):
    """(qualified primitive) for every call of a code-loading primitive in a source file."""
    tree = ast.parse(path.read_text())
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            f = node.func
            if isinstance(f, ast.Name) and f.id in {"eval", "exec", "compile", "__import__"}:
                found.append(f.id)
            elif isinstance(f, ast.Attribute) and f.attr in PRIMITIVES and isinstance(f.value, ast.Name) \
                    and f.value.id in {m.split(".")[-1] for m in MODULES}:
                found.append(f"{f.value.id}.{f.attr}")
            elif isinstance(f, ast.Name) and f.id == "entry_points":
                found.append("entry_points")
    return found


def test_only_listed_places_load_code():
    seen = set()
    for path in sorted(PKG.rglob("*.py")):
        rel = str(path.relative_to(PKG.parent))
        for use in _uses(path):
            if use == "json.loads":  # parsing data, not code
                continue
            assert (rel, use) in ALLOWED, f"{rel} calls {use}: a data file must never run code"
            seen.add((rel, use))
    assert seen == set(ALLOWED)  # the list is kept exact


MSD = (REPO / "designs" / "sdof_hinf.toml").read_text().replace('plant = "sdof"', 'plant = "factory"')


@pytest.mark.parametrize("factory", ["os:system", "subprocess:call", "builtins:eval", "os.system",
                                     "activemount.io.design:factory_from_command_line", "__import__"])
def test_a_design_file_naming_any_function_runs_nothing(tmp_path, monkeypatch, capsys, factory):
    monkeypatch.chdir(tmp_path)
    sentinel = tmp_path / "SENTINEL"
    text = MSD.replace('plant = "factory"', f'plant = "factory"\nfactory = "{factory}"').replace(
        '[plant_options]\nm = 35.0\nmount = "active_mount_D"\nexcitation = "force"',
        f'[plant_options]\ncommand = "touch {sentinel}"\nsource = "open(\'{sentinel}\', \'w\')"')
    (tmp_path / "d.toml").write_text(text)
    line = bad_input(capsys, tmp_path, "design", "d.toml",
                     match=rf"d\.toml: key 'factory' = '{factory}' is not a registered plant factory")
    assert "activemount.register_plant_factory(name, function)" in line
    assert f"'{PLANT_FACTORY_ENTRY_POINTS}' entry point" in line and "--plant-factory NAME=module:function" in line
    assert not sentinel.exists()


def test_registered_factories_are_the_only_names(tmp_path):
    names = plant_factories()
    assert "mass_spring_damper" in names and "os:system" not in names
    register_plant_factory("mine", lambda **kw: None)
    assert "mine" in plant_factories()


@pytest.mark.parametrize("model", ["os:system", "builtins.eval", "__import__('os')", "activemount.mounts:MOUNT_D"])
def test_an_element_table_names_only_registered_models(tmp_path, monkeypatch, capsys, model):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.toml").write_text(GOOD.replace('model = "hydraulic"', f'model = "{model}"'))
    bad_input(capsys, tmp_path, "modes", "s.toml", match=r"key 'model' = .* is not a known model; known models: ")


def test_a_factory_given_on_the_command_line_is_the_users_choice(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    text = MSD.replace('plant = "factory"', 'plant = "factory"\nfactory = "mine"')
    (tmp_path / "d.toml").write_text(text)
    rc, _, err = run_cli(capsys, "design", "d.toml", "--plant-factory", "mine=activemount.active.sdof:_no_such")
    assert rc == 2 and "cannot import activemount.active.sdof:_no_such" in err and err.count("\n") == 1
    rc, _, err = run_cli(capsys, "design", "d.toml", "--plant-factory", "not-a-spec")
    assert rc == 2 and "must be NAME=package.module:function" in err
