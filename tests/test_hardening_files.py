"""Issue 15, class 4: every command reads its files through the one TOML and the one CSV reader.

At the command line, for every file a command reads (directly, or named inside another file): a named
pipe, ``/dev/zero``, a folder, a missing file, Latin-1, UTF-16, binary data, deep nesting and strict
numbers each give one line naming the file, exit 2, no traceback, no hang; a UTF-8 BOM is read.
"""

from __future__ import annotations

import os

import pytest

from helpers import GOOD, REPO, bad_input, run_cli, run_cli_process

DATA = REPO / "data" / "mount_D_like_stiffness.csv"
PROFILE = "time_s,displacement_mm\n0,0\n0.1,1\n0.2,0\n0.3,0\n"
RATES = "frequency_hz,stiffness_n_per_m,damping_n_s_per_m\n0,3e5,600\n500,3e5,600\n"

#: Commands and how each takes a file ``F`` (the file under test).
READERS = [
    ("modes", lambda f: ["modes", f]),
    ("frf", lambda f: ["frf", f, "--output", "x"]),
    ("fit", lambda f: ["fit", f]),
    ("simulate-profile", lambda f: ["simulate", "--profile", f]),
    ("stiffness-params", lambda f: ["stiffness", "--params", f]),
    ("design", lambda f: ["design", f]),
    ("sweep", lambda f: ["sweep", f, "--no-progress"]),
    ("optimize", lambda f: ["optimize", f]),
    ("study", lambda f: ["study", f, "--out", "o", "--quiet"]),
    ("study-design", lambda f: ["study", str(REPO / "systems" / "powertrain_1active_3passive.toml"), "--design", f,
                                "--out", "o", "--quiet"]),
]
#: Files named inside other files: (id, the referring file's name and text with {F} for the file, command).
NESTED = [
    ("design-system", "d.toml", (REPO / "designs" / "powertrain_hinf.toml").read_text().replace(
        '"../systems/powertrain_1active_3passive.toml"', '"{F}"'), ["design", "d.toml"]),
    ("sweep-system", "sw.toml", (REPO / "designs" / "robustness_sweep.toml").read_text().replace(
        '"../systems/transverse_4mount.toml"', '"{F}"'), ["sweep", "sw.toml", "--no-progress"]),
    ("tabulated-rate-table", "s.toml", GOOD.replace('model = "hydraulic"\npreset = "mount_D"',
                                                    'model = "tabulated"\nfile = "{F}"'), ["modes", "s.toml"]),
    ("quasilinear-data", "s.toml", GOOD.replace('model = "hydraulic"\npreset = "mount_D"',
                                                'model = "quasilinear"\ndata = "{F}"\namplitude_mm = 1.0'),
     ["modes", "s.toml"]),
]


def _special(tmp_path, kind):
    """A path of the given kind; the FIFO is made in ``tmp_path``."""
    if kind == "fifo":
        p = tmp_path / "pipe"
        os.mkfifo(p)
        return str(p)
    return {"dev-zero": "/dev/zero", "folder": str(tmp_path), "missing": str(tmp_path / "none.toml")}[kind]


SPECIAL = [("fifo", r"is not a regular file \(a pipe, device or socket\)"),
           ("dev-zero", r"/dev/zero'?: is not a regular file"), ("folder", r": is a folder, not a"),
           ("missing", r"none\.toml: no such file")]


@pytest.mark.timeout(60)
@pytest.mark.parametrize("kind, match", SPECIAL, ids=[s[0] for s in SPECIAL])
@pytest.mark.parametrize("command, argv", READERS, ids=[r[0] for r in READERS])
def test_special_files_in_every_command(tmp_path, monkeypatch, capsys, command, argv, kind, match):
    work = tmp_path / "w"
    work.mkdir()
    monkeypatch.chdir(work)
    bad_input(capsys, work, *argv(_special(tmp_path, kind)), match=match, bound_s=30)


@pytest.mark.slow
@pytest.mark.parametrize("command, argv", [r for r in READERS if r[0] in ("modes", "fit", "simulate-profile")],
                         ids=["modes", "fit", "simulate-profile"])
def test_a_named_pipe_never_blocks_a_process(tmp_path, command, argv):
    # As a process, the three commands that blocked forever: a reader waiting for a writer is killed here.
    work = tmp_path / "w"
    work.mkdir()
    rc, _out, err, _seconds = run_cli_process(argv(_special(tmp_path, "fifo")), work, timeout=60)
    assert rc == 2 and len(err.splitlines()) == 1 and "Traceback" not in err, err
    assert "is not a regular file" in err and os.listdir(work) == []


