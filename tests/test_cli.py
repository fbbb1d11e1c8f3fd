"""The command line as a whole: fast help, one-line errors, constants that mirror the library's."""

from __future__ import annotations

import subprocess
import sys

import pytest

from activemount.cli import COMMAND_MODULES, build_parser


def test_help_imports_no_numerical_library():
    # `activemount --help` and `activemount <cmd> --help` must not pay for numpy, SciPy or python-control.
    code = ("import sys; from activemount.cli import main\n"
            "for argv in (['--help'], *[[c, '--help'] for c in " + repr(COMMAND_MODULES + ["modes", "frf", "optimize"])
            + "]):\n"
            "    try: main(argv)\n"
            "    except SystemExit: pass\n"
            "print('HEAVY:' + ','.join(m for m in ('numpy', 'scipy', 'control', 'matplotlib') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().splitlines()[-1] == "HEAVY:", out.stdout.strip().splitlines()[-1]


def test_every_command_has_help_for_every_option():
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    missing = []
    for name, p in sub.choices.items():
        for a in p._actions:
            if a.option_strings and a.dest != "help" and not a.help:
                missing.append(f"{name} {a.option_strings[0]}")
    assert not missing, f"options without help text: {missing}"


def test_constants_mirror_the_library():
    from activemount.cli import fit, study
    from activemount.io.shipped import DEFAULT_SYSTEM
    from activemount.mounts.quasilinear import REGIMES

    assert fit.REGIMES == REGIMES and study.DEFAULT_SYSTEM == DEFAULT_SYSTEM


@pytest.mark.parametrize("argv", [["--version"], ["--help"]], ids=["version", "help"])
def test_top_level_flags(argv, capsys):
    from activemount.cli import main

    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 0
    assert "activemount" in capsys.readouterr().out


def test_top_level_help_describes_the_package(capsys):
    from activemount.cli import main

    with pytest.raises(SystemExit):
        main(["--help"])
    out = capsys.readouterr().out
    assert "mounting systems" in out and "activemount study" in out and "Command line:" not in out


@pytest.mark.slow
@pytest.mark.timeout(300)
def test_commands_that_build_no_plant_import_no_python_control(tmp_path):
    # real modes and robustness sweeps work on constant-rate matrices; python-control (and the matplotlib.pyplot
    # it imports) is for plants, FRD results and controllers.  (Layout optimisation judges its best layout on the
    # study's complex modes too, from the mounts' state-space blocks, so it needs python-control.)
    import os

    from helpers import REPO

    code = ("import sys; from activemount.cli import main\n"
            "try: main(sys.argv[1:])\n"
            "except SystemExit as e: assert not e.code, e.code\n"
            "sys.stderr.write('CONTROL' if 'control' in sys.modules else 'NONE')")
    for argv in (["modes", str(REPO / "systems" / "transverse_4mount.toml"), "--undamped"],
                 ["sweep", str(REPO / "designs" / "robustness_sweep.toml"), "--samples", "500", "--no-progress"]):
        # the package under test, not an installed copy (the child runs in tmp_path)
        env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [str(REPO), os.environ.get("PYTHONPATH")]))}
        out = subprocess.run([sys.executable, "-c", code, *argv], capture_output=True, text=True, timeout=240,
                             cwd=tmp_path, env=env)
        assert out.returncode == 0 and out.stderr.endswith("NONE"), (argv[0], out.stderr[-500:])
