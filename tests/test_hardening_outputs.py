"""Issue 15, class 6: output paths are checked before any work, and a failed command leaves nothing behind.

One shared check (:mod:`activemount.io.outputs`) runs before every command: a figure's format, the
folder of every output file, an output folder for ``study``; ``--out ''`` is refused.  The study creates
its folder only when it writes, and removes what it wrote if it fails.
"""

from __future__ import annotations

import pytest

from activemount.errors import ParameterError
from activemount.io.outputs import check_figure_file, check_output_dir, check_output_file, figure_formats

from helpers import REPO, bad_input, run_cli, tree

SYSTEM = str(REPO / "systems" / "transverse_4mount.toml")
ACTIVE = str(REPO / "systems" / "powertrain_1active_3passive.toml")
DATA = str(REPO / "data" / "mount_D_like_stiffness.csv")

#: Every command with a figure output, as a command line without the figure option.
WITH_FIGURE = [
    ("modes", ["modes", SYSTEM]),
    ("frf", ["frf", SYSTEM, "--output", "x", "--json"]),
    ("fit", ["fit", DATA]),
    ("stiffness", ["stiffness"]),
    ("simulate", ["simulate", "--step", "0", "1", "--csv", "r.csv"]),
    ("design", ["design", str(REPO / "designs" / "sdof_hinf.toml")]),
    ("sweep", ["sweep", str(REPO / "designs" / "robustness_sweep.toml"), "--samples", "50", "--no-progress"]),
    ("optimize", ["optimize", str(REPO / "designs" / "layout_optimisation.toml"), "--starts", "1"]),
]
#: Bad figure paths: (id, path, message).
BAD_FIGURES = [
    ("unsupported-extension", "plot.xyz", r"--png 'plot\.xyz': extension '\.xyz' is not a figure format; use one of"),
    ("no-extension", "plot", r"--png 'plot': no extension is not a figure format"),
    ("missing-folder", "nowhere/plot.png", r"the folder 'nowhere' does not exist"),
    ("a-folder", "sub", r"--png 'sub': is a folder"),
    ("empty", "", r"--png '': an output file name is required"),
]


@pytest.mark.parametrize("bad, path, match", BAD_FIGURES, ids=[b[0] for b in BAD_FIGURES])
@pytest.mark.parametrize("command, argv", WITH_FIGURE, ids=[c[0] for c in WITH_FIGURE])
def test_bad_figure_path_is_refused_before_work(tmp_path, monkeypatch, capsys, command, argv, bad, path, match):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "sub").mkdir()
    # bound 5 s: the check comes before loading anything (the commands' work takes longer)
    bad_input(capsys, tmp_path, *argv, "--png", path, match=match, bound_s=5)
    assert not (tmp_path / "r.csv").exists()  # no other output was written first


@pytest.mark.parametrize("argv, match", [
    (["simulate", "--step", "0", "1", "--csv", "nowhere/r.csv"], r"--csv 'nowhere/r\.csv': the folder 'nowhere'"),
    (["simulate", "--step", "0", "1", "--csv", ""], r"--csv '': an output file name is required"),
    (["simulate", "--profile", "p.csv", "--csv", "p.csv"], r"--csv 'p\.csv': is an input file of this command"),
    (["optimize", str(REPO / "designs" / "layout_optimisation.toml"), "--system-out", "nowhere/s.toml"],
     r"--system-out 'nowhere/s\.toml': the folder 'nowhere' does not exist"),
    (["study", "--out", ""], r"--out '': an output folder name is required \(an empty name would write into the "
                             r"current folder\)"),
    (["study", "--out", " "], r"--out ' ': an output folder name is required"),
    (["study", "--out", "afile"], r"--out 'afile': exists and is not a folder"),
    (["study", "--out", "afile/sub"], r"--out 'afile/sub': 'afile' is not a folder"),
], ids=["csv-missing-folder", "csv-empty", "csv-overwrites-input", "system-out-missing-folder", "out-empty",
        "out-blank", "out-is-a-file", "out-under-a-file"])
def test_bad_output_files_and_folders(tmp_path, monkeypatch, capsys, argv, match):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "afile").write_text("x")
    (tmp_path / "p.csv").write_text("time_s,displacement_mm\n0,0\n0.1,1\n0.2,0\n0.3,0\n")
    bad_input(capsys, tmp_path, *argv, match=match, bound_s=5)


def _bad_design(tmp_path):
    text = (REPO / "designs" / "powertrain_hinf.toml").read_text()
    text = __import__("re").sub(r'(?m)^y = \[.*\]$', 'y = ["no_such_signal"]', text)
    assert 'y = ["no_such_signal"]' in text
    text = text.replace("../systems/", f"{REPO}/systems/")
    (tmp_path / "d.toml").write_text(text)
    return "d.toml"


@pytest.mark.parametrize("extra, match", [
    (lambda tmp: ["--design", _bad_design(tmp)], r"d\.toml: .*no_such_signal"),
    (lambda tmp: ["--band-hz", "50", "5"], r"--band-hz"),
    (lambda tmp: ["--torque-nm", "-1"], r"--torque-nm"),
], ids=["design-signal-missing", "band-reversed", "torque-negative"])
def test_a_failed_study_leaves_no_folder(tmp_path, monkeypatch, capsys, extra, match):
    monkeypatch.chdir(tmp_path)
    argv = ["study", ACTIVE, "--out", "o/deeper", "--quiet", *extra(tmp_path)]
    bad_input(capsys, tmp_path, *argv, match=match, bound_s=300)
    assert not (tmp_path / "o").exists()


def test_a_failed_study_keeps_an_existing_folder_and_its_files(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "o").mkdir()
    (tmp_path / "o" / "mine.txt").write_text("keep")
    bad_input(capsys, tmp_path, "study", ACTIVE, "--out", "o", "--quiet", "--design", _bad_design(tmp_path),
              match="no_such_signal", bound_s=300)
    assert tree(tmp_path / "o") == ["mine.txt"]


def test_good_outputs_pass_and_are_written(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    rc, _, err = run_cli(capsys, "modes", SYSTEM, "--png", "k.svg")
    assert rc == 0 and err == "" and (tmp_path / "k.svg").stat().st_size > 0


def test_check_helpers_accept_what_matplotlib_writes(tmp_path):
    formats = figure_formats()
    assert {"png", "pdf", "svg"} <= set(formats)
    for ext in ("png", "PDF", "svg"):
        assert check_figure_file(tmp_path / f"a.{ext}").name == f"a.{ext}"
    assert check_output_file(tmp_path / "a.csv", "--csv") == tmp_path / "a.csv"
    assert check_output_dir(tmp_path / "new" / "deeper") == tmp_path / "new" / "deeper"
    assert not (tmp_path / "new").exists()  # nothing is created by a check
    with pytest.raises(ParameterError, match="not a figure format"):
        check_figure_file(tmp_path / "a.toml")