@pytest.mark.parametrize("kind, match", SPECIAL[:2], ids=["fifo", "dev-zero"])
@pytest.mark.parametrize("case, name, text, argv", NESTED, ids=[n[0] for n in NESTED])
@pytest.mark.timeout(60)
def test_special_files_named_inside_files(tmp_path, monkeypatch, capsys, case, name, text, argv, kind, match):
    path = _special(tmp_path, kind)
    work = tmp_path / "w"
    work.mkdir()
    monkeypatch.chdir(work)
    (work / name).write_text(text.replace("{F}", path))
    bad_input(capsys, work, *argv, match=match, bound_s=30)


BAD_BYTES = [
    ("latin-1", lambda text: text.replace("#", "# café").encode("latin-1"), r"byte 0xe9 is not UTF-8"),
    ("utf-16", lambda text: text.encode("utf-16"), r"is UTF-16 or UTF-32 encoded"),
    ("binary", lambda text: text.encode() + b"\x00\x01\x02", r"contains a NUL byte"),
]
TEXT_FILES = [
    ("system", "s.toml", "# a system\n" + GOOD, ["modes", "s.toml"]),
    ("design", "d.toml", "# a design\n" + (REPO / "designs" / "sdof_hinf.toml").read_text(), ["design", "d.toml"]),
    ("stiffness-csv", "k.csv", "# data\n" + DATA.read_text(), ["fit", "k.csv"]),
    ("profile-csv", "p.csv", "# profile\n" + PROFILE, ["simulate", "--profile", "p.csv"]),
    ("parameters", "e.toml", '# element\nmodel = "hydraulic"\npreset = "mount_D"\n',
     ["stiffness", "--params", "e.toml"]),
]


@pytest.mark.parametrize("encoding, encode, match", BAD_BYTES, ids=[b[0] for b in BAD_BYTES])
@pytest.mark.parametrize("case, name, text, argv", TEXT_FILES, ids=[t[0] for t in TEXT_FILES])
def test_encodings_in_every_reader(tmp_path, monkeypatch, capsys, case, name, text, argv, encoding, encode, match):
    monkeypatch.chdir(tmp_path)
    (tmp_path / name).write_bytes(encode(text))
    bad_input(capsys, tmp_path, *argv, match=rf"{name.replace('.', '[.]')}: .*{match}")


@pytest.mark.parametrize("case, name, text, argv", TEXT_FILES, ids=[t[0] for t in TEXT_FILES])
def test_a_utf8_byte_order_mark_is_read(tmp_path, monkeypatch, capsys, case, name, text, argv):
    monkeypatch.chdir(tmp_path)
    (tmp_path / name).write_bytes(b"\xef\xbb\xbf" + text.encode())
    rc, _out, err = run_cli(capsys, *argv)
    assert rc == 0 and "Traceback" not in err, err


@pytest.mark.parametrize("argv, name, text, match", [
    (["modes", "s.toml"], "s.toml", "a = " + "[" * 5000 + "]" * 5000 + "\n", r"nested too deeply"),
    (["design", "d.toml"], "d.toml", "[" + "a." * 3000 + "b]\n", r"nested too deeply|not valid TOML"),
    (["simulate", "--profile", "p.csv"], "p.csv", PROFILE.replace("0.1,1", "0.1,1_0"), r"'1_0' is not a decimal"),
    (["simulate", "--profile", "p.csv"], "p.csv", PROFILE.replace("0.1,1", "0.1,nan"), r"'nan' is not a finite"),
    (["fit", "k.csv"], "k.csv", DATA.read_text().replace("frequency_hz", "frequency", 1), r"unknown column"),
    (["fit", "k.csv"], "k.csv", DATA.read_text().replace(",", ";"), r"missing column|unknown column"),
    (["modes", "s.toml"], "s.toml", GOOD.replace("mass = 100.0", "mass = 1_0e1_0"), r"(not valid TOML|mass)"),
], ids=["toml-deep-arrays", "toml-deep-tables", "csv-underscore", "csv-nan", "csv-header", "csv-semicolons",
        "toml-underscore-exponent"])
def test_structure_and_numbers(tmp_path, monkeypatch, capsys, argv, name, text, match):
    monkeypatch.chdir(tmp_path)
    (tmp_path / name).write_text(text)
    bad_input(capsys, tmp_path, *argv, match=match)


def test_nested_latin1_rate_table_names_the_table(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "r.csv").write_bytes(("# café\n" + RATES).encode("latin-1"))
    (tmp_path / "s.toml").write_text(GOOD.replace('model = "hydraulic"\npreset = "mount_D"',
                                                  'model = "tabulated"\nfile = "r.csv"'))
    bad_input(capsys, tmp_path, "frf", "s.toml", "--output", "x", "--method", "direct",
              match=r"s\.toml: .*key 'file': .*r\.csv: line 1: byte 0xe9 is not UTF-8")
